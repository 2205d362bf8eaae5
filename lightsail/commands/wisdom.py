"""``lightsail wisdom``: plan the FFTs of the common propagation sizes ahead.

FFTW_MEASURE planning of a size this machine has never seen takes seconds (9.8 s for
a first 2048² step on 2 loaded cores); the plans are kept as wisdom in the user cache
(``$LIGHTSAIL_CACHE_DIR`` or ``~/.cache/lightsail-optics``), so the first step of a
later process at that size costs what a warm step does. This command pays that once,
ahead, for every size, dtype and padding listed (one line per size as it goes).
FFTW_MEASURE times candidate algorithms, so a plan measured on a busy machine may be a
slow one, kept for good: ``--replan`` discards the stored plans and measures again.
"""

import sys
import time

NAME = "wisdom"
HELP = "plan the FFTs of the common propagation sizes ahead (FFTW wisdom kept in the user cache)"
EXAMPLES = ("lightsail wisdom --sizes 1024 2048 --dtype complex64 --pad 1", "lightsail wisdom --replan")

_SIZES = (256, 512, 1024, 2048)


def add_arguments(p) -> None:
    p.add_argument("--sizes", type=int, nargs="+", default=list(_SIZES), metavar="N",
                   help=f"grid sides N to plan (default: {' '.join(map(str, _SIZES))})")
    p.add_argument("--dtype", choices=["complex128", "complex64", "both"], default="both",
                   help="field dtype (default: both)")
    p.add_argument("--pad", type=int, nargs="+", choices=[1, 2], default=[1, 2],
                   help="zero-padding factors of the steps (default: 1 2)")
    p.add_argument("--effort", choices=["FFTW_ESTIMATE", "FFTW_MEASURE", "FFTW_PATIENT"], default="FFTW_MEASURE",
                   help="FFTW planner effort (default: FFTW_MEASURE, what propagation steps use)")
    p.add_argument("--replan", action="store_true",
                   help="discard every stored plan and measure the listed sizes afresh (plans measured on a busy "
                        "machine can run 2x slower: replan on an idle one; plans of sizes not listed are dropped too)")


def run(args) -> int:
    from lightsail.errors import InputError
    from waveoptics._fft import FFTWBackend, available_backends, plan_ahead, wisdom_path

    if "fftw" not in available_backends():
        raise InputError("pyfftw is not installed: there is no FFTW wisdom to plan (scipy.fft needs none)")
    if any(n < 2 for n in args.sizes):
        raise InputError(f"--sizes must be grid sides >= 2, got {args.sizes}")
    dtypes = ("complex128", "complex64") if args.dtype == "both" else (args.dtype,)
    backend = FFTWBackend(effort=args.effort)
    if args.replan:
        backend.forget_wisdom()
    print(f"{'replanning' if args.replan else 'planning'} into {wisdom_path()} ({backend.describe()})",
          file=sys.stderr, flush=True)
    for n in sorted(set(args.sizes)):
        for dtype in dtypes:
            for pad in sorted(set(args.pad)):
                start = time.perf_counter()
                plan_ahead(n, dtype, pad, backend=backend)
                print(f"{n}x{n} {dtype} pad {pad}: {time.perf_counter() - start:.1f} s", flush=True)
    return 0
