"""``lightsail atmosphere``: turbulence profile parameters and phase-screen cubes.

    lightsail atmosphere profile --model hv57 --wavelength 1064nm --zenith 30deg [--json]
    lightsail atmosphere screens --n 256 --dx 1cm --r0 10cm --outer-scale 100m \\
        --count 200 --seed 1 --out screens.fits [--plot preview.png]
"""

import argparse
import math

import numpy as np

from lightsail.errors import InputError
from lightsail.memory import add_memory_option, check_memory
from lightsail.output import atomic_path, check_distinct, check_output_file, dumps_json
from lightsail.units import angle, positive_int, quantity

NAME = "atmosphere"
HELP = "turbulence profile parameters (r0, θ0, τ0, Greenwood, Rytov) and phase-screen cubes"
EXAMPLES = ("lightsail atmosphere profile --model hv57 --wavelength 1064nm --zenith 30deg --json",
            "lightsail atmosphere screens --n 256 --dx 1cm --r0 10cm --outer-scale 100m --count 200 --seed 1 "
            "--out screens.fits --plot preview.png")


def _length_or_inf(name: str):
    inner = quantity("m", name)

    def parse(text: str) -> float:
        return math.inf if text.strip().lower() in ("inf", "infinity", "none") else inner(text)
    return parse


def _layer(text: str) -> tuple:
    """--layer "HEIGHT,CN2DH,WIND[,DIRECTION]" with units, e.g. "5km,1e-13m(1/3),20m/s,90deg"."""
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (3, 4):
        raise argparse.ArgumentTypeError(f"--layer wants HEIGHT,CN2DH,WIND[,DIRECTION], got {text!r}")
    h = quantity("m", "layer height")(parts[0])
    c = quantity("m(1/3)", "layer cn2_dh")(parts[1])
    v = quantity("m/s", "layer wind")(parts[2])
    d = angle("layer direction")(parts[3]) if len(parts) == 4 else 0.0
    return h, c, v, d


def add_arguments(p) -> None:
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    pr = sub.add_parser("profile", help="r0, θ0, τ0, Greenwood frequency, Rytov variance and layers")
    pr.add_argument("--model", choices=["hv57", "hufnagel-valley", "layered"], default="hv57",
                    help="hv57 (default), hufnagel-valley with --A/--v-rms, or layered (--layer ...)")
    pr.add_argument("--wavelength", type=quantity("m", "--wavelength"), default=1.064e-6,
                    help="wavelength of r0, θ0 and the Rytov variance [m], e.g. 500nm")
    pr.add_argument("--zenith", type=angle("--zenith"), default=0.0,
                    help="zenith angle with its unit, e.g. 30deg or 0.5rad (default 0deg)")
    pr.add_argument("--A", type=quantity("m(-2/3)", "--A"), default=1.7e-14,
                    help="Hufnagel-Valley ground term with its unit (default 1.7e-14m(-2/3))")
    pr.add_argument("--v-rms", type=quantity("m/s", "--v-rms"), default=21.0,
                    help="Hufnagel-Valley rms upper wind (default 21m/s)")
    pr.add_argument("--ground-wind", type=quantity("m/s", "--ground-wind"), default=5.0,
                    help="Bufton ground wind speed (default 5m/s)")
    pr.add_argument("--layer", type=_layer, action="append", default=[],
                    help='for --model layered: "HEIGHT,CN2DH,WIND[,DIRECTION]" (repeat), e.g. "5km,1e-13m(1/3),20m/s" (default: none)')
    pr.add_argument("--equivalent-layers", type=positive_int("--equivalent-layers"), default=5,
                    help="number of equivalent layers to list (keeps r0, θ0, τ0 exactly; default 5)")
    pr.add_argument("--layer-split", choices=["cn2", "height"], default="cn2",
                    help="equivalent-layer bins: equal ∫Cn² shares (default) or equal log-height")
    pr.add_argument("--json", action="store_true", help="print JSON on stdout")

    sc = sub.add_parser("screens", help="write a FITS cube of random phase screens [rad]")
    sc.add_argument("--n", type=positive_int("--n"), default=256, help="screen side [pixels] (even)")
    sc.add_argument("--dx", type=quantity("m", "--dx"), required=True, help="pixel pitch, e.g. 1cm")
    sc.add_argument("--r0", type=quantity("m", "--r0"), required=True, help="Fried parameter at --wavelength, e.g. 10cm")
    sc.add_argument("--outer-scale", type=_length_or_inf("--outer-scale"), default=math.inf,
                    help="von Kármán outer scale L0, e.g. 100m (default inf: Kolmogorov)")
    sc.add_argument("--inner-scale", type=quantity("m", "--inner-scale"), default=0.0,
                    help="inner scale l0 (default 0)")
    sc.add_argument("--wavelength", type=quantity("m", "--wavelength"), default=5e-7,
                    help="wavelength of r0 and of the phase (default 500nm)")
    sc.add_argument("--method", choices=["sampled", "subharmonic", "fft"], default="sampled",
                    help="screen method (default sampled: randomized low-order cells)")
    sc.add_argument("--count", type=int, default=1, help="number of screens in the cube")
    sc.add_argument("--seed", type=int, required=True, help="seed of the numpy Generator")
    sc.add_argument("--out", required=True, help="output FITS file")
    sc.add_argument("--plot", default=None, help="also write a PNG preview of the first screen (default: none)")
    sc.add_argument("--dtype", choices=["float32", "float64"], default="float32", help="FITS data type")
    sc.add_argument("--allow-unresolved", action="store_true",
                    help="allow pixels coarser than r0/2 (screens that do not resolve r0)")
    sc.add_argument("--overwrite", action="store_true", help="replace existing --out / --plot files")
    sc.add_argument("--history-time", action="store_true",
                    help="record the wall-clock time in the FITS HISTORY (default: none, so the same inputs "
                         "give a byte-identical file)")
    add_memory_option(sc)


