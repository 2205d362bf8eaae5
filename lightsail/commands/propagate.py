"""``lightsail propagate``: build a source, plan and run one propagation, write the field."""

import json

import numpy as np

from lightsail.commands._options import add_focus_arguments, curvature_from_args
from lightsail.memory import add_memory_option, budget_bytes, check_memory
from lightsail.output import atomic_path, check_distinct, check_output_file, dumps_json
from lightsail.errors import InputError
from lightsail.units import positive_int, positive_quantity, quantity

NAME = "propagate"
HELP = "propagate one source beam through the planner and write the output field (npz) and an image"
EXAMPLES = ("lightsail propagate --source gaussian --w0 1cm --wavelength 1064nm --distance 10m --n 1024 --dx 0.1mm "
            "--out field.npz --plot field.png --log",
            "lightsail propagate --source flat-top --aperture circular --aperture-diameter 4km --n 1100 --dx 4m "
            "--wavelength 1060nm --distance 1.9e8m --focus 1.9e8m --window 4m --out sail.npz --plot sail.png")


def add_arguments(p) -> None:
    p.add_argument("--source", choices=["gaussian", "flat-top"], default="gaussian",
                   help="gaussian (with --w0) or flat-top (uniform over --aperture)")
    p.add_argument("--w0", type=positive_quantity("m", "--w0"), default=None,
                   help="Gaussian 1/e² intensity radius at the source [m], e.g. 1cm (required for --source gaussian; no default)")
    p.add_argument("--wavelength", required=True, type=positive_quantity("m", "--wavelength"), help="e.g. 1064nm")
    p.add_argument("--distance", required=True, type=positive_quantity("m", "--distance"),
                   help="propagation distance [m], e.g. 10m")
    p.add_argument("--n", required=True, type=positive_int("--n"), help="source grid side [samples], e.g. 1024")
    p.add_argument("--dx", required=True, type=positive_quantity("m", "--dx"), help="source pixel pitch [m], e.g. 0.1mm")
    p.add_argument("--power", type=positive_quantity("W", "--power"), default=1.0, help="source power [W]")
    p.add_argument("--aperture", choices=["none", "circular", "annular", "hexagonal"], default="none",
                   help="aperture transmission applied to the source")
    p.add_argument("--aperture-diameter", type=positive_quantity("m", "--aperture-diameter"), default=None,
                   help="aperture diameter [m], e.g. 4km (required with --aperture; no default)")
    p.add_argument("--obscuration", type=quantity("", "--obscuration"), default=0.0,
                   help="central obscuration (annular/hexagonal) as a fraction of the diameter [1]")
    p.add_argument("--segment-size", type=positive_quantity("m", "--segment-size"), default=None,
                   help="hexagon flat-to-flat width [m], e.g. 100m (required with --aperture hexagonal)")
    p.add_argument("--gap", type=quantity("m", "--gap"), default=0.0, help="gap between segments [m] (hexagonal)")
    p.add_argument("--window", type=positive_quantity("m", "--window"), default=None,
                   help="side of the observation window (default: the window that holds the propagated beam, "
                        "|M| D1 + 2 λ z f_max from the source's measured support and band limit)")
    p.add_argument("--window-dx", type=positive_quantity("m", "--window-dx"), default=None,
                   help="output pitch [m] (default: chosen by the planner from the constraints)")
    p.add_argument("--max-loss", type=_fraction, default=None,
                   help="fail (exit 2) when more than this fraction of the power leaves the output window, e.g. "
                        "1e-6 (default: warn on stderr above 1e-6)")
    add_memory_option(p)
    p.add_argument("--overwrite", action="store_true", help="replace existing --out / --plot files")
    add_focus_arguments(p)
    p.add_argument("--out", required=True, help="output .npz file (field, dx [m], wavelength [m], z [m], curvature [1/m], plan)")
    p.add_argument("--plot", default=None, help="irradiance image (PNG, 150 dpi; default: none); with --window the sail outline is drawn")
    p.add_argument("--log", action="store_true", help="--plot: log10 irradiance, 12 decades below the peak (default: linear)")
    p.add_argument("--sail-diameter", type=positive_quantity("m", "--sail-diameter"), default=None,
                   help="--plot with --window: diameter of the sail outline drawn [m] (default: the window side)")
    p.add_argument("--json", action="store_true", help="print the result summary as JSON")


LOSS_WARNING = 1e-6  # fraction of the power: above it the loss is reported on stderr and in the result


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"--max-loss must be a fraction in [0, 1), e.g. 1e-6, got {text!r}") from None
    if not 0 <= value < 1:
        raise InputError(f"--max-loss must be a fraction in [0, 1), e.g. 1e-6, got {text!r}")
    return value


def _transmission(args, grid):
    from waveoptics import apertures

    if args.aperture == "none":
        return None
    if args.aperture_diameter is None:
        raise InputError(f"--aperture {args.aperture} needs --aperture-diameter (e.g. 4km)")
    d = args.aperture_diameter
    if args.aperture == "circular":
        return apertures.circular(grid, d)
    if args.aperture == "annular":
        if not 0 < args.obscuration < 1:
            raise InputError(f"--obscuration must be in (0, 1) for an annulus, got {args.obscuration}")
        return apertures.annular(grid, d, args.obscuration * d)
    if args.segment_size is None:
        raise InputError("--aperture hexagonal needs --segment-size (flat-to-flat, e.g. 100m)")
    return apertures.hexagonal_segmented(grid, diameter=d, segment_size=args.segment_size, gap=args.gap,
                                         obscuration=args.obscuration)  # from_aperture checks the segments


