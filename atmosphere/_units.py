"""SI floats in, SI floats out: the checks at this package's public boundary.

The physics packages take SI floats and arrays (poliastro's discipline); units live at
the application's edge, where :mod:`lightsail.units` is the one parser of text
(``"4 km"``). A Quantity passed in (anything with ``.unit`` and ``.to_value``, e.g. an
astropy Quantity) is still converted through its own ``to_value``, which checks its
dimension; this module never imports astropy. Strings are refused with a pointer to
the parser.

A private copy (``kinematics/_units.py`` keeps its twin): the physics packages never
import each other (tests/test_architecture.py).
"""

import math

__all__ = ["to_si", "positive", "nonnegative", "finite", "angle", "length_or_inf", "is_quantity"]


def is_quantity(value) -> bool:
    """True for objects that carry a unit and convert themselves (duck-typed Quantity)."""
    return hasattr(value, "unit") and callable(getattr(value, "to_value", None))


def to_si(value, unit: str, name: str) -> float:
    """Return ``value`` in the SI ``unit`` as a finite float.

    Parameters
    ----------
    value : float or Quantity
        A plain number is SI already; a Quantity is converted by its own
        ``to_value(unit)``, which refuses a wrong dimension.
    unit : str
        Target SI unit (``"m"``, ``"m/s"``, ``"rad"``, ``"m(1/3)"``).
    name : str
        Parameter name used in error messages.

    Raises
    ------
    ValueError
        A string, a boolean, a Quantity of another dimension, or a non-finite value.
    """
    if isinstance(value, str):
        raise ValueError(f"{name}: got the text {value!r}; pass an SI float [{unit}] or a Quantity "
                         "(text with units is read by lightsail.units.to_si)")
    try:
        if isinstance(value, bool):
            raise TypeError("a boolean is not a number")
        out = float(value.to_value(unit)) if is_quantity(value) else float(value)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: cannot read {value!r} as a value in {unit} ({e})") from e
    return finite(out, name)


def finite(value: float, name: str) -> float:
    """Return ``value`` if finite, else raise :class:`ValueError`."""
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(value)


def positive(value, unit: str, name: str) -> float:
    """:func:`to_si` and require the result to be > 0."""
    out = to_si(value, unit, name)
    if out <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return out


def nonnegative(value, unit: str, name: str) -> float:
    """:func:`to_si` and require the result to be >= 0."""
    out = to_si(value, unit, name)
    if out < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return out


def length_or_inf(value, name: str) -> float:
    """A positive length [m] where ``inf`` (or ``None``) means unbounded."""
    if value is None:
        return math.inf
    if isinstance(value, str):
        return positive(value, "m", name)  # refused there, with the pointer to the parser
    try:
        raw = float(value.to_value("m")) if is_quantity(value) else float(value)
    except (TypeError, ValueError):
        raw = None  # let positive() word the error
    if raw == math.inf:
        return math.inf
    return positive(value, "m", name)


def angle(value, name: str) -> float:
    """An angle [rad]; plain numbers are radians, Quantities any angle unit."""
    return to_si(value, "rad", name)
