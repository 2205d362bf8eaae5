"""SI floats at the door of :mod:`waveoptics` (poliastro's discipline: units only at the
edge). The package does not import astropy and parses no strings with units: the one
unit parser is :mod:`lightsail.units`.

Accepted: plain numbers and arrays (SI), and objects that carry their own unit (an
astropy ``Quantity`` or anything with ``.unit`` and ``.to_value(unit)``), converted
through their own ``to_value`` with the SI unit's name, so a wrong dimension is refused
by the object itself. A string such as ``"4 km"`` is refused with a
:class:`ParameterError` naming the parameter. The one non-physical exception is a
memory budget, which :func:`to_bytes` reads from an int or a short text like ``"4 GiB"``.
"""

import math
import re

import numpy as np

from .errors import ParameterError

__all__ = ["to_si", "positive", "finite", "si_array", "to_bytes", "PHYSICAL_TYPE"]

# SI unit name (as passed to a Quantity's ``to_value``) -> physical type in messages
PHYSICAL_TYPE = {"m": "length", "1/m": "inverse length", "W": "power", "rad": "angle", "": "dimensionless",
                 "K": "temperature", "m2": "area", "m/s": "speed", "byte": "amount of data"}


def _has_unit(value) -> bool:
    return hasattr(value, "unit") and hasattr(value, "to_value")


def _unreadable(value, unit: str, name: str, why: str) -> ParameterError:
    # ``unit`` may arrive as a unit object or, with astropy >= 8, a Quantity such as 1/u.m
    # (neither hashable as a str key nor truthy-testable): name it by its text
    text = unit if isinstance(unit, str) else str(getattr(unit, "unit", unit))
    kind = PHYSICAL_TYPE.get(text, text)
    if isinstance(value, str):
        return ParameterError(f"{name}: waveoptics takes SI numbers ({kind} in [{text or '1'}]), got the text "
                              f"{value!r}; convert it first (lightsail.units.to_si parses units)")
    return ParameterError(f"{name}: cannot read {value!r} as a {kind} [{text or '1'}] ({why})")


def _convert(value, unit: str, name: str):
    """``value`` in ``unit`` as a float or float ndarray (no finiteness check)."""
    if isinstance(value, str) or (isinstance(value, np.ndarray) and value.dtype.kind in "US"):
        raise _unreadable(value, unit, name, "text")
    try:
        if _has_unit(value):
            return np.asarray(value.to_value(unit), dtype=float)
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError, AttributeError) as e:  # astropy's UnitConversionError is a ValueError
        raise _unreadable(value, unit, name, str(e)) from e


def to_si(value, unit: str, name: str) -> float:
    """Return ``value`` in the SI ``unit`` as a finite float.

    Parameters
    ----------
    value : float or object with ``.unit`` and ``.to_value``
        Plain numbers are SI already; a Quantity is converted by its own method.
    unit : str
        SI unit name, a key of :data:`PHYSICAL_TYPE` (``""``: dimensionless).
    name : str
        Parameter name used in error messages.
    """
    out = _convert(value, unit, name)
    if out.ndim != 0:
        raise ParameterError(f"{name} must be a single number, got shape {out.shape}")
    return finite(float(out), name)


def finite(value: float, name: str) -> float:
    """Return ``value`` if finite, else raise :class:`ParameterError`."""
    if not math.isfinite(value):
        raise ParameterError(f"{name} must be finite, got {value!r}")
    return float(value)


def positive(value, unit: str, name: str) -> float:
    """:func:`to_si` and require the result to be > 0."""
    out = to_si(value, unit, name)
    if out <= 0:
        raise ParameterError(f"{name} must be > 0, got {value!r}")
    return out


def si_array(value, unit: str, name: str, *, positive: bool = False) -> np.ndarray:
    """``value`` (number, array or Quantity) as a finite float ndarray in SI ``unit``;
    with ``positive`` every element must also be > 0."""
    out = _convert(value, unit, name)
    if not np.all(np.isfinite(out)):
        raise ParameterError(f"{name} must be finite everywhere, got {value!r}")
    if positive and np.any(out <= 0):
        raise ParameterError(f"{name} must be > 0 (e.g. 2.0 [{unit}]), got {value!r}")
    return out


_BYTE_UNITS = {"": 1, "b": 1, "byte": 1, "bytes": 1, "kb": 10**3, "mb": 10**6, "gb": 10**9, "tb": 10**12,
               "kib": 2**10, "mib": 2**20, "gib": 2**30, "tib": 2**40}


def to_bytes(budget, name: str = "memory_budget") -> int:
    """A memory budget as a positive int of bytes: an int, a Quantity of data, or a text
    number with an optional unit B, kB, MB, GB, TB (10³ⁿ) or KiB, MiB, GiB, TiB (2¹⁰ⁿ).

    Memory is not a physical input of the optics, so this small reader stays here (the
    CLI passes ``--memory-budget 4GiB`` through unchanged)."""
    if isinstance(budget, str):
        m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+(?:[eE][+-]?[0-9]+)?)\s*([A-Za-z]*)\s*", budget)
        if m is None or m.group(2).lower() not in _BYTE_UNITS:
            raise ParameterError(f"{name}: cannot read {budget!r} as bytes (e.g. '4 GiB' or 4294967296)")
        value = int(float(m.group(1)) * _BYTE_UNITS[m.group(2).lower()])
    elif isinstance(budget, (int, np.integer)) and not isinstance(budget, bool):
        value = int(budget)
    else:
        value = int(to_si(budget, "byte", name))
    if value <= 0:
        raise ParameterError(f"{name} must be > 0, got {budget!r}")
    return value
