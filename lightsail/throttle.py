"""The temperature-limited launch (``lightsail launch --max-temperature T``) and the sail
temperature along a launch: composition of :mod:`kinematics.throttle` and
:mod:`kinematics.thermal` with the launch's η source.

Peak irradiance model: q(z) = η_b(z) × peak/mean / (π a²) per watt leaving the
projector, i.e. the power landing on the sail spread with a fixed peak-to-mean ratio
(1: the seed's §3.2 defocus-to-fill ideal of an evenly filled sail; pass the ratio the
wave optics gives, ``lightsail sail forces --beam projector`` reports it as
``peak_to_mean``). The sail radiates from both faces with emissivities ε_f, ε_b
(default 1: the coolest possible sail, so the temperatures are lower bounds).
"""

from __future__ import annotations

import math

import numpy as np

from lightsail.errors import InputError
from lightsail.units import positive_si, to_si

__all__ = ["peak_per_watt", "sail_temperature", "throttled_launch", "write_throttled", "throttled_files"]


def peak_per_watt(scenario, eta, peak_to_mean: float = 1.0):
    """q(z) [1/m²] of the module notes."""
    if not (math.isfinite(peak_to_mean) and peak_to_mean >= 1.0):
        raise InputError(f"peak_to_mean must be >= 1 (peak over mean irradiance on the sail), got {peak_to_mean!r}")
    area = math.pi * (scenario.sail_diameter / 2) ** 2
    return lambda z: float(eta(z)) * peak_to_mean / area


def sail_temperature(trajectory, *, peak_to_mean: float = 1.0, emissivity_front: float = 1.0,
                     emissivity_back: float = 1.0) -> np.ndarray:
    """Hottest-point temperature [K] along a launch trajectory (``kinematics.Trajectory``):
    T = (A P'_s peak/mean / (π a²) / (σ(ε_f + ε_b)))^{1/4} with P'_s the sail-frame power."""
    from kinematics.thermal import equilibrium_temperature

    s = trajectory.scenario
    area = math.pi * (s.sail_diameter / 2) ** 2
    return equilibrium_temperature(np.asarray(trajectory.P_s) * peak_to_mean / area, s.absorptivity,
                                   emissivity_front, emissivity_back)


def throttled_launch(scenario, eta, max_temperature, *, peak_to_mean: float = 1.0, emissivity_front: float = 1.0,
                     emissivity_back: float = 1.0, t_end=None, dt_out: float = 1.0):
    """The launch with the power throttled so the hottest point stays <= ``max_temperature``.

    Returns
    -------
    (kinematics.throttle.ThrottledLaunch, dict)
        The run and its summary (``t_throttle_release_s``, ``force_throttled_N``, ...).
    """
    from kinematics.thermal import equilibrium_temperature, irradiance_limit
    from kinematics.throttle import integrate_throttled

    t_max = positive_si(max_temperature, "K", "--max-temperature")
    try:
        limit = irradiance_limit(t_max, scenario.absorptivity, emissivity_front, emissivity_back)
        run = integrate_throttled(scenario, eta, peak_per_watt(scenario, eta, peak_to_mean), limit,
                                  t_end=None if t_end is None else to_si(t_end, "s", "--t-end"), dt_out=dt_out)
    except InputError:
        raise
    except ValueError as e:
        raise InputError(str(e)) from e
    temps = equilibrium_temperature(run.peak_irradiance_sail_frame, scenario.absorptivity, emissivity_front,
                                    emissivity_back)
    summary = {"max_temperature_K": t_max, "irradiance_limit_W_m2": limit, "peak_to_mean": peak_to_mean,
               "emissivity_front": emissivity_front, "emissivity_back": emissivity_back,
               "throttled_at_start": run.throttled_at_start, "t_throttle_release_s": run.t_release,
               "force_start_N": float(run.F_s[0]), "power_emitted_start_W": float(run.power_emitted[0]),
               "temperature_peak_K": float(np.max(temps)), "beta_end": float(run.beta[-1]),
               "t_end_s": float(run.t[-1]), "distance_end_m": float(run.r[-1]),
               "model": "peak irradiance = eta_b(z) * peak_to_mean / (pi a^2) per watt emitted; sail frame "
                        "(1 - beta)/(1 + beta); both faces radiate (kinematics.throttle)"}
    return run, summary


def throttled_files(result, max_temperature, **options) -> tuple:
    """Run the throttled launch for a :class:`lightsail.launch.LaunchResult`'s scenario
    and primary η source; (summary with the unthrottled hottest-point temperature,
    writers {"throttled.csv", "throttled_summary.json"} for
    :meth:`~lightsail.launch.LaunchResult.write` ``extra``)."""
    from lightsail.output import atomic_path, atomic_write_json

    primary = result.runs[0]
    run, summary = throttled_launch(result.scenario, primary.eta, max_temperature, **options)
    t_free = sail_temperature(primary.trajectory, **{k: v for k, v in options.items() if k != "t_end" and
                                                     k != "dt_out"})
    summary["temperature_peak_unthrottled_K"] = float(np.max(t_free))
    cols = np.column_stack([run.t, run.r, run.beta, run.power_emitted, run.P_b, run.P_s, run.F_s,
                            run.peak_irradiance_sail_frame])

    def write_csv(path):
        with atomic_path(path) as p:
            np.savetxt(p, cols, delimiter=",", header="t_s,r_m,beta,power_emitted_W,P_b_W,P_s_W,F_s_N,"
                       "peak_irradiance_sail_frame_W_m2", comments="")
    return summary, {"throttled.csv": write_csv,
                     "throttled_summary.json": lambda path: atomic_write_json(path, summary)}


def write_throttled(result, folder, max_temperature, **options) -> dict:
    """:func:`throttled_files` written into ``folder`` (each file atomically). Returns the summary."""
    from pathlib import Path

    summary, writers = throttled_files(result, max_temperature, **options)
    for name, write in writers.items():
        write(Path(folder) / name)
    return summary
