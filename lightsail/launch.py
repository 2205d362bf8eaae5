"""The relativistic launch (seed eqs. 7–12) fed by an η(z) source: the library API.

This is where the packages meet: :mod:`kinematics` integrates the motion given any
callable η_b(z); the η sources (:mod:`lightsail.eta`) come from :mod:`waveoptics`
(Parkin's closed form, seed eqs. 1–6, or the numerical wave-optics table) or are a
constant; η_a may come from :mod:`atmosphere` (:mod:`lightsail.eta_a`).

:func:`launch` runs the primary source and the comparison sources and returns a frozen
:class:`LaunchResult`; :meth:`LaunchResult.write` writes the launch folder:

``timeseries.ecsv`` / ``timeseries.csv``
    The primary run's columns ``t, r, v, beta, a, gamma, eta_b, P_b, P_s, F_s, alpha,
    lambda_sail`` (SI; units in the ECSV header, plain names), and
    ``timeseries_<source>.*`` for each comparison run. The CSV header names each
    column's unit, ``name [unit]`` (``t [s]``, ``v [m / s]``; a dimensionless column
    keeps its bare name: ``beta``). Both are written without astropy (the same ECSV
    bytes astropy writes; :func:`lightsail.output.ecsv_text`).
``summary.json``
    Key numbers of every run (written last: its presence means the folder is whole).
``launch.png``
    Fig.-3-style panels (a, v, r, P_b, F_s, β against t), all runs overlaid.
``scenario.toml``
    The scenario as run (reloadable with ``lightsail launch scenario.toml``).
``eta_numerical.ecsv``
    With the numerical η: the table's nodes (z, η, quadrature error estimate).

Energies in the summary: ``energy_delivered_j`` = ∫ P_b dt (lab time), the beam energy
landing on the sail as counted at the projector (seed eq. 7, light-travel time
ignored as in the seed); ``energy_sail_frame_j`` = ∫ P'_s dτ (dτ = dt/γ), the energy
the sail receives in its own frame; ``laser_energy_j`` = P_l t; and the sail's
kinetic energy (γ − 1) m c².
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lightsail.eta import NumericalOptions, alpha_switch_distance, make_eta, source_label

__all__ = ["LaunchRun", "LaunchResult", "launch", "launch_title", "run_launch", "launch_summary", "trajectory_table", "alpha_switch_crossing", "column_units", "ETA_LEVELS", "G0", "OUTPUT_PATTERNS"]

G0 = 9.80665  # standard gravity [m/s²] (CGPM 1901), for accelerations in g
ETA_LEVELS = (0.9, 0.5, 0.1)
OUTPUT_PATTERNS = ("timeseries*.ecsv", "timeseries*.csv", "eta_numerical.ecsv", "launch.png", "summary.json",
                   "scenario.toml")
"""Files a launch writes into its folder (the folder is replaced whole: none is left from an earlier run)."""


@dataclass(frozen=True, eq=False)
class LaunchRun:
    """One integrated launch with its η source and label.

    Attributes
    ----------
    label : str
    eta : callable
        The η_b(z) source.
    trajectory : kinematics.Trajectory
    seconds : float
        Wall time of the integration [s].
    z_switch : float
        Distance of Parkin's α switch for this scenario [m] (seed eq. 6).
    """

    label: str
    eta: object
    trajectory: object
    seconds: float
    z_switch: float = math.nan


def run_launch(scenario, eta, label: str, *, dt_out: float = 1.0, stop_at_vf: bool = True,
               max_samples=None) -> LaunchRun:
    """Integrate one launch with η-level events. Only a source with a kink (the closed
    form's branch switch) imposes a solver breakpoint; the time the sail passes Parkin's
    α switch is recorded for every source (a located event, no restart)."""
    from kinematics import integrate_launch

    z_sw = alpha_switch_distance(scenario)
    breakpoints = tuple(eta.breakpoints()) if hasattr(eta, "breakpoints") else ()
    switch = () if z_sw in breakpoints else (lambda z: z - z_sw,)
    start = time.perf_counter()
    tr = integrate_launch(scenario, eta, dt_out=dt_out, stop_at_vf=stop_at_vf, breakpoints=breakpoints,
                          switch_events=switch, eta_levels=ETA_LEVELS, max_samples=max_samples)
    return LaunchRun(label, eta, tr, time.perf_counter() - start, z_sw)


def alpha_switch_crossing(run: LaunchRun) -> tuple:
    """(z [m], t [s] or None): where and when the sail passes Parkin's α switch."""
    ev, z_sw = run.trajectory.events, run.z_switch
    for z, t in ev.breakpoints:
        if z == z_sw:
            return z, t
    times = ev.switches[0] if ev.switches else ()
    return z_sw, (times[0] if times else None)


def launch_summary(run: LaunchRun) -> dict:
    """Key numbers of one launch (SI; the keys name their units)."""
    from kinematics import C

    tr, s = run.trajectory, run.trajectory.scenario
    ev = tr.events
    z_sw, t_sw = alpha_switch_crossing(run)
    return {
        "label": run.label, "eta_source": run.eta.describe(), "method": tr.method, "n_eval": tr.n_eval,
        "runtime_s": run.seconds, "t_end_s": float(tr.t[-1]), "stopped_by": ev.stopped_by,
        "beta_end": float(tr.beta[-1]), "velocity_end_m_s": float(tr.v[-1]), "gamma_end": float(tr.gamma[-1]),
        "distance_end_m": float(tr.r[-1]), "accel_start_m_s2": float(tr.a[0]), "accel_start_g": float(tr.a[0] / G0),
        "accel_end_m_s2": float(tr.a[-1]), "eta_end": float(tr.eta_b[-1]),
        "t_alpha_switch_s": t_sw, "z_alpha_switch_m": z_sw,
        "t_alpha_switch_definition": "time the sail passes the distance where Parkin's alpha = 1.21748... "
                                     "(seed eq. 6 branch switch; the paper's knee), whatever the eta source",
        "t_accel_steepest_fall_s": float(tr.t[int(np.argmin(np.gradient(tr.a, tr.t)))]) if len(tr.t) > 2 else None,
        "t_vf_s": ev.t_vf, "v_f_m_s": s.v_f,
        "light_travel_time_end_s": float(tr.r[-1] / C),
        "t_eta_below_s": {str(level): t for level, t in ev.eta_levels},
        "energy_delivered_j": tr.energy_delivered,
        "energy_delivered_definition": "integral of P_b dt over lab time: beam energy landing on the sail, "
                                       "counted at the projector (seed eq. 7; light-travel time ignored)",
        "energy_sail_frame_j": tr.energy_sail_frame,
        "energy_sail_frame_definition": "integral of P'_s dtau (dtau = dt/gamma): energy received in the sail frame",
        "laser_energy_j": s.laser_power * float(tr.t[-1]),
        "kinetic_energy_end_j": float((tr.gamma[-1] - 1) * s.mass * C**2),
        "lambda_sail_end_m": float(tr.lambda_sail[-1]),
    }


def column_units() -> dict:
    """The time-series columns: name -> {"unit", "description"}."""
    from kinematics import COLUMNS

    return {k: {"unit": unit, "description": text} for k, (unit, text) in COLUMNS.items()}


def trajectory_table(run: LaunchRun, meta: dict | None = None):
    """One run's time series as an astropy Table with units and column descriptions."""
    from astropy.table import Table

    from kinematics import COLUMNS

    cols = run.trajectory.columns()
    table = Table([cols[k] for k in COLUMNS], names=list(COLUMNS),
                  units=[COLUMNS[k][0] or None for k in COLUMNS], meta=dict(meta or {}))
    for k, (_, text) in COLUMNS.items():
        table[k].description = text
    return table


def _slug(label: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in label)


@dataclass(frozen=True, eq=False)
class LaunchResult:
    """A launch: the primary run, the comparison runs and their summary.

    Attributes
    ----------
    runs : tuple of LaunchRun
        The primary η source first, then the comparison sources.
    summary : dict
        What ``summary.json`` holds (``out_dir`` is None until :meth:`write`).
    scenario : kinematics.Scenario
        The scenario as run (with η_a applied).
    """

    runs: tuple
    summary: dict
    scenario: object

    @property
    def trajectory(self):
        """The primary run's time series (astropy Table with units; ``timeseries.ecsv``)."""
        return self.table(0)

    def table(self, index: int = 0):
        """Run ``index``'s time series as an astropy Table with units and metadata."""
        return trajectory_table(self.runs[index], self._meta(index))

    def _meta(self, index: int) -> dict:
        """The table meta of run ``index`` (ECSV header ``meta``)."""
        run = self.runs[index]
        return {"scenario": self.scenario.as_dict(), "provenance": self.summary["provenance"],
                "eta_source": run.label, "method": run.trajectory.method}

    def _write_series(self, index: int, path, kind: str) -> None:
        """Run ``index``'s time series to ``path`` without astropy (the CLI's start-up):
        ``kind`` "ecsv" (the bytes astropy writes for :meth:`table`) or "csv" (headers
        ``name [unit]``, :func:`lightsail.output.unit_header`)."""
        from kinematics import COLUMNS
        from lightsail.output import atomic_write_text, csv_text, ecsv_text, unit_header

        cols = self.runs[index].trajectory.columns()
        if kind == "ecsv":
            text = ecsv_text({k: (cols[k], unit, desc) for k, (unit, desc) in COLUMNS.items()}, self._meta(index))
        else:
            text = csv_text({k: cols[k] for k in COLUMNS}, [unit_header(k, u) for k, (u, _) in COLUMNS.items()])
        atomic_write_text(path, text)

    def summary_at(self, folder) -> dict:
        """The summary as written into ``folder`` (``out_dir`` filled in)."""
        return {**self.summary, "out_dir": str(Path(folder))}

    def plot(self, path=None, *, title: str | None = None):
        """The Fig.-3-style panels as a matplotlib Figure (also saved to ``path`` if given)."""
        from lightsail.figures import launch_figure, save_figure

        fig = launch_figure(self.runs, title=title or self.summary.get("title"))
        if path is not None:
            save_figure(fig, path)
        return fig

    def write(self, folder, *, plot: bool = True, extra=None, overwrite: bool = False, figure=None) -> list:
        """Write the launch folder (module notes) by :func:`lightsail.output.write_folder`:
        complete in a temporary folder, then swapped in by one atomic rename, so a
        folder a launch made is replaced whole and a folder the user made is refused
        unless ``overwrite`` (then the files are written into it, others kept).
        ``extra`` maps further file names to writers (``throttled.csv``); ``figure``, a
        :class:`lightsail.figures.LaunchFigureWorker` started before the launch, draws
        ``launch.png`` in its own process: sent first, drawn while the other files are
        written, awaited before ``summary.json`` (drawn in-process if the worker fails;
        a writer that raises ends the worker first). Returns the written paths."""
        from lightsail.output import atomic_write_json, atomic_write_text, write_folder
        from lightsail.scenario import scenario_toml

        writers, png = {}, {}
        if plot:  # first: the worker draws while the other files are written
            writers["launch.png"] = lambda p: png.update(path=p, sent=_send_figure(figure, self, p))
        for i, run in enumerate(self.runs):
            stem = "timeseries" if i == 0 else f"timeseries_{_slug(run.label)}"
            writers[f"{stem}.ecsv"] = lambda p, i=i: self._write_series(i, p, "ecsv")
            writers[f"{stem}.csv"] = lambda p, i=i: self._write_series(i, p, "csv")
        for run in self.runs:
            if hasattr(run.eta, "node_table"):
                writers["eta_numerical.ecsv"] = lambda p, e=run.eta: e.node_table().write(p, format="ascii.ecsv")
        writers["scenario.toml"] = lambda p: atomic_write_text(p, scenario_toml(self.scenario))
        writers.update(extra or {})

        def summary(p):
            if plot and not (png["sent"] and figure.wait()):
                self.plot(png["path"])  # no worker, or it failed: drawn here
            atomic_write_json(p, self.summary_at(folder))
        writers["summary.json"] = summary
        if plot and figure is not None:  # an error or signal while it draws: end it before the folder goes
            writers = {name: (w if name == "launch.png" else _ending(figure, w)) for name, w in writers.items()}
        return write_folder(folder, writers, last="summary.json", command="launch", overwrite=overwrite)


def _ending(figure, write):
    """``write`` that, when it raises (Ctrl-C and SIGTERM included), first ends the
    figure worker, so nothing is still writing into the temporary folder as it is removed."""
    def guarded(path):
        try:
            write(path)
        except BaseException:
            figure.close()
            raise
    return guarded


def _send_figure(figure, result, path) -> bool:
    """Hand the launch figure to ``figure`` (a :class:`lightsail.figures.LaunchFigureWorker`
    or None) without waiting; True when it was sent."""
    if figure is None:
        return False
    figure.send(result.runs, result.summary.get("title"), path)
    return True


def launch_title(name: str, overrides: dict, eta_a_record: dict | None = None, numerical=None) -> str:
    """What was run, for titles and ``summary["title"]``: the scenario's name, every key
    changed from it with its unit, η_a with its source when not the scenario's, and the
    numerical η's aperture when it is not circular."""
    from kinematics import FIELDS
    from lightsail.units import si_text

    parts = [name]
    changes = [f"{k} = {v if isinstance(v, str) else si_text(v, FIELDS.get(k, ('',))[0])}"
               for k, v in overrides.items()]
    if changes:
        parts.append("changed: " + ", ".join(changes))
    if eta_a_record:
        how = eta_a_record["source"].split(":")[0]
        if how == "atmosphere":
            how = (f"HV5/7 with AO, {si_text(eta_a_record['segment_size_m'], 'm')} segments, zenith "
                   f"{math.degrees(eta_a_record['zenith_rad']):.3g}°")
        parts.append(f"η_a = {eta_a_record['eta_a']:.3g} ({how})")
    if numerical is not None and numerical.aperture != "circular":
        opts = dict(numerical.aperture_options)
        size = f", {si_text(opts['segment_size'], 'm')} segments" if "segment_size" in opts else ""
        parts.append(f"{numerical.aperture} aperture{size}")
    return "; ".join(parts)


def launch(scenario=None, *, eta="numerical", compare=("closed-form",), numerical: NumericalOptions | None = None,
           projector=None, eta_a="scenario", ao=None, dt_out: float = 1.0, stop_at_vf: bool = True, progress=None,
           max_samples=None, **overrides) -> LaunchResult:
    """Integrate the launch with η source ``eta`` and the ``compare`` sources beside it.

    Parameters
    ----------
    scenario : None, str, Path, dict or kinematics.Scenario
        None: the seed's Table 3 with D_b = 4 km; a TOML file; keys with units.
    eta : str, float or callable
        ``"numerical"`` (wave-optics table), ``"closed-form"`` (Parkin, seed eqs. 1–6),
        ``"constant:X"`` or a number X in [0, 1], or any η_b(z) callable [z in m].
    compare : sequence
        Further sources run for comparison (those equal to ``eta`` are skipped).
    numerical : NumericalOptions, optional
        Options of the numerical table (beam, focus, aperture, tolerance, ...).
    projector : lightsail.Projector or waveoptics.Projector, optional
        The projector of the numerical table (``NumericalOptions(projector=...)``;
        its diameter, when given, must be the scenario's ``aperture_diameter``).
    eta_a : str or float
        ``"scenario"``, a number in (0, 1] or ``"atmosphere"`` (with ``ao``, a
        :class:`lightsail.eta_a.SegmentAO`).
    dt_out : float
        Output interval [s].
    stop_at_vf : bool
        Stop at v_f (the seed's loop condition).
    progress : callable(done, total), optional
        Progress of the numerical table.
    max_samples : int, optional
        Most output samples per run (a memory bound; ``kinematics.integrate.OutputSizeError``,
        bad input, when the stop time over ``dt_out`` gives more).
    **overrides
        Scenario keys with units, e.g. ``laser_power="100 GW"``, ``t_end="300 s"``.

    Returns
    -------
    LaunchResult
    """
    from lightsail.eta import label_view, with_projector
    from lightsail.eta_a import atmospheric_transmission
    from lightsail.meta import provenance
    from lightsail.scenario import resolve_scenario, with_overrides

    numerical = with_projector(numerical, projector)
    s = resolve_scenario(scenario, **overrides)
    value, record = atmospheric_transmission(eta_a, s, ao)
    s = with_overrides(s, {"eta_a": value}) if record else s
    specs = [eta] + [c for c in compare if c != eta]
    sources = [(source_label(spec, numerical), make_eta(spec, s, numerical, progress=progress)) for spec in specs]
    runs = tuple(run_launch(s, e, label, dt_out=dt_out, stop_at_vf=stop_at_vf, max_samples=max_samples)
                 for label, e in sources)
    per_run = [launch_summary(r) for r in runs]
    prov = provenance()
    summary = {**per_run[0], "runs": per_run, "scenario": s.as_dict(), "out_dir": None, "columns": column_units(),
               "provenance": prov, "version": prov["version"],
               "eta_a_source": record or {"source": "scenario", "eta_a": s.eta_a},
               "title": launch_title(s.name, overrides, record,
                                     label_view(numerical) if "numerical" in specs else None)}
    return LaunchResult(runs, summary, s)
