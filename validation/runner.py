"""Run validation cases: each in its own folder, errors turned into failed checks.

:func:`run_cases` is what ``lightsail validate`` and ``python -m validation`` call; it
imports the selected cases from :mod:`validation.cases`, runs each with
``run(out_dir / name, quick)``, times it, and returns a frozen :class:`Run` that
:mod:`validation.report` renders. A case that raises (on import or while running),
returns something that is not a :class:`~validation.framework.CaseResult`, or lists a
figure it did not write, becomes a failed check saying so; the run continues.
"""

import contextlib
import math
import os
import platform
import sys
import time
import traceback
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

from validation import cases as _cases
from validation.framework import CaseResult, Check, Figure

__all__ = ["CaseRun", "Run", "run_cases", "run_case", "select_cases", "environment",
           "cpu_model", "fft_description", "failed_check"]

_MAX_WARNINGS = 10
_GERUND = {"imported": "importing", "ran": "running"}


@dataclass(frozen=True)
class CaseRun:
    """One executed case.

    Attributes
    ----------
    name : case (module) name.
    result : what the case returned (or the failure record the runner built).
    seconds : wall-clock run time [s].
    out_dir : the case's output folder; figure paths are absolute.
    error : exception text when the case raised, else None.
    cpu_seconds : CPU time of this process (all threads) during the case [s]; with
        ``seconds`` it tells a slow case from a loaded machine.
    """

    name: str
    result: CaseResult
    seconds: float
    out_dir: Path
    error: str | None = None
    cpu_seconds: float = math.nan

    @property
    def passed(self) -> bool:
        return self.result.passed


@dataclass(frozen=True)
class Run:
    """A whole validation run: cases in report order plus the environment record."""

    cases: tuple
    quick: bool
    out_dir: Path
    seconds: float
    environment: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.cases)

    def checks(self) -> list:
        """All ``(CaseRun, Check)`` pairs in report order, regression notes included."""
        return [(c, chk) for c in self.cases for chk in c.result.checks]

    def counted(self) -> list:
        """The ``(CaseRun, Check)`` pairs that are checks proper (notes left out)."""
        return [(c, chk) for c, chk in self.checks() if not chk.is_note]

    def notes(self) -> list:
        """The ``(CaseRun, Check)`` pairs that are regression notes."""
        return [(c, chk) for c, chk in self.checks() if chk.is_note]

    def failed(self) -> list:
        """The ``(CaseRun, Check)`` pairs that failed."""
        return [(c, chk) for c, chk in self.checks() if not chk.passed]


def select_cases(names=None) -> list[str]:
    """The case names to run: all discovered cases when ``names`` is empty.

    Raises
    ------
    ValueError
        For a name that is not a case; the message lists the known cases.
    """
    known = _cases.case_names()
    if not names:
        return known
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"unknown validation case {unknown[0]!r}; known cases: "
                         f"{', '.join(known) or '(none)'}")
    return list(dict.fromkeys(names))


def failed_check(name: str, what: str, detail: str) -> Check:
    """A check that always fails, recording why (exception text, missing file)."""
    return Check(name=name, value=math.nan, reference=0.0, source="validation runner",
                 tolerance=0.0, kind="abs", why=f"{what}: {detail}")


def _failure_result(name: str, module, exc: BaseException, stage: str) -> CaseResult:
    area = getattr(module, "AREA", None) or "Failed cases"
    title = getattr(module, "TITLE", None) or name
    text = " ".join((str(exc) or type(exc).__name__).split())
    chk = failed_check(f"case {name!r} {stage} without an exception",
                       f"{type(exc).__name__} while {_GERUND[stage]} the case", text)
    tb = "".join(traceback.format_exception(exc)[-12:])
    return CaseResult(area=area, title=title, checks=[chk], notes=[tb])


def _check_figures(result: CaseResult, case_dir: Path) -> None:
    """Make figure paths absolute; a listed figure that does not exist fails a check."""
    figures = []
    for fig in result.figures:
        path = Path(fig.path)
        if not path.is_absolute():
            path = case_dir / path if (case_dir / path).exists() else path.resolve()
        figures.append(replace(fig, path=str(path)))
        if not path.is_file() or path.stat().st_size == 0:
            result.checks.append(failed_check(f"figure {path.name} was written",
                                              "missing figure", str(path)))
    result.figures[:] = figures


def _validated(name: str, result) -> CaseResult:
    if not isinstance(result, CaseResult):
        raise TypeError(f"case {name!r} returned {type(result).__name__}, not CaseResult")
    bad = [type(c).__name__ for c in result.checks if not isinstance(c, Check)]
    bad += [type(f).__name__ for f in result.figures if not isinstance(f, Figure)]
    if bad:
        raise TypeError(f"case {name!r} returned checks/figures of type {', '.join(set(bad))}")
    return result