def _require_resolved(grid, args, aperture) -> None:
    """The aperture (and its segments) must be resolved by the grid (waveoptics.apertures)."""
    from waveoptics.apertures import require_resolved

    require_resolved(grid, args.aperture_diameter, "--aperture-diameter", f"{args.aperture} aperture")
    if getattr(aperture, "segment_size", None) is not None:
        require_resolved(grid, aperture.segment_size, "--segment-size", "hexagonal segment")


def build_source(args):
    """The source Field described by the arguments."""
    from waveoptics import Grid
    from waveoptics import sources

    grid = Grid(args.n, args.dx)
    t = _transmission(args, grid)
    radius = (args.aperture_diameter or args.w0 or args.n * args.dx) / 2
    c = curvature_from_args(args, radius)
    if args.source == "gaussian":
        if args.w0 is None:
            raise InputError("--source gaussian needs --w0 (1/e² intensity radius, e.g. 1cm)")
        if args.aperture == "circular":  # the truncating aperture is checked resolved by gaussian()
            return sources.gaussian(grid, args.wavelength, w0=args.w0, power=args.power,
                                    aperture_diameter=args.aperture_diameter).replace(curvature=c)
        amp = sources.gaussian(grid, args.wavelength, w0=args.w0, power=args.power)
        if t is None:
            return amp.replace(curvature=c)
        _require_resolved(grid, args, t)
        return amp.replace(data=amp.data * getattr(t, "transmission", t), curvature=c)
    if t is None:
        raise InputError("--source flat-top needs an --aperture with --aperture-diameter")
    return sources.from_aperture(grid, args.wavelength, t, power=args.power).replace(curvature=c)


def _loss_check(args, result, plan) -> str:
    """Refuse a loss above --max-loss; return the warning printed (stderr) for one above 1e-6."""
    import sys

    lost = result.lost_fraction
    text = (f"{lost:.3g} of the power left the {plan.window:.6g} m output window "
            f"(absorbed {result.absorbed_fraction:.3g}, outside {result.outside_fraction:.3g})")
    if args.max_loss is not None and lost > args.max_loss:
        raise InputError(f"--max-loss {args.max_loss:g}: {text}; widen --window or raise --max-loss")
    if lost <= LOSS_WARNING:
        return ""
    print(f"lightsail propagate: warning: {text}", file=sys.stderr)
    return text


SOURCE_BYTES_PER_SAMPLE = 96
"""Peak memory of building the source and measuring its support and band limit, per
grid sample [bytes] (tracemalloc: 49-78 B for the sources and apertures, 63 B planning)."""


def _fitting_n(budget) -> int:
    return int((budget_bytes(budget) / SOURCE_BYTES_PER_SAMPLE) ** 0.5) // 2 * 2


def run(args) -> int:
    from lightsail.meta import provenance
    from waveoptics.plan import execute, plan_for_field

    check_output_file(args.out, "--out", overwrite=args.overwrite)
    if args.plot is not None:
        check_output_file(args.plot, "--plot", overwrite=args.overwrite)
    check_distinct(("--out", args.out), ("--plot", args.plot))
    budget = check_memory(SOURCE_BYTES_PER_SAMPLE * args.n**2, args.memory_budget,
                          f"the {args.n}x{args.n} source", f"--n <= {_fitting_n(args.memory_budget)} fits")
    src = build_source(args)
    plan = plan_for_field(src, args.distance, window=args.window, window_dx=args.window_dx,
                          memory_budget=budget)
    result = execute(plan, src)
    energy = {"power_in_w": result.power_in, "power_out_w": result.power_out,
              "lost_fraction": result.lost_fraction, "absorbed_fraction": result.absorbed_fraction,
              "outside_fraction": result.outside_fraction}
    warning = _loss_check(args, result, plan)
    out = result.field
    meta = {"parameters": {k: v for k, v in vars(args).items() if not k.startswith("_")}, **provenance()}
    with atomic_path(args.out) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, field=out.data, dx=out.grid.dx, wavelength=out.wavelength, z=args.distance,
                     curvature=out.curvature, plan=json.dumps(plan.as_dict()), power_lost=dumps_json(energy),
                     meta=dumps_json(meta))
    if args.plot:
        from lightsail.figures import plot_field

        outline = (args.sail_diameter or args.window) if args.window else None
        plot_field(out, args.plot, log=args.log, outline_diameter=outline,
                   title=f"irradiance at z = {args.distance:.4g} m ({plan.steps[0].kind})")
    summary = {"out": args.out, "plot": args.plot, "output_n": out.grid.n, "output_dx_m": out.grid.dx,
               "curvature_per_m": out.curvature, "peak_irradiance_w_m2": float(out.intensity.max()), **energy,
               "methods": [s.kind for s in plan.steps], "window_m": plan.window, "edge_error": plan.edge_error,
               "warnings": [warning] if warning else []}
    print(dumps_json(summary) if args.json else
          f"{plan.table()}\nwrote {args.out}: N = {out.grid.n}, dx = {out.grid.dx:.6g} m, "
          f"power {result.power_out:.6g} W of {result.power_in:.6g} W (lost {result.lost_fraction:.3g})")
    return 0
