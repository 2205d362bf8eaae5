"""``lightsail validate``: run the validation cases and write the report.

Writes ``report.html`` (self-contained: figures embedded, no scripts, opens in any
browser) and ``results.json`` into ``--out``, each case's files in a subfolder.
Exit code 0 when every check passes, 1 when any fails (the report and the stderr
summary list them), 2 for bad input such as an unknown case name.
"""

import sys
from pathlib import Path


__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "validate"
HELP = ("Run the validation cases and write a self-contained HTML report and results.json "
        "(exit 1 if any check fails).")
DEFAULT_OUT = "validation_report"
EXAMPLES = ("lightsail validate --quick --out validation_report    # then open validation_report/report.html",
            "lightsail validate propagation efficiency --quick --out report-two-cases")


def add_arguments(parser) -> None:
    """Options of ``lightsail validate`` (also used by ``python -m validation``)."""
    parser.add_argument("cases", nargs="*", metavar="CASE",
                        help="cases to run (default: all; see --list)")
    parser.add_argument("--out", default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder (default: ./{DEFAULT_OUT})")
    parser.add_argument("--quick", action="store_true",
                        help="quick form of every case (a few minutes in all instead of ~20)")
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    parser.add_argument("--overwrite", action="store_true",
                        help="write into an --out folder lightsail did not make (its other files are kept)")
    parser.add_argument("--json", action="store_true",
                        help="also print results.json to stdout (progress stays on stderr)")


def _log(line: str) -> None:
    print(f"validate {line}", file=sys.stderr, flush=True)


def _list_cases() -> int:
    from validation.cases import case_names, load_case

    for name in case_names():
        try:
            mod = load_case(name)
            print(f"{name:20s} {getattr(mod, 'AREA', '?')}: {getattr(mod, 'TITLE', '?')}")
        except Exception as exc:  # noqa: BLE001 - listing must show broken cases too
            print(f"{name:20s} (import fails: {type(exc).__name__}: {exc})")
    return 0


def _summary(run, html_path: Path) -> None:
    failed = run.failed()
    timing = ", ".join(f"{c.name} {c.seconds:.1f} s" for c in run.cases)
    cpu = sum(c.cpu_seconds for c in run.cases)
    _log(f"timings: {timing}; total {run.seconds:.1f} s wall, {cpu:.1f} s CPU "
         f"({'quick' if run.quick else 'full'})")
    for case, chk in failed:
        _log(f"FAILED {case.name}: {chk.name}")
    verdict = "PASS" if not failed else f"FAIL ({len(failed)} failed)"
    notes = len(run.notes())
    _log(f"{verdict}: {len(run.counted())} checks in {len(run.cases)} cases"
         + (f" ({notes} regression notes, not counted)" if notes else "") + f"; report {html_path}")


def run(args) -> int:
    """Run the selected cases, write the report, return 0 (pass) or 1 (fail)."""
    if args.list:
        return _list_cases()
    from lightsail.output import dumps_json
    from validation.report import results_dict, write_report
    from validation.runner import run_cases

    from lightsail.output import MARKER, atomic_write_text, check_output_folder, is_marked

    out = check_output_folder(args.out, command=NAME, overwrite=args.overwrite)
    if not is_marked(out) and (not out.exists() or not any(out.iterdir())):
        out.mkdir(parents=True, exist_ok=True)  # ours from the start: the marker before any case writes
        atomic_write_text(out / MARKER, '{"command": "validate"}\n')
    quiet = getattr(args, "quiet", False)  # --quiet: no per-case lines; the verdict is still printed
    result = run_cases(args.cases, out, args.quick, log=(lambda line: None) if quiet else _log)
    html_path, _ = write_report(result)
    _summary(result, html_path)
    if args.json:
        print(dumps_json(results_dict(result)))
    return 0 if result.passed else 1