def run(args) -> int:
    return _profile(args) if args.action == "profile" else _screens(args)


def _build_profile(args):
    from atmosphere import cn2

    if args.model == "layered":
        if not args.layer:
            raise InputError('--model layered needs at least one --layer "HEIGHT,CN2DH,WIND[,DIRECTION]"')
        h, c, v, d = (list(x) for x in zip(*args.layer))
        return cn2.layered(h, c, v, d, name="user layers")
    if args.model == "hv57" and (args.A, args.v_rms) != (1.7e-14, 21.0):
        raise InputError("--A/--v-rms change the model: use --model hufnagel-valley with them")
    return cn2.hv57(A=args.A, v_rms=args.v_rms, v_ground=args.ground_wind)


def _profile(args) -> int:
    from atmosphere import cn2

    profile = _build_profile(args)
    result = cn2.summary(profile, args.wavelength, args.zenith)
    eq = cn2.equivalent_layers(profile, min(args.equivalent_layers, len(profile.heights)),
                               split=args.layer_split)
    out = {"model": profile.name, "wavelength_m": args.wavelength, "zenith_deg": math.degrees(args.zenith),
           **result, "layers": eq.as_table(),
           "layers_note": "equivalent layers: per bin ∫Cn², (∫Cn² h^5/3)^3/5 and (∫Cn² v^5/3)^3/5 kept "
                          "(r0, θ0, τ0, f_G exact); heights above the site, vertical",
           "rytov_note": "2.25 k^7/6 sec^11/6 ∫Cn² h^5/6 dh: point source on the ground to a target far "
                         "above the turbulence (= plane-wave downlink value; Andrews & Phillips 2005 ch. 12)"}
    if args.json:
        from lightsail.meta import provenance
        print(dumps_json(out | {"provenance": provenance()}))
        return 0
    print(f"{profile.name} at {args.wavelength * 1e9:.1f} nm, zenith {math.degrees(args.zenith):.2f} deg")
    rows = [("r0", result["r0_m"] * 100, "cm"), ("theta0", result["theta0_rad"] * 1e6, "urad"),
            ("tau0", result["tau0_s"] * 1e3, "ms"), ("Greenwood", result["greenwood_hz"], "Hz"),
            ("Rytov variance", result["rytov_variance"], ""), ("int Cn2 dh", result["cn2_integral_m13"], "m^1/3")]
    for name, value, unit in rows:
        print(f"  {name:<15} {value:12.5g} {unit}")
    print(f"  {'height [m]':>12} {'cn2_dh [m^1/3]':>15} {'wind [m/s]':>11} {'dir [deg]':>10}")
    for row in eq.as_table():
        print(f"  {row['height_m']:12.1f} {row['cn2_dh_m13']:15.4e} {row['wind_speed_mps']:11.2f} "
              f"{math.degrees(row['wind_direction_rad']):10.1f}")
    return 0


