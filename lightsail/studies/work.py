"""The work unit of every study: :func:`run_point` (scenario, point, seed) -> dict.

A pure function of its arguments: no global state, no files, nothing printed; the
same arguments give the same numbers bit for bit on any worker (the launch's η
table and integration are deterministic; the random parts draw from a Generator
made from ``seed`` alone). A failure is returned as a record with its error, never
raised, so a study goes on past a bad point.

References
----------
:func:`lightsail.launch.launch` (the launch of one point); Ruze, "Antenna tolerance
theory -- a review", Proc. IEEE 54, 633 (1966) for the piston-error statistics the
Monte Carlo draws reproduce (see :mod:`validation.cases.studies`).
"""

from __future__ import annotations

import math
import os
import socket
import time
import traceback
import warnings
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from threadpoolctl import threadpool_limits

from waveoptics._fft import use_backend

__all__ = ["LaunchSpec", "SegmentErrorModel", "run_point", "VARIABLES", "draw_segment_errors", "eta_at"]

VARIABLES = MappingProxyType({
    # name: (unit, summary key, description)
    "beta_end": ("", "beta_end", "v/c at the end of the launch"),
    "distance_end": ("m", "distance_end_m", "projector-to-sail distance at the end of the launch"),
    "velocity_end": ("m / s", "velocity_end_m_s", "velocity at the end of the launch"),
    "t_end": ("s", "t_end_s", "time the launch ended (t_end or v_f reached)"),
    "t_vf": ("s", "t_vf_s", "time v_f was reached (NaN: not reached)"),
    "t_alpha_switch": ("s", "t_alpha_switch_s", "time the sail passed Parkin's alpha switch (NaN: not passed)"),
    "eta_alpha_switch": ("", None, "eta_b at the distance of Parkin's alpha switch (NaN: outside the table)"),
    "eta_end": ("", "eta_end", "eta_b at the end of the launch"),
    "energy_delivered": ("J", "energy_delivered_j", "integral of P_b dt: beam energy landing on the sail"),
    "laser_energy": ("J", "laser_energy_j", "P_l t_end: energy the lasers radiated"),
    "kinetic_energy_end": ("J", "kinetic_energy_end_j", "(gamma - 1) m c^2 at the end"),
    "accel_start": ("m / s2", "accel_start_m_s2", "initial acceleration"),
})
"""Summary quantities of a launch point stored in a study (name -> unit, summary key, text)."""


@dataclass(frozen=True)
class SegmentErrorModel:
    """Random per-segment errors of a hexagonal projector (Monte Carlo).

    Attributes
    ----------
    segment_size : float
        Flat-to-flat segment width [m].
    piston_rms : float
        Piston OPD rms per segment [m].
    tilt_rms : float
        Tip and tilt rms per axis per segment [rad].
    gap : float
        Gap between segments [m].
    distances : tuple of float
        Distances [m] where η_b is evaluated for each draw (2-D engine).
    n : int
        2-D grid side.
    launch : bool
        Also integrate the launch with the draw's 2-D η table (slow).
    """

    segment_size: float
    piston_rms: float = 0.0
    tilt_rms: float = 0.0
    gap: float = 0.0
    distances: tuple = ()
    n: int = 256
    launch: bool = False


@dataclass(frozen=True)
class LaunchSpec:
    """How each point is launched: the options of :func:`lightsail.launch.launch`.

    Attributes
    ----------
    eta : str
        η source (``numerical``, ``closed-form``, ``constant:X``).
    numerical : lightsail.NumericalOptions or None
    eta_a : str or float
    ao : lightsail.SegmentAO or None
    dt_out : float
        Output interval [s].
    stop_at_vf : bool
    errors : SegmentErrorModel or None
        Random parts drawn per point (Monte Carlo); None for a sweep.
    """

    eta: str = "numerical"
    numerical: object = None
    eta_a: object = "scenario"
    ao: object = None
    dt_out: float = 1.0
    stop_at_vf: bool = True
    errors: SegmentErrorModel | None = None


def n_segments(aperture_diameter: float, model: SegmentErrorModel) -> int:
    """Number of hexagonal segments of the projector (as :func:`lightsail.efficiency.efficiency` counts)."""
    from waveoptics import Grid
    from waveoptics.apertures import hexagonal_segmented

    reach = aperture_diameter + 2 * model.segment_size
    return hexagonal_segmented(Grid((64, 64), reach / 64), diameter=aperture_diameter,
                               segment_size=model.segment_size, gap=model.gap).n_segments


def draw_segment_errors(rng: np.random.Generator, k: int, model: SegmentErrorModel) -> dict:
    """Per-segment piston [m], tip and tilt [rad] of ``k`` segments from ``rng`` (in this order)."""
    piston = rng.standard_normal(k) * model.piston_rms
    tip = rng.standard_normal(k) * model.tilt_rms
    tilt = rng.standard_normal(k) * model.tilt_rms
    return {"piston": piston, "tip": tip, "tilt": tilt}


def _segment_options(model: SegmentErrorModel, errors: dict) -> dict:
    return {"segment_size": model.segment_size, "gap": model.gap, **errors}


