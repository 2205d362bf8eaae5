"""``lightsail launch``: the relativistic launch (seed eqs. 7-12) fed by an η(z) source.

A thin shell over :func:`lightsail.launch.launch`: options become the library's
arguments, the result is written with :meth:`~lightsail.launch.LaunchResult.write`
(the folder's files are described in :mod:`lightsail.launch`), and ``summary.json``
or a few human-readable lines are printed.
"""

from __future__ import annotations

import contextlib
import math
import sys
from types import MappingProxyType

from lightsail.commands._options import (aperture_name, aperture_option, beam_name, eta_a_source, eta_source,
                                         focus_setting, scenario_item, scenario_setting)
from lightsail.errors import InputError
from lightsail.memory import add_memory_option
from lightsail.throttle import add_throttle_options
from lightsail.output import check_output_folder
from lightsail.units import angle, positive_quantity, quantity

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "launch"
HELP = ("Integrate the relativistic light-sail launch (seed eqs. 7-12) with η from wave optics, "
        "Parkin's closed form or a constant; writes time series, summary.json and a Fig.-3 panel.")
DEFAULT_OUT = "launch-out"
EXAMPLES = ("lightsail launch --eta closed-form --t-end 600s --out launch-closed --json",
            "lightsail launch --eta-a atmosphere --segment-size 10cm --piston-noise 20nm --zenith 30deg --out launch-ao")
APERTURE_OPTION_UNITS = MappingProxyType({"inner_diameter": "m", "segment_size": "m", "gap": "m", "obscuration": "",
                                          "fill": "", "n": "", "n_out": "", "piston": "m", "tip": "rad",
                                          "tilt": "rad"})
"""--aperture-option keys read as numbers: a length or angle needs its unit ("100 m", "5 nm", "1 urad";
piston/tip/tilt one value for every segment), the others are plain numbers."""
APERTURE_OPTION_KEYS = (*APERTURE_OPTION_UNITS, "method", "memory_budget")
"""--aperture-option keys: the projector's geometry and errors (:class:`waveoptics.projector.Projector`
fields other than launch's own options) and the 2-D sampling of :func:`waveoptics.tabulate.efficiency_table`."""


def add_arguments(parser) -> None:
    """Options of ``lightsail launch``."""
    parser.add_argument("scenario", nargs="?", default=None, metavar="SCENARIO.toml",
                        help="scenario file (keys with units; omitted keys take the seed's Table 3); "
                             "default: Table 3 with D_b = 4 km")
    parser.add_argument("--eta", default=None, metavar="SOURCE", type=eta_source,
                        help="efficiency source: closed-form, numerical or constant:X (default: numerical, "
                             "with the closed form overlaid)")
    parser.add_argument("--beam", default="uniform", type=beam_name, help="beam for --eta numerical (default: uniform)")
    parser.add_argument("--truncation", type=float, default=None,
                        help="Gaussian 1/e² radius / aperture radius w/a [1] for --beam gaussian (no default)")
    parser.add_argument("--aperture", default="circular", type=aperture_name,
                        help="projector aperture for --eta numerical: circular, annular or hexagonal (default: circular)")
    parser.add_argument("--aperture-option", action="append", default=[], metavar="KEY=VALUE",
                        type=aperture_option(APERTURE_OPTION_UNITS, APERTURE_OPTION_KEYS),
                        help='aperture option for --eta numerical, e.g. inner_diameter="1 km", '
                             'segment_size="100 m", gap="5 cm" (repeatable; default: none)')
    parser.add_argument("--focus", default="sail", type=focus_setting("--focus"),
                        help="focus for --eta numerical: sail, none, schedule or a distance with its unit, "
                             "e.g. 1.9e8m (default: sail)")
    parser.add_argument("--eta-points", type=int, default=32, metavar="N",
                        help="initial log-spaced distances of the numerical η table, refined until its "
                             "spline is within 1e-6 (default 32)")
    parser.add_argument("--eta-tolerance", type=float, default=None, metavar="TOL",
                        help="spline tolerance of the numerical η table (default: waveoptics' 5e-7; "
                             "1e-4 is ~10× faster, e.g. for 2-D segmented apertures)")
    parser.add_argument("--eta-a", default="scenario", metavar="SOURCE", type=eta_a_source,
                        help="atmospheric transmission η_a: 'scenario' (the scenario's value, Table 3: 1), a "
                             "number in (0, 1], or 'atmosphere': the coherent fraction of an AO-corrected "
                             "segmented projector through HV5/7 (see --segment-size, --zenith, --piston-noise, "
                             "--tilt-noise, --outer-scale); default: scenario")
    parser.add_argument("--segment-size", default=0.1, type=positive_quantity("m", "--segment-size"),
                        metavar="LENGTH", help="flat-to-flat segment width for --eta-a atmosphere (default: 10cm)")
    parser.add_argument("--zenith", default=0.0, type=angle("--zenith"), metavar="ANGLE",
                        help="zenith angle for --eta-a atmosphere, with its unit: 30deg, 0.5rad (default: 0)")
    parser.add_argument("--piston-noise", default=0.0, type=quantity("m", "--piston-noise"), metavar="LENGTH",
                        help="residual piston OPD rms per segment after AO for --eta-a atmosphere [m], e.g. 20nm")
    parser.add_argument("--tilt-noise", default=0.0, type=angle("--tilt-noise"), metavar="ANGLE",
                        help="residual tip/tilt rms per axis per segment after AO for --eta-a atmosphere [rad], e.g. 50nrad")
    parser.add_argument("--outer-scale", default=math.inf, type=positive_quantity("m", "--outer-scale"),
                        metavar="LENGTH", help="outer scale L0 for --eta-a atmosphere (default: Kolmogorov)")
    parser.add_argument("--t-end", default=None, metavar="TIME", type=positive_quantity("s", "--t-end"),
                        help="launch duration with its unit, e.g. 600s (default: the scenario's)")
    parser.add_argument("--dt-out", default="1 s", metavar="TIME", type=positive_quantity("s", "--dt-out"),
                        help="output interval with its unit (default: 1s)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", type=scenario_setting,
                        help='override a scenario key with its unit, e.g. --set laser_power="100 GW" (repeatable; default: none; '
                             'the launch title lists every change)')
    parser.add_argument("--no-stop-at-vf", action="store_true",
                        help="keep going after v reaches v_f (default: stop there, as the seed's loop does)")
    _add_output_options(parser)
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no status lines on stderr")
    parser.add_argument("--progress", action="store_true",
                        help="progress even when stderr is not a terminal (plain lines, one per 10 s, for logs)")
    add_throttle_options(parser)