def _screens(args) -> int:
    from atmosphere import screens
    from lightsail.progress import from_args

    if not str(args.out).lower().endswith((".fits", ".fit", ".fts", ".fits.gz")):
        raise InputError(f"--out must be a FITS file name (.fits), got {args.out!r}")
    if args.count < 1:
        raise InputError(f"--count must be >= 1, got {args.count}")
    check_output_file(args.out, "--out", overwrite=args.overwrite)
    if args.plot is not None:
        check_output_file(args.plot, "--plot", overwrite=args.overwrite)
    check_distinct(("--out", args.out), ("--plot", args.plot))
    check_memory(screen_cube_bytes(args.n, args.count, args.dtype), args.memory_budget,
                 f"{args.count} screens of {args.n}x{args.n}",
                 f"--count <= {_fitting_count(args)} fits at this --n")
    model = screens.screen_model(args.n, args.dx, args.r0, L0=args.outer_scale, l0=args.inner_scale,
                                 method=args.method, wavelength=args.wavelength,
                                 resolve_r0=not args.allow_unresolved)
    rng = np.random.default_rng(args.seed)
    with from_args(args, "screens", unit="screen") as progress:
        cube, piston = screens.storage_screens(model, rng, args.count, dtype=args.dtype, progress=progress)
    _write_fits(args.out, cube, piston, model, args)
    if args.plot:
        from atmosphere.plotting import screen_preview
        fig = screen_preview(cube[0], model.dx, title=f"{args.method} screen, r0 = {model.r0:g} m, "
                                                      f"L0 = {model.L0:g} m, seed {args.seed}")
        with atomic_path(args.plot) as tmp:
            fig.savefig(tmp, dpi=150, format="png")
    print(f"wrote {args.count} screens of {args.n}x{args.n} (phase [rad]) to {args.out}")
    return 0


SCREEN_BYTES_PER_SAMPLE = 8 + 8 + 8
"""Peak memory per cube sample beyond the stored dtype [bytes]: the float64 draw, its
piston-free copy and the FITS writer's big-endian copy (tracemalloc, see the tests)."""
SCREEN_WORKSPACE_PER_SAMPLE = 128
"""Per-screen FFT workspace per sample of one screen [bytes] (complex spectra, subharmonics)."""


SCREEN_BASE_BYTES = 64 * 2**20
"""Fixed part [bytes]: FITS writer, preview figure, libraries loaded for the command
(tracemalloc: 70 MiB at 10 screens of 256², 120 MiB at 50, i.e. ~45 MiB + 20 B/sample)."""


def screen_cube_bytes(n: int, count: int, dtype: str) -> int:
    """Peak memory estimate of ``atmosphere screens`` [bytes]."""
    return int(SCREEN_BASE_BYTES + count * n**2 * (SCREEN_BYTES_PER_SAMPLE + np.dtype(dtype).itemsize)
               + SCREEN_WORKSPACE_PER_SAMPLE * n**2)


def _fitting_count(args) -> int:
    from lightsail.memory import budget_bytes

    per = args.n**2 * (SCREEN_BYTES_PER_SAMPLE + np.dtype(args.dtype).itemsize)
    fixed = SCREEN_BASE_BYTES + SCREEN_WORKSPACE_PER_SAMPLE * args.n**2
    return max(int((budget_bytes(args.memory_budget) - fixed) // per), 0)


def _write_fits(path, cube, piston, model, args) -> None:
    """Primary HDU: the piston-free screens [rad] in ``--dtype``; extension PISTON: each
    screen's piston [rad] (float64), so data + piston is the draw. No wall-clock time
    unless --history-time: the same inputs give the same bytes."""
    from astropy.io import fits

    from atmosphere.screens import storage_rounding_error
    from lightsail.meta import provenance

    hdu = fits.PrimaryHDU(cube)
    h = hdu.header
    h["BUNIT"] = ("rad", "phase at WAVELEN, piston removed (ext PISTON)")
    h["PISTONRM"] = (True, "each screen's mean removed; add ext PISTON back")
    h["QUANTERR"] = (storage_rounding_error(cube, cube.dtype), "largest rounding of the data [rad]")
    h["PRECISN"] = (f"{cube.dtype.name}: {np.finfo(cube.dtype).precision} digits",
                    "storage precision of the data")
    h["PIXSCALE"] = (model.dx, "pixel pitch [m]")
    h["CDELT1"], h["CDELT2"], h["CUNIT1"], h["CUNIT2"] = model.dx, model.dx, "m", "m"
    h["R0"] = (model.r0, "Fried parameter at WAVELEN [m]")
    h["L0"] = (model.L0 if math.isfinite(model.L0) else "inf", "outer scale [m]")
    h["INNERL0"] = (model.l0, "inner scale l0 [m]")
    h["WAVELEN"] = (model.wavelength, "wavelength of R0 and of the phase [m]")
    h["METHOD"] = (model.method, "screen method (atmosphere.screens)")
    h["SEED"] = (args.seed, "numpy.random.default_rng seed")
    h["NSCREEN"] = (cube.shape[0], "number of screens")
    record = provenance()
    if not args.history_time:
        record.pop("created_utc", None)
    for key, value in record.items():
        h.add_history(f"{key}: {value}")
    pist = fits.BinTableHDU.from_columns([fits.Column(name="PISTON", format="D", unit="rad", array=piston)],
                                         name="PISTON")
    pist.header["COMMENT"] = "piston [rad] of each screen, removed from the primary data before storage"
    with atomic_path(path) as tmp:
        fits.HDUList([hdu, pist]).writeto(tmp, overwrite=True)
