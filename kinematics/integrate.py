"""Integrate a launch: adaptive DOP853 with events, and the seed's fixed-step scheme.

``eta`` is any callable η_b(z) [dimensionless] of the distance z [m] (vectorised over
arrays; scalar calls are made by the adaptive solver). If it also has a method
``extras(z) -> dict[str, array]`` (e.g. Parkin's ``alpha``), those outputs are recorded
in the trajectory; the ``alpha`` column is NaN otherwise.

Both integrators return a frozen :class:`Trajectory` whose columns (SI, see
:data:`COLUMNS`) are evaluated from the state at the output times:
``t, r, v, beta, a, gamma, eta_b, P_b, P_s, F_s, alpha, lambda_sail``.

References
----------
Seed paper eqs. 7–15; E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary
Differential Equations I* (2nd ed., 1993), §II.10 (DOP853) and §II.6 (dense output).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.integrate import solve_ivp

from .rhs import C, launch_rhs, state_from_velocity
from .scenario import Scenario

__all__ = ["COLUMNS", "IntegrationError", "OutputSizeError", "LaunchEvents", "Trajectory", "integrate_launch",
           "integrate_fixed_step", "derived_columns", "eta_array"]

COLUMNS = {
    "t": ("s", "time since the start of the launch"),
    "r": ("m", "projector-to-sail distance z"),
    "v": ("m / s", "sail velocity"),
    "beta": ("", "v / c"),
    "a": ("m / s2", "acceleration dv/dt (seed eq. 13)"),
    "gamma": ("", "Lorentz factor (seed eq. 11)"),
    "eta_b": ("", "beam transfer efficiency"),
    "P_b": ("W", "power coupled to the sail, projector frame (seed eq. 7)"),
    "P_s": ("W", "power at the sail P'_s, Doppler-reduced (seed eq. 9)"),
    "F_s": ("N", "force on the sail (seed eq. 10)"),
    "alpha": ("", "Parkin's alpha from the eta source (NaN if it gives none)"),
    "lambda_sail": ("m", "drive wavelength received at the receding sail"),
}
"""Trajectory columns: name -> (astropy unit string, description)."""


class IntegrationError(ValueError):
    """The solver failed (usually a non-finite or out-of-range η, or too large a dt)."""


@dataclass(frozen=True)
class LaunchEvents:
    """Times at which the launch crossed chosen thresholds (None: not reached).

    Attributes
    ----------
    t_stop : float
        Time the integration stopped [s].
    stopped_by : str
        ``"t_end"`` or ``"v_f"``.
    t_vf : float or None
        First time v >= v_f [s].
    breakpoints : tuple of (z [m], t [s] or None)
        Distances at which the solver restarted (e.g. a closed form's branch switch).
    switches : tuple of tuple of float
        Zero crossings [s] of each switch callable g(z).
    eta_levels : tuple of (level, t [s] or None)
        First time η_b fell to or below each level.
    """

    t_stop: float
    stopped_by: str
    t_vf: float | None = None
    breakpoints: tuple = ()
    switches: tuple = ()
    eta_levels: tuple = ()


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A launch sampled at output times (SI arrays, one per :data:`COLUMNS` entry).

    Attributes
    ----------
    t, r, v, beta, a, gamma, eta_b, P_b, P_s, F_s, alpha, lambda_sail : numpy.ndarray
        See :data:`COLUMNS` for units and meaning.
    events : LaunchEvents
        Event times.
    method : str
        Integrator and its settings.
    n_eval : int
        Number of right-hand-side (η) evaluations.
    extras : dict
        Further outputs of ``eta.extras`` at the output times.
    scenario : Scenario
        The launch that was integrated.
    energy_delivered : float
        ∫ P_b dt over lab time from 0 to the last output [J]: beam energy landing on
        the sail, counted at the projector (adaptive: Gauss–Legendre on the dense
        output, independent of the output times; fixed step: Simpson on the records).
    energy_sail_frame : float
        ∫ P'_s dτ, dτ = dt/γ [J]: energy the sail receives in its own frame. Exactly
        m c² (φ − φ0)/(A + 2R) for any η (P'_s/γ = m c²/(A + 2R) dφ/dt), which the
        tests use as a check.
    """

    t: np.ndarray
    r: np.ndarray
    v: np.ndarray
    beta: np.ndarray
    a: np.ndarray
    gamma: np.ndarray
    eta_b: np.ndarray
    P_b: np.ndarray
    P_s: np.ndarray
    F_s: np.ndarray
    alpha: np.ndarray
    lambda_sail: np.ndarray
    events: LaunchEvents
    method: str
    n_eval: int
    scenario: Scenario
    extras: dict = field(default_factory=dict)
    energy_delivered: float = math.nan
    energy_sail_frame: float = math.nan

    def columns(self) -> dict:
        """The time-series columns in :data:`COLUMNS` order."""
        return {name: getattr(self, name) for name in COLUMNS}


def eta_array(eta, z) -> np.ndarray:
    """η evaluated on an array of distances, vectorised if the callable allows it."""
    z = np.asarray(z, dtype=float)
    try:
        out = np.asarray(eta(z), dtype=float)
    except (TypeError, ValueError):
        out = np.array([float(eta(float(zi))) for zi in z.ravel()]).reshape(z.shape)
    return np.broadcast_to(out, z.shape).astype(float)


def _check_eta(eta_b: np.ndarray, z: np.ndarray) -> None:
    bad = ~np.isfinite(eta_b) | (eta_b < 0) | (eta_b > 1 + 1e-12)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise IntegrationError(f"eta_b must be finite and in [0, 1], got {eta_b[i]!r} at z = {z[i]!r} m; "
                               "check the efficiency source")


def derived_columns(t, z, phi, eta, scenario: Scenario) -> dict:
    """All :data:`COLUMNS` from times t [s], distances z [m] and rapidities φ.

    References
    ----------
    Seed paper eqs. 7–13; λ_sail = λ0 √((1+β)/(1−β)) = λ0 e^φ (longitudinal Doppler
    shift seen by a receding observer).
    """
    t, z, phi = (np.asarray(x, dtype=float) for x in (t, z, phi))
    eta_b = eta_array(eta, z)
    _check_eta(eta_b, z)
    extras = {k: np.broadcast_to(np.asarray(v, dtype=float), z.shape).copy()
              for k, v in (eta.extras(z) if hasattr(eta, "extras") else {}).items()}
    gamma = np.cosh(phi)
    P_b = scenario.eta_a * eta_b * scenario.laser_power
    P_s = P_b * np.exp(-2.0 * phi)
    F_s = P_s * (scenario.absorptivity + 2.0 * scenario.reflectivity) / C
    return {"t": t, "r": z, "v": C * np.tanh(phi), "beta": np.tanh(phi), "a": F_s / (scenario.mass * gamma**3),
            "gamma": gamma, "eta_b": eta_b, "P_b": P_b, "P_s": P_s, "F_s": F_s,
            "alpha": extras.pop("alpha", np.full(z.shape, np.nan)),
            "lambda_sail": scenario.wavelength * np.exp(phi), "_extras": extras}


def _trajectory(cols: dict, events: LaunchEvents, method: str, n_eval: int, scenario: Scenario,
                energies=None) -> Trajectory:
    extras = cols.pop("_extras")
    arrays = {k: np.array(v, dtype=float) for k, v in cols.items()}
    for a in list(arrays.values()) + list(extras.values()):
        a.setflags(write=False)
    if energies is None:  # Simpson on the recorded samples
        from scipy.integrate import simpson

        t = arrays["t"]
        energies = (float(simpson(arrays["P_b"], x=t)), float(simpson(arrays["P_s"] / arrays["gamma"], x=t)))
    return Trajectory(**arrays, events=events, method=method, n_eval=n_eval, scenario=scenario, extras=extras,
                      energy_delivered=energies[0], energy_sail_frame=energies[1])


def _energies(segments, t_stop: float, eta, scenario: Scenario, piece: float = 10.0, order: int = 16) -> tuple:
    """(∫ P_b dt, ∫ P'_s dτ) [J] by Gauss–Legendre on each segment's dense output, in
    pieces of at most ``piece`` seconds (η is smooth within a segment)."""
    x, w = np.polynomial.legendre.leggauss(order)
    starts = [0.0] + [end for end, _ in segments[:-1]]
    e_b = e_s = 0.0
    for (end, sol), start in zip(segments, starts):
        end = min(end, t_stop)
        if end <= start:
            continue
        edges = np.linspace(start, end, int(math.ceil((end - start) / piece)) + 1)
        half = np.diff(edges)[:, None] / 2
        t = (edges[:-1, None] + half * (x + 1)).ravel()
        z, phi = sol(t)
        p_b = scenario.eta_a * eta_array(eta, z) * scenario.laser_power
        wt = (half * w).ravel()
        e_b += float(np.sum(wt * p_b))
        e_s += float(np.sum(wt * p_b * np.exp(-2 * phi) / np.cosh(phi)))
    return e_b, e_s


def _event(fun, *, terminal=False, direction=0.0):
    fun.terminal, fun.direction = terminal, direction
    return fun


class OutputSizeError(ValueError):
    """The output sampling would hold more samples than allowed (``max_samples``)."""


def _check_samples(t_stop: float, dt_out: float, output_times, max_samples) -> None:
    if max_samples is None or output_times is not None or not dt_out > 0:
        return
    n = t_stop / dt_out + 2
    if n > max_samples:
        raise OutputSizeError(f"dt_out = {dt_out:.6g} s over the {t_stop:.6g} s launch gives {n:.4g} output samples, "
                              f"more than the {max_samples:.4g} allowed; use dt_out >= "
                              f"{t_stop / max(max_samples - 2, 1):.3g} s")


def _output_times(t_stop: float, dt_out: float, output_times) -> np.ndarray:
    if output_times is None:
        if not dt_out > 0:
            raise ValueError(f"dt_out must be > 0 s, got {dt_out!r}")
        n = int(math.floor(t_stop / dt_out * (1 + 1e-12)))
        times = np.arange(n + 1) * dt_out
        return times if abs(times[-1] - t_stop) <= 1e-9 * max(t_stop, 1) else np.append(times, t_stop)
    times = np.asarray(output_times, dtype=float)
    if times.ndim != 1 or np.any(np.diff(times) < 0) or np.any(times < 0):
        raise ValueError("output_times must be a 1-D non-decreasing array of times >= 0 s")
    return times[times <= t_stop * (1 + 1e-12)]


def integrate_launch(scenario: Scenario, eta, *, t_end=None, dt_out: float = 1.0, output_times=None,
                     stop_at_vf: bool = True, breakpoints=(), switch_events=(), eta_levels=(),
                     rtol: float = 1e-11, atol_z: float = 1e-6, max_step=None, progress=None,
                     max_samples=None) -> Trajectory:
    """Integrate seed eqs. 7–12 with scipy's DOP853 (8th order, error-controlled).

    Parameters
    ----------
    scenario : Scenario
        Sail, projector and initial conditions.
    eta : callable
        η_b(z) [dimensionless] for z [m]; optional ``eta.extras(z)``.
    t_end : float, optional
        End time [s]; default ``scenario.t_end``.
    dt_out : float
        Output interval [s] (results do not depend on it: they come from the dense
        output of steps chosen by error control alone).
    output_times : array, optional
        Explicit non-decreasing output times [s] instead of ``dt_out`` (times after
        the integration stopped, e.g. at v_f, are dropped).
    stop_at_vf : bool
        Stop when v reaches ``scenario.v_f`` (the seed's loop condition).
    breakpoints : sequence of float
        Distances z [m] where η has a kink or jump (e.g. the closed form's branch
        switch): the solver stops there exactly and restarts, and records the time.
    switch_events : sequence of callable
        g(z): zero crossings are located and recorded (no restart).
    eta_levels : sequence of float
        Record the first time η_b falls to or below each level.
    rtol, atol_z : float
        Relative tolerance, and absolute tolerance on z [m] (on the rapidity: 1e-15).
    max_step : float, optional
        Largest step [s]; default (t_end)/20, so no feature of η is stepped over.
    progress : callable, optional
        ``progress(done, total)`` in whole seconds of launch time.
    max_samples : int, optional
        Most output samples allowed (a memory bound checked once the stop time is
        known, before the output arrays are allocated).

    Returns
    -------
    Trajectory

    Raises
    ------
    IntegrationError
        If the solver fails or η leaves [0, 1].
    OutputSizeError
        If the output would hold more than ``max_samples`` samples.

    References
    ----------
    Seed paper eqs. 7–12; Hairer, Nørsett & Wanner (1993) §II.10 (DOP853).
    """
    t_end = scenario.t_end if t_end is None else float(t_end)
    if not t_end > 0:
        raise ValueError(f"t_end must be > 0 s, got {t_end!r}")
    fun = functools.partial(_rhs, eta=eta, accel_scale=scenario.accel_scale)
    phi_f = math.atanh(scenario.v_f / C)
    pending = sorted(float(z) for z in breakpoints if float(z) > scenario.r0)
    log = _EventLog(levels={float(x): (0.0 if eta_array(eta, scenario.r0) <= x else None) for x in eta_levels},
                    switches=[[] for _ in switch_events])
    opts = dict(method="DOP853", rtol=rtol, atol=[atol_z, 1e-15], dense_output=True,
                max_step=t_end / 20 if max_step is None else max_step)
    t0, y0, segments = 0.0, state_from_velocity(scenario.r0, scenario.v0), []
    while True:
        events = _segment_events(eta, phi_f, (log.t_vf is None, stop_at_vf), pending[:1], switch_events,
                                 [x for x, t in log.levels.items() if t is None])
        sol = _solve_segment(fun, t0, y0, t_end, events, opts)
        log.record(events, sol)
        segments.append((sol.t[-1], sol.sol))
        if progress is not None:
            progress(int(round(sol.t[-1])), int(round(t_end)))
        if sol.status != 1 or (stop_at_vf and log.t_vf is not None):
            break
        pending.pop(0)  # stopped at a breakpoint: restart from there
        t0, y0 = float(sol.t[-1]), sol.y[:, -1]
    _check_samples(float(segments[-1][0]), dt_out, output_times, max_samples)
    times = _output_times(float(segments[-1][0]), dt_out, output_times)
    y = _evaluate_dense(segments, times)
    events = log.events(float(segments[-1][0]), t_end, stop_at_vf, breakpoints)
    method = f"scipy solve_ivp DOP853, rtol={rtol:g}, atol_z={atol_z:g} m, dense output"
    energies = _energies(segments, float(times[-1]), eta, scenario)
    return _trajectory(derived_columns(times, y[0], y[1], eta, scenario), events, method, log.n_eval, scenario,
                       energies)


def _solve_segment(fun, t0, y0, t_end, events, opts):
    """One solve_ivp call from t0; failures become :class:`IntegrationError`."""
    try:
        sol = solve_ivp(fun, (t0, t_end), y0, events=[e for _, e in events], **opts)
    except ValueError as e:
        raise IntegrationError(f"launch integration failed after t = {t0:.6g} s: {e}") from e
    if sol.status < 0:
        raise IntegrationError(f"DOP853 failed at t = {sol.t[-1]:.6g} s: {sol.message}")
    return sol


@dataclass
class _EventLog:
    """Event times gathered over the solver segments of one launch (local to a call)."""

    levels: dict
    switches: list
    t_vf: float | None = None
    bp_times: dict = field(default_factory=dict)
    n_eval: int = 0

    def record(self, events, sol) -> None:
        self.n_eval += sol.nfev
        for (kind, fun), times in zip(events, sol.t_events):
            if len(times) == 0:
                continue
            if kind == "vf" and self.t_vf is None:
                self.t_vf = float(times[0])
            elif kind == "bp":
                self.bp_times[fun.key] = float(times[0])
            elif kind == "level" and self.levels[fun.key] is None:
                self.levels[fun.key] = float(times[0])
            elif kind == "switch":
                self.switches[fun.key].extend(float(x) for x in times)

    def events(self, t_stop, t_end, stop_at_vf, breakpoints) -> LaunchEvents:
        by_vf = stop_at_vf and self.t_vf is not None and t_stop < t_end
        return LaunchEvents(t_stop=t_stop, stopped_by="v_f" if by_vf else "t_end", t_vf=self.t_vf,
                            breakpoints=tuple((z, self.bp_times.get(z)) for z in sorted(float(b) for b in breakpoints)),
                            switches=tuple(tuple(x) for x in self.switches), eta_levels=tuple(self.levels.items()))


def _rhs(t, y, *, eta, accel_scale):
    return launch_rhs(t, y, eta, accel_scale)


def _segment_events(eta, phi_f, vf, next_bp, switch_events, open_levels):
    """(kind, event function) pairs for one solver segment; ``vf = (wanted, terminal)``."""
    out = []
    if vf[0]:
        out.append(("vf", _keyed(lambda t, y: y[1] - phi_f, None, terminal=vf[1], direction=1.0)))
    for z in next_bp:
        out.append(("bp", _keyed(lambda t, y, z=z: y[0] - z, z, terminal=True, direction=1.0)))
    for i, g in enumerate(switch_events):
        out.append(("switch", _keyed(lambda t, y, g=g: float(g(y[0])), i)))
    for level in open_levels:
        out.append(("level", _keyed(lambda t, y, x=level: float(eta(y[0])) - x, level, direction=-1.0)))
    return out


def _keyed(fun, key, *, terminal=False, direction=0.0):
    fun.key = key
    return _event(fun, terminal=terminal, direction=direction)


def _evaluate_dense(segments, times: np.ndarray) -> np.ndarray:
    """States (z, φ) at ``times`` from the per-segment dense-output interpolants."""
    ends = np.array([end for end, _ in segments])
    which = np.minimum(np.searchsorted(ends, times, side="left"), len(segments) - 1)
    y = np.empty((2, times.size))
    for i in np.unique(which):
        sel = which == i
        y[:, sel] = segments[i][1](times[sel])
    return y


def _seed_accel(z, v, eta, scenario: Scenario) -> np.ndarray:
    """Seed eqs. 7–13 as printed: a = c dβ/dt at states (z [m], v [m/s]) [m/s²]."""
    beta = v / C
    eta_b = eta_array(eta, z)
    _check_eta(eta_b, z)
    p_b = scenario.eta_a * eta_b * scenario.laser_power
    return (p_b * (1 - beta) / (1 + beta) * (scenario.absorptivity + 2 * scenario.reflectivity)
            * (1 - beta * beta) ** 1.5 / (scenario.mass * C))


def _seed_chunk(z0, v0, a0, slope, m, dt, eta, scenario, max_iter=80):
    """m steps of seed eqs. 13–15 from (z0, v0), solved as a fixed point.

    The recurrence v[n+1] = v[n] + a[n] dt, z[n+1] = z[n] + v[n+1] dt + a[n] dt²/2,
    a[n] = a(z[n], v[n]) is sequential, but a changes slowly: guess the chunk's states
    (constant a0), evaluate every a[n] at once, rebuild v and z by cumulative sums
    (``np.cumsum`` adds in order, so the sums are the sequential ones), and repeat
    until nothing changes beyond rounding. The k-th sweep is exact to
    O((L m dt)^k / k!) with L = |∂a/∂v| ≈ 3a/c, so 3–4 sweeps per 1-s chunk suffice.
    Returns (z, v, a, number of sweeps).
    """
    a = a0 + slope * np.arange(m)
    v = np.cumsum(np.concatenate(([v0], a * dt)))
    z = np.cumsum(np.concatenate(([z0], v[1:] * dt + 0.5 * a * dt * dt)))
    for sweep in range(max_iter):
        if not np.all(np.abs(v[:-1]) < C):
            raise IntegrationError(f"the seed's fixed-step scheme reached |v| >= c with dt = {dt!r} s; "
                                   "use a smaller dt")
        a = _seed_accel(z[:-1], v[:-1], eta, scenario)
        v_new = np.cumsum(np.concatenate(([v0], a * dt)))
        z_new = np.cumsum(np.concatenate(([z0], v_new[1:] * dt + 0.5 * a * dt * dt)))
        done = (np.max(np.abs(v_new - v)) <= 4e-16 * np.max(np.abs(v_new)) + 1e-300
                and np.max(np.abs(z_new - z)) <= 4e-16 * np.max(np.abs(z_new)))
        z, v = z_new, v_new
        if done:
            return z, v, a, sweep + 1
    raise IntegrationError(f"the fixed-step sweep did not converge in {max_iter} iterations "
                           f"(dt = {dt!r} s, {m} steps); use a smaller dt")


def integrate_fixed_step(scenario: Scenario, eta, *, dt=None, t_end=None, dt_out: float = 1.0,
                         stop_at_vf: bool = True, breakpoints=(), chunk_time: float = 1.0,
                         max_chunk_steps: int = 1 << 16, progress=None) -> Trajectory:
    """The seed's own fixed-step update (eqs. 13–15), first order in dt.

    a_n = c dβ/dt (eq. 12–13) at (r_n, v_n); v_{n+1} = v_n + a_n dt (eq. 14);
    r_{n+1} = r_n + v_{n+1} dt + a_n dt²/2 (eq. 15, with the updated velocity, as the
    seed prints it). Evaluated without a Python loop over steps (see
    :func:`_seed_chunk`), so dt = 1e-4 s over 600 s (6e6 steps) takes seconds.

    Parameters
    ----------
    scenario : Scenario
    eta : callable
        Vectorised η_b(z) [dimensionless], z [m].
    dt : float, optional
        Step [s]; default ``scenario.dt`` (the seed's 1e-6 s: 6e8 steps, minutes).
    t_end : float, optional
        End time [s]; default ``scenario.t_end``; rounded to a whole number of steps.
    dt_out : float
        Record every round(dt_out/dt) steps (and the last step) [s].
    stop_at_vf : bool
        Stop at the first step with v >= v_f (the seed's loop condition).
    breakpoints : sequence of float
        Distances [m] whose first crossing time is recorded.
    chunk_time, max_chunk_steps : float, int
        Steps solved together [s] and at most [steps] (memory ~ 50 bytes/step).
    progress : callable, optional
        ``progress(done_steps, total_steps)``.

    Returns
    -------
    Trajectory
        Columns at the recorded steps, derived from (r_n, v_n) as in eqs. 7–13.

    References
    ----------
    Seed paper eqs. 7–15 and Fig. 2 (flow chart).
    """
    dt = scenario.dt if dt is None else float(dt)
    t_end = scenario.t_end if t_end is None else float(t_end)
    if not (dt > 0 and t_end > 0):
        raise ValueError(f"dt and t_end must be > 0 s, got dt = {dt!r}, t_end = {t_end!r}")
    n_total = max(1, int(round(t_end / dt)))
    every = max(1, int(round(dt_out / dt)))
    m_chunk = int(min(max_chunk_steps, max(1, round(chunk_time / dt))))
    z, v, n = scenario.r0, scenario.v0, 0
    a_prev, slope = float(_seed_accel(np.array([z]), np.array([v]), eta, scenario)[0]), 0.0
    rec_z, rec_v, rec_n = [np.array([z])], [np.array([v])], [np.array([0])]
    pending = sorted(float(b) for b in breakpoints)
    bp_times, t_vf, n_eval = {}, None, 1
    while n < n_total:
        m = min(m_chunk, n_total - n)
        zs, vs, a, sweeps = _seed_chunk(z, v, a_prev, slope, m, dt, eta, scenario)
        n_eval += sweeps * m
        idx = np.arange(n, n + m + 1)
        if t_vf is None and np.any(vs >= scenario.v_f):
            k = int(np.argmax(vs >= scenario.v_f))
            t_vf = float(idx[k] * dt)
            if stop_at_vf:
                zs, vs, idx, n_total = zs[:k + 1], vs[:k + 1], idx[:k + 1], int(idx[k])
        for zb in pending:
            if zb not in bp_times and np.any(zs >= zb):
                bp_times[zb] = float(idx[int(np.argmax(zs >= zb))] * dt)
        keep = (idx[1:] % every == 0) | (idx[1:] == n_total)
        rec_z.append(zs[1:][keep]), rec_v.append(vs[1:][keep]), rec_n.append(idx[1:][keep])
        slope = float(a[-1] - a[0]) / max(1, len(a) - 1)
        z, v, n, a_prev = float(zs[-1]), float(vs[-1]), int(idx[-1]), float(a[-1]) + slope
        if progress is not None:
            progress(n, n_total)
    zr, vr, nr = (np.concatenate(x) for x in (rec_z, rec_v, rec_n))
    t_stop = float(n * dt)
    events = LaunchEvents(t_stop=t_stop, stopped_by="v_f" if (stop_at_vf and t_vf is not None
                                                              and t_stop < t_end - dt / 2) else "t_end",
                          t_vf=t_vf, breakpoints=tuple((zb, bp_times.get(zb)) for zb in pending))
    cols = derived_columns(nr * dt, zr, np.arctanh(vr / C), eta, scenario)
    cols["a"] = _seed_accel(zr, vr, eta, scenario)
    method = f"seed fixed-step eqs. 13-15, dt={dt:g} s ({n} steps)"
    return _trajectory(cols, events, method, n_eval, scenario)