def _add_output_options(parser) -> None:
    """--out, --overwrite, --memory-budget, --json and --no-plot."""
    parser.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output folder (default: ./{DEFAULT_OUT})")
    parser.add_argument("--overwrite", action="store_true",
                        help="write into an --out folder that lightsail did not make (files of the same names "
                             "replaced, others kept); a folder an earlier launch made is replaced whole without it")
    add_memory_option(parser)
    parser.add_argument("--json", action="store_true", help="print summary.json to stdout")
    parser.add_argument("--no-plot", action="store_true",
                        help="do not draw launch.png (the figure is otherwise drawn by a second process "
                             "started with the launch, off the critical path)")


def _overrides(args) -> dict:
    """Scenario overrides from ``--set KEY=VALUE`` and ``--t-end``; a dimensional value
    needs its unit ("--set sail_diameter needs a unit, e.g. 2m")."""
    from lightsail.units import to_si

    changes = dict(scenario_item(item) for item in args.set)
    if args.t_end is not None:
        changes["t_end"] = to_si(args.t_end, "s", "--t-end")
    return changes


def _eta_a(args, overrides: dict):
    """The η_a source: ``--eta-a``, or ``--set eta_a=X`` (taken out of the overrides)."""
    if "eta_a" not in overrides:
        return args.eta_a
    if args.eta_a != "scenario":
        raise InputError("give η_a once: --eta-a or --set eta_a, not both")
    return overrides.pop("eta_a")


def _numerical(args):
    from lightsail.eta import NumericalOptions
    from lightsail.units import key_values

    return NumericalOptions(beam=args.beam, truncation=args.truncation, focus=args.focus,
                            eta_points=args.eta_points, aperture=args.aperture,
                            aperture_options=key_values(args.aperture_option, "--aperture-option",
                                                         APERTURE_OPTION_UNITS),
                            tolerance=args.eta_tolerance)


def _ao(args):
    from lightsail.eta_a import SegmentAO

    return SegmentAO(segment_size=args.segment_size, zenith=args.zenith, piston_noise=args.piston_noise,
                     tilt_noise=args.tilt_noise, outer_scale=args.outer_scale)


def _log(args, text: str) -> None:
    if not args.quiet:
        print(f"launch: {text}", file=sys.stderr, flush=True)


def _human(summary: dict) -> str:
    lines = [f"launch: {summary.get('title') or summary['scenario']['name']}"]
    for s in summary["runs"]:
        t_sw = f"{s['t_alpha_switch_s']:.1f} s" if s["t_alpha_switch_s"] is not None else "not crossed"
        t_vf = f"{s['t_vf_s']:.1f} s" if s["t_vf_s"] is not None else "not reached"
        lines.append(f"  η {s['label']}: β = {s['beta_end']:.4f} at t = {s['t_end_s']:.0f} s, "
                     f"r = {s['distance_end_m']:.4g} m, a0 = {s['accel_start_m_s2']:.4g} m/s² "
                     f"({s['accel_start_g']:.0f} g), α switch {t_sw}, v_f {t_vf}, "
                     f"E_delivered = {s['energy_delivered_j']:.4g} J")
    lines.append(f"  wrote {summary['out_dir']}")
    return "\n".join(lines)


