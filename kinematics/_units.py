"""SI floats in, SI floats out: the check at this package's public boundary.

The physics packages take SI floats (poliastro's discipline); units live at the
application's edge, where :mod:`lightsail.units` is the one parser of text
(``"35 GW"``) and :mod:`lightsail.scenario` reads scenario files with units. A
Quantity passed in (anything with ``.unit`` and ``.to_value``, e.g. an astropy
Quantity) is still converted through its own ``to_value``, which checks its
dimension; this module never imports astropy. Strings are refused with a pointer to
the parser.

A private twin of ``atmosphere/_units.py``: the physics packages never import each
other (tests/test_architecture.py).
"""

import math

__all__ = ["to_si", "is_quantity"]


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
        Target SI unit (``"m"``, ``"m / s"``, ``"W"``; ``""`` for a pure number).
    name : str
        Parameter name used in error messages.

    Raises
    ------
    ValueError
        A string, a boolean, a Quantity of another dimension, or a non-finite value.
    """
    where = f" [{unit}]" if unit else ""
    if isinstance(value, str):
        raise ValueError(f"{name}: got the text {value!r}; pass an SI float{where} or a Quantity "
                         "(text with units is read by lightsail.units / lightsail.scenario)")
    try:
        if isinstance(value, bool):
            raise TypeError("a boolean is not a number")
        out = float(value.to_value(unit)) if is_quantity(value) else float(value)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: cannot read {value!r} as a value{where} ({e})") from e
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out