def _warning_notes(caught) -> list[str]:
    texts = list(dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught))
    if not texts:
        return []
    more = f" (and {len(texts) - _MAX_WARNINGS} more)" if len(texts) > _MAX_WARNINGS else ""
    return ["Warnings raised while running: " + "; ".join(texts[:_MAX_WARNINGS]) + more]


def run_case(name: str, out_dir, quick: bool) -> CaseRun:
    """Run one case into ``out_dir / name``; never raises for a failing case."""
    case_dir = Path(out_dir) / name
    case_dir.mkdir(parents=True, exist_ok=True)
    start, cpu, module, stage = time.perf_counter(), time.process_time(), None, "imported"
    try:
        module = _cases.load_case(name)
        if not _cases.is_case(module):
            raise TypeError(f"module validation.cases.{name} lacks AREA, TITLE or run()")
        stage = "ran"
        # stdout goes to stderr so `--json` output stays clean whatever a case prints
        with warnings.catch_warnings(record=True) as caught, contextlib.redirect_stdout(sys.stderr):
            warnings.simplefilter("default")
            result = _validated(name, module.run(case_dir, quick))
        result.notes.extend(_warning_notes(caught))
        _check_figures(result, case_dir)
        error = None
    except Exception as exc:  # noqa: BLE001 - any failure of a case is a failed check
        result, error = _failure_result(name, module, exc, stage), f"{type(exc).__name__}: {exc}"
    return CaseRun(name, result, time.perf_counter() - start, case_dir, error, time.process_time() - cpu)


def run_cases(names, out_dir, quick: bool, log=None) -> Run:
    """Run the named cases (all when empty) in report order.

    Parameters
    ----------
    names : case names, or empty for all discovered cases.
    out_dir : output folder; each case writes into ``out_dir/<name>``.
    quick : run each case's quick form (seconds instead of minutes).
    log : optional callable taking one line of progress text (the CLI passes a
        stderr writer); None for silence.

    Raises
    ------
    ValueError
        For an unknown case name (before anything runs).
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    selected = select_cases(names)
    log = log or (lambda line: None)
    env, start, runs = environment(quick), time.perf_counter(), []
    for i, name in enumerate(selected, 1):
        log(f"[{i}/{len(selected)}] {name} ...")
        run = run_case(name, out_dir, quick)
        runs.append(run)
        log(_case_line(i, len(selected), run, quick))
        for chk in run.result.checks:
            if not chk.passed:
                log(f"    FAIL {chk.name}: {chk.why if run.error else _numbers(chk)}")
    return Run(tuple(runs), quick, Path(out_dir), time.perf_counter() - start, env)


def _case_line(i: int, n: int, run: CaseRun, quick: bool) -> str:
    checks = run.result.counted()
    failed = sum(not c.passed for c in checks)
    status = "PASS" if run.passed else "FAIL"
    notes = len(run.result.checks) - len(checks)
    return (f"[{i}/{n}] {run.name}: {status} {len(checks)} checks, {failed} failed"
            + (f", {notes} regression notes" if notes else "")
            + f", {len(run.result.figures)} figures, {run.seconds:.1f} s ({run.cpu_seconds:.1f} s CPU)")


def _numbers(chk: Check) -> str:
    return (f"value {chk.value:.6g} {chk.unit}, reference {chk.reference:.6g}, "
            f"{chk.kind} tolerance {chk.tolerance:.3g}, error {chk.error:.3g}")


def cpu_model() -> str:
    """CPU model name from /proc/cpuinfo (Linux), else :func:`platform.processor`."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith(("model name", "hardware", "cpu model")):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _cores_available() -> int | None:
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count()


def fft_description():
    """``waveoptics._fft.describe()`` when the FFT module provides it, else a note."""
    try:
        from waveoptics import _fft
    except ImportError:
        return "waveoptics._fft not present (numpy/scipy FFT in use where called)"
    describe = getattr(_fft, "describe", None)
    if not callable(describe):
        return "waveoptics._fft has no describe(); backend not reported"
    try:
        return describe()
    except Exception as exc:  # noqa: BLE001 - the record must not break the run
        return f"waveoptics._fft.describe() raised {type(exc).__name__}: {exc}"


def environment(quick: bool) -> dict:
    """Provenance plus FFT backend, CPU and mode, for the report's environment table."""
    from lightsail.meta import provenance

    env = provenance()
    env.update({"cpu_model": cpu_model(), "cores_available": _cores_available(),
                "fft": fft_description(), "mode": "quick" if quick else "full",
                "platform": platform.platform()})
    return env