def eta_at(scenario, model: SegmentErrorModel, errors: dict, spec: LaunchSpec) -> np.ndarray:
    """η_b at ``model.distances`` with the drawn segment errors (2-D engine, focus as in
    ``spec.numerical``)."""
    from waveoptics.efficiency import transfer_efficiency

    o = spec.numerical
    focus = getattr(o, "focus", "sail")
    out = []
    for z in model.distances:
        r = transfer_efficiency(z, wavelength=scenario.wavelength, sail_diameter=scenario.sail_diameter,
                                aperture_diameter=scenario.aperture_diameter, focus=focus, aperture="hexagonal",
                                method="2d", n=model.n, **_segment_options(model, errors))
        out.append(float(r.eta))
    return np.array(out)


def _value(summary: dict, key):
    v = summary.get(key)
    return math.nan if v is None else float(v)


def _eta_switch(run) -> float:
    try:
        return float(run.eta(run.z_switch))
    except (ValueError, TypeError):
        return math.nan


def _launch(scenario, spec: LaunchSpec, numerical):
    from lightsail.launch import launch

    result = launch(scenario, eta=spec.eta, compare=(), numerical=numerical, eta_a=spec.eta_a, ao=spec.ao,
                    dt_out=spec.dt_out, stop_at_vf=spec.stop_at_vf)
    values = {name: (_eta_switch(result.runs[0]) if key is None else _value(result.summary, key))
              for name, (_, key, _) in VARIABLES.items()}
    return values, result.summary["provenance"], result.runs[0].seconds


def _with_errors(numerical, model: SegmentErrorModel, errors: dict):
    from dataclasses import replace

    from lightsail.eta import NumericalOptions

    o = numerical or NumericalOptions()
    return replace(o, aperture="hexagonal", aperture_options={**dict(o.aperture_options),
                                                              "segment_size": model.segment_size, "gap": model.gap,
                                                              "n": model.n, **errors})


def _compute(scenario, point: dict, seed, spec: LaunchSpec) -> dict:
    from lightsail.scenario import with_overrides

    s = with_overrides(scenario, dict(point)) if point else scenario
    out, numerical = {}, spec.numerical
    if spec.errors is not None:
        model = spec.errors
        rng = np.random.default_rng(seed)
        errors = draw_segment_errors(rng, n_segments(s.aperture_diameter, model), model)
        out["eta_z"] = eta_at(s, model, errors, spec).tolist() if model.distances else []
        out["piston_rms_drawn"] = float(np.sqrt(np.mean(errors["piston"] ** 2)))
        if not model.launch:
            return {"values": {}, **out, "provenance": None, "launch_seconds": 0.0}
        numerical = _with_errors(numerical, model, errors)
    values, prov, seconds = _launch(s, spec, numerical)
    return {"values": values, **out, "provenance": prov, "launch_seconds": seconds}


def run_point(scenario, point: dict, seed=None, spec: LaunchSpec | None = None) -> dict:
    """Run one study point: ``scenario`` with ``point``'s keys replaced, launched as ``spec`` says.

    Bit-identity: BLAS runs on one thread inside a point (threadpoolctl): the 2-D
    engine's matrix Fourier transforms (zoom operator) are BLAS products whose
    summation order, hence last bits, depends on OpenBLAS's thread count (measured:
    η differed by 2.3e-10 between a 2-thread process and a worker); the workers use
    the cores instead. FFTs on the calling thread use scipy.fft, whose result does not
    depend on the process or its threads (pyfftw's FFTW_MEASURE plans are chosen by
    timing and may differ between processes). The default numerical η (1-D Hankel)
    uses neither, so its points equal ``lightsail launch`` bit for bit; a 2-D η equals
    a single launch run with ``OPENBLAS_NUM_THREADS=1``.

    Parameters
    ----------
    scenario : kinematics.Scenario
        The study's base scenario.
    point : dict
        Scenario key -> SI value for this point.
    seed : numpy.random.SeedSequence, int or None
        The point's own random stream (Monte Carlo: one spawned child per draw).
    spec : LaunchSpec, optional
        Launch options (default: numerical η, nothing random).

    Returns
    -------
    dict
        ``status`` ("ok" or "error"), ``error`` (one line or None), ``traceback``,
        ``values`` (:data:`VARIABLES` name -> float), ``eta_z`` (Monte Carlo),
        ``provenance`` of the launch, ``warnings`` (the point's warnings, kept in the record
        instead of printed by the worker), ``host``, ``pid``, ``seconds`` (wall time).
    """
    spec = spec or LaunchSpec()
    start = time.perf_counter()
    base = {"host": socket.gethostname(), "pid": os.getpid(), "point": dict(point)}
    try:
        with use_backend("scipy"), threadpool_limits(limits=1, user_api="blas"), \
                warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            record = {"status": "ok", "error": None, "traceback": None, **_compute(scenario, point, seed, spec)}
        record["warnings"] = sorted({" ".join(str(w.message).split()) for w in caught})
    except Exception as e:  # noqa: BLE001 - a failing point is recorded, the study goes on
        record = {"status": "error", "error": f"{type(e).__name__}: {' '.join(str(e).split())}",
                  "traceback": traceback.format_exc(), "values": {}, "provenance": None}
    return {**base, **record, "seconds": time.perf_counter() - start}