LAUNCH_BYTES_PER_SAMPLE = 3 * 2**10
"""Peak memory per output sample [bytes]: ru_maxrss grew 2.9 KiB per sample from 601 to
60001 samples (columns, astropy tables, CSV/ECSV text and the figure)."""
LAUNCH_BASE_BYTES = 200 * 2**20
"""Peak memory of a launch independent of its samples (η table, solver, figure) [bytes]."""


def _max_samples(args, overrides: dict, dt_out: float) -> int:
    """The output samples that fit --memory-budget; a launch that cannot stop before
    --t-end (--no-stop-at-vf) is refused here, before the η table is built."""
    from lightsail.memory import budget_bytes, check_memory
    from lightsail.scenario import resolve_scenario

    budget = budget_bytes(args.memory_budget)
    fit = max(int((budget - LAUNCH_BASE_BYTES) / LAUNCH_BYTES_PER_SAMPLE), 0)
    t_end = overrides.get("t_end")
    if t_end is None:
        t_end = resolve_scenario(args.scenario).t_end
    if args.no_stop_at_vf:
        samples = t_end / dt_out + 2
        check_memory(LAUNCH_BASE_BYTES + samples * LAUNCH_BYTES_PER_SAMPLE, budget,
                     f"--t-end {t_end:.6g} s at --dt-out {dt_out:.6g} s ({samples:.4g} output samples)",
                     f"{fit} samples fit: --dt-out >= {t_end / max(fit - 2, 1):.3g} s")
    if fit < 3:
        check_memory(LAUNCH_BASE_BYTES + 3 * LAUNCH_BYTES_PER_SAMPLE, budget, "a launch")
    return fit


@contextlib.contextmanager
def _memory_refusal(args):
    """kinematics' OutputSizeError (too many samples for the budget) as one line naming the budget."""
    from kinematics.integrate import OutputSizeError
    from lightsail.memory import budget_bytes, format_bytes

    try:
        yield
    except OutputSizeError as e:
        raise InputError(f"{e}: that many samples would not fit --memory-budget "
                         f"{format_bytes(budget_bytes(args.memory_budget))}") from e


def run(args) -> int:
    """Run ``lightsail launch``; returns 0 (bad input raises an InputError → exit 2)."""
    with _figure_worker(args) as figure:  # first: its matplotlib import overlaps everything below
        return _checked_run(args, figure)


def _checked_run(args, figure) -> int:
    """:func:`run` with the figure worker started: the options checked, then :func:`_run`."""
    from lightsail.throttle import check_throttle_options
    from lightsail.units import duration

    dt_out = duration(args.dt_out, "--dt-out")
    check_throttle_options(args.max_temperature, args.peak_to_mean)
    out_dir = check_output_folder(args.out, command=NAME, overwrite=args.overwrite)
    eta = "numerical" if args.eta is None else args.eta
    overrides = _overrides(args)
    max_samples = _max_samples(args, overrides, dt_out)
    return _run(args, out_dir, eta, overrides, dt_out, max_samples, figure)


def _figure_worker(args):
    """The :class:`~lightsail.figures.LaunchFigureWorker` that draws launch.png while the
    launch runs (it imports matplotlib on the other core), or nothing with ``--no-plot``."""
    if args.no_plot:
        return contextlib.nullcontext()
    from lightsail.figures import LaunchFigureWorker

    return LaunchFigureWorker()


def _run(args, out_dir, eta, overrides, dt_out, max_samples, figure) -> int:
    """The launch, its files and its report, after the options are checked (:func:`run`)."""
    from lightsail.launch import launch
    from lightsail.output import dumps_json
    from lightsail.progress import from_args

    with from_args(args, "launch: numerical η table", unit="distance", grows=True) as progress, \
            _memory_refusal(args):
        result = launch(args.scenario, eta=eta, compare=("closed-form",), numerical=_numerical(args),
                        eta_a=_eta_a(args, overrides), ao=_ao(args), dt_out=dt_out,
                        stop_at_vf=not args.no_stop_at_vf, progress=progress, max_samples=max_samples,
                        **overrides)
    record = result.summary["eta_a_source"]
    if record["source"] != "scenario":
        _log(args, f"η_a = {record['eta_a']:.4g} ({record['source']})")
    for r in result.runs:
        _log(args, f"{r.label}: integrated in {r.seconds:.3f} s")
    extra = {}
    if args.max_temperature is not None:
        from lightsail.throttle import throttled_files

        th, extra = throttled_files(result, args.max_temperature, peak_to_mean=args.peak_to_mean)
    result.write(out_dir, extra=extra, overwrite=args.overwrite, plot=not args.no_plot, figure=figure)
    if args.max_temperature is not None:
        _log(args, f"throttled to T <= {th['max_temperature_K']:g} K: release at {th['t_throttle_release_s']} s, "
                   f"beta_end = {th['beta_end']:.4f} (unthrottled hottest point "
                   f"{th['temperature_peak_unthrottled_K']:.0f} K)")
    summary = result.summary_at(out_dir)
    print(dumps_json(summary) if args.json else _human(summary))
    return 0
