"""The atmospheric factor η_a of a launch: the scenario's value, a number, or the coherent
fraction of an AO-corrected segmented projector through HV5/7.

References
----------
:func:`atmosphere.segments.corrected_eta_a` (extended Maréchal coherent fraction of
the segment residuals); :func:`atmosphere.cn2.hv57` and
:func:`atmosphere.cn2.fried_parameter` for r0 at the drive wavelength and zenith angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lightsail.errors import InputError

__all__ = ["SegmentAO", "atmospheric_transmission"]


@dataclass(frozen=True)
class SegmentAO:
    """The segmented projector's AO for ``eta_a="atmosphere"``.

    Attributes
    ----------
    segment_size : float
        Flat-to-flat segment width [m].
    zenith : float
        Zenith angle [rad].
    piston_noise : float
        Residual piston OPD rms per segment after AO [m].
    tilt_noise : float
        Residual tip/tilt rms per axis per segment [rad].
    outer_scale : float
        Outer scale L0 [m] (inf: Kolmogorov).
    """

    segment_size: float = 0.1
    zenith: float = 0.0
    piston_noise: float = 0.0
    tilt_noise: float = 0.0
    outer_scale: float = math.inf


def atmospheric_transmission(spec, scenario, ao: SegmentAO | None = None) -> tuple:
    """(η_a, record) from ``spec``: ``"scenario"`` (the scenario's value; record None), a
    number in (0, 1], or ``"atmosphere"`` (HV5/7 through the AO-corrected segments ``ao``)."""
    spec = str(spec).strip()
    if spec == "scenario":
        return scenario.eta_a, None
    if spec != "atmosphere":
        try:
            value = float(spec)
        except ValueError as e:
            raise InputError(f"--eta-a must be 'scenario', 'atmosphere' or a number in (0, 1], got {spec!r}") from e
        if not 0 < value <= 1:
            raise InputError(f"--eta-a must be in (0, 1], got {spec!r}")
        return value, {"source": "constant", "eta_a": value}
    return _segmented(scenario, ao or SegmentAO())


def _segmented(scenario, ao: SegmentAO) -> tuple:
    from atmosphere.cn2 import fried_parameter, hv57
    from atmosphere.segments import corrected_eta_a

    params = {"segment_size_m": ao.segment_size, "zenith_rad": ao.zenith, "piston_noise_m": ao.piston_noise,
              "tilt_noise_rad": ao.tilt_noise, "outer_scale_m": ao.outer_scale}
    r0 = fried_parameter(hv57(), scenario.wavelength, ao.zenith)
    value = corrected_eta_a(ao.segment_size, r0, wavelength=scenario.wavelength, L0=ao.outer_scale,
                            piston_noise=ao.piston_noise, tilt_noise=ao.tilt_noise)
    return value, {"source": "atmosphere: HV5/7, AO-corrected segments (extended Maréchal coherent fraction)",
                   "eta_a": value, "r0_m": r0, **params}
