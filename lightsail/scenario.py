"""Launch scenarios with units: TOML files, mappings and ``--set`` values -> the SI
:class:`kinematics.Scenario` (the kinematics takes SI floats; units live here).

The built-in default, :func:`default_scenario`, is the seed paper's Table 3
(``lightsail/scenarios/table3.toml``) with these documented departures and
inconsistencies:

1. D_b is printed "4000 [km]"; the text says "several kilometers" and 4000 km would
   keep Parkin's η_b = 1 for the whole launch, contradicting the paper's own knee
   near 3 min. We use **4 km**.
2. The abstract says 100 GW and 1064 nm, Table 3 says 35 GW and 1060 nm: Table 3 is
   the default; override with ``laser_power`` / ``wavelength`` keys.
3. η_a (seed eq. 7) is not given: 1.
4. a_o = 0 is the loop's initial acceleration, overwritten by the first step of the
   seed's eqs. 12–13; it is not an input.
5. dt = 1e-6 s is the seed's fixed step (used only by the fixed-step scheme).
6. The 600 s duration comes from the text, not the table.

A scenario file holds any subset of the keys of :data:`kinematics.FIELDS` (omitted
keys take the Table 3 value). Every dimensional value is a string with its unit
(``wavelength = "1060 nm"``): a bare ``wavelength = 1064`` is refused with
"wavelength needs a unit, e.g. 1060nm", as ``--set wavelength=1064`` is at the CLI;
the dimensionless ``eta_a``, ``reflectivity``, ``absorptivity`` are plain numbers.
Unknown keys are an error (they are usually typos).

References
----------
Seed paper, Table 3 and §2.2; K. L. G. Parkin, "The Breakthrough Starshot system
model", Acta Astronautica 152 (2018), arXiv:1805.01306.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from kinematics import FIELDS, Scenario

from lightsail.errors import ConfigError, InputError
from lightsail.units import to_si

__all__ = ["default_scenario", "load_scenario", "scenario_from_dict", "with_overrides", "scenario_toml",
           "resolve_scenario", "TABLE3"]

TABLE3 = "table3.toml"
"""File name of the built-in seed Table 3 in :mod:`lightsail.scenarios`."""

_META_KEYS = ("name", "source")


def _si_values(values, *, require_unit: bool) -> dict:
    """Scenario keys -> SI floats (names and sources pass through), unknown keys refused."""
    unknown = set(values) - set(FIELDS) - set(_META_KEYS)
    if unknown:
        raise InputError(f"unknown scenario key(s) {sorted(unknown)}; known keys: {', '.join(FIELDS)}")
    if "name" in values and not isinstance(values["name"], str):
        raise InputError(f"name must be a string, got {values['name']!r}")
    return {k: v if k in _META_KEYS else to_si(v, FIELDS[k][0], k, require_unit=require_unit)
            for k, v in values.items()}


def _scenario(make, where: str) -> Scenario:
    """Run ``make()``; a non-physical value (kinematics' ValueError) becomes bad input."""
    try:
        return make()
    except InputError:
        raise
    except ValueError as e:
        raise InputError(f"{where}{e}") from e


def with_overrides(scenario: Scenario, values: dict, *, require_unit: bool = False,
                   source: str | None = None) -> Scenario:
    """``scenario`` with keys replaced by ``values``.

    Parameters
    ----------
    scenario : kinematics.Scenario
    values : dict
        Key -> value: text with its unit (``"100 GW"``), a Quantity, or a number (SI,
        unless ``require_unit``).
    require_unit : bool
        Refuse plain numbers for dimensional keys (values read from a file).
    source : str, optional
        New ``source`` record.
    """
    si = _si_values(values, require_unit=require_unit)
    if source is not None:
        si["source"] = source
    return _scenario(lambda: scenario.replace(**si), "")


def scenario_from_dict(values: dict, *, base: Scenario | None = None, source: str = "dict",
                       require_unit: bool = False) -> Scenario:
    """A scenario from a mapping of keys (see :data:`kinematics.FIELDS`) to values with
    units; omitted keys take their value from ``base`` (default: the seed's Table 3)."""
    base = default_scenario() if base is None else base
    return with_overrides(base, dict(values), require_unit=require_unit, source=source)


def _read_toml(text: str, source: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{source}: not a valid TOML file ({e})") from e
    except RecursionError as e:  # tomllib recurses once per nesting level
        raise ConfigError(f"{source}: nested too deeply to be a scenario file (a scenario is flat: key = value)") from e


def load_scenario(path) -> Scenario:
    """Read a scenario TOML file (dimensional values with their units); omitted keys
    take the seed's Table 3 values.

    Raises
    ------
    InputError
        Naming the file, if it cannot be read, is not TOML, has unknown keys, a
        dimensional value without its unit, or non-physical values.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        reason = getattr(e, "strerror", None) or str(e)
        raise ConfigError(f"cannot read scenario file {path}: {reason}") from e
    values = _read_toml(text, str(path))
    try:
        return scenario_from_dict(values, source=str(path), require_unit=True)
    except InputError as e:
        raise type(e)(f"{path}: {e}") from e


def default_scenario() -> Scenario:
    """The seed's Table 3 with D_b = 4 km (``lightsail/scenarios/table3.toml``).

    References
    ----------
    Seed paper Table 3; see this module's docstring for each departure.
    """
    text = resources.files("lightsail.scenarios").joinpath(TABLE3).read_text(encoding="utf-8")
    values = _read_toml(text, TABLE3)
    values.setdefault("name", "Seed Table 3")
    missing = set(FIELDS) - set(values)
    if missing:  # pragma: no cover - guards the packaged file
        raise ConfigError(f"built-in {TABLE3} lacks {sorted(missing)}")
    si = _si_values(values, require_unit=True)
    return Scenario(**si, source=f"built-in: seed Table 3 (lightsail/scenarios/{TABLE3})")


def scenario_toml(scenario: Scenario) -> str:
    """The scenario as a TOML file that :func:`load_scenario` reads back exactly
    (dimensional values as ``"<repr> <unit>"`` strings)."""
    lines = [f"# lightsail launch scenario (SI values; source: {scenario.source})",
             f"name = {_toml_str(scenario.name)}"]
    for key, (unit, text) in FIELDS.items():
        value = repr(getattr(scenario, key))
        value = _toml_str(f"{value} {unit}") if unit else value
        lines.append(f"{key} = {value}  # {text}")
    return "\n".join(lines) + "\n"


def _toml_str(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def resolve_scenario(scenario=None, **overrides) -> Scenario:
    """A :class:`kinematics.Scenario` from None (seed Table 3, D_b = 4 km), a TOML path,
    a mapping of keys with units, or a Scenario; ``overrides`` replace keys
    (``laser_power="100 GW"``; plain numbers are SI)."""
    if scenario is None:
        s = default_scenario()
    elif isinstance(scenario, Scenario):
        s = scenario
    elif isinstance(scenario, dict):
        s = scenario_from_dict(scenario)
    else:
        s = load_scenario(scenario)
    return with_overrides(s, overrides) if overrides else s
