"""Signals from the first statement of the console script on (issue 15 item 4): SIGINT
and SIGTERM sent to ``lightsail launch`` at seeded delays of 0-0.8 s after the entry
module installed its handlers (interpreter start-up, the imports, argument parsing,
the run) end it with one line on stderr and exit 130 / 143, or it finished (exit 0);
never a traceback, never a temporary file left beside the output.

"Installed" is read from ``/proc/PID/status`` (``SigCgt`` gains SIGTERM, which Python
does not catch by default), so delay 0 is the earliest moment the entry module can
answer; the start-up before it is the window :mod:`lightsail._entry` states.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

SEED = 20261217
DELAYS_S = (0.0, 0.05, 0.1, 0.2, 0.4, 0.8)
"""Delays after the handlers are installed [s]; a seeded jitter of up to 10 ms is added."""
ENTRY = "import sys\nfrom lightsail._entry import main\nsys.exit(main())\n"
"""The statements pip's generated ``lightsail`` script runs (``[project.scripts]``)."""
EXPECTED = {signal.SIGINT: 130, signal.SIGTERM: 143}
ROOT = Path(__file__).resolve().parents[2]

linux_only = pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc/PID/status (Linux)")


def _caught(pid: int) -> int:
    """The SigCgt mask of process ``pid`` (0 when it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("SigCgt:"):
                return int(line.split()[1], 16)
    except (OSError, ValueError):
        pass
    return 0


def _start(tmp: Path, i: int) -> tuple:
    work = tmp / f"run{i}"
    work.mkdir()
    env = dict(os.environ, MPLCONFIGDIR=str(tmp / "mpl"), XDG_CACHE_HOME=str(tmp / "cache"), MPLBACKEND="Agg")
    argv = [sys.executable, "-c", ENTRY, "launch", "--eta", "closed-form", "--t-end", "20s",
            "--out", str(work / "l"), "--quiet"]
    proc = subprocess.Popen(argv, cwd=work, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    return proc, work


def _send_at(procs: list, delays: list, signums: list, limit_s: float = 60.0) -> None:
    """Send ``signums[i]`` to ``procs[i]`` ``delays[i]`` after its SIGTERM handler appears."""
    term_bit = 1 << (signal.SIGTERM - 1)
    installed = [None] * len(procs)
    pending = set(range(len(procs)))
    start = time.monotonic()
    while pending and time.monotonic() - start < limit_s:
        now = time.monotonic()
        for i in sorted(pending):
            if procs[i].poll() is not None:
                pending.discard(i)
            elif installed[i] is None:
                installed[i] = now if _caught(procs[i].pid) & term_bit else None
            elif now >= installed[i] + delays[i]:
                procs[i].send_signal(signums[i])
                pending.discard(i)
        time.sleep(0.001)
    assert not pending, "a process never installed its SIGTERM handler"


@linux_only
def test_signal_at_any_moment_after_the_entry_starts_gives_one_line_and_its_exit_code(tmp_path):
    rng = random.Random(SEED)
    plan = [(sig, d + rng.uniform(0.0, 0.01)) for sig in EXPECTED for d in DELAYS_S]
    started = [_start(tmp_path, i) for i in range(len(plan))]
    procs = [p for p, _ in started]
    try:
        _send_at(procs, [d for _, d in plan], [s for s, _ in plan])
        results = [(p.wait(timeout=60), p.stderr.read()) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    bad = []
    for (sig, delay), (code, err), (_, work) in zip(plan, results, started):
        lines = err.strip().splitlines()
        left = [q.name for q in work.iterdir() if q.name.startswith(".") or q.name.startswith("tmp")]
        if "Traceback" in err or left or not (code == 0 or (code == EXPECTED[sig] and len(lines) == 1)):
            bad.append(f"{sig.name} at +{delay:.3f} s: exit {code}, stderr {lines[-3:]}, left {left}")
    assert not bad, "\n".join(bad)


def test_console_script_is_the_entry_module():
    """pip writes the ``lightsail`` script from ``[project.scripts]``: it must start at
    :mod:`lightsail._entry`, whose handlers precede every lightsail import."""
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["lightsail"] == "lightsail._entry:main"


def test_entry_module_imports_only_the_standard_library_before_its_handlers():
    import ast

    tree = ast.parse((ROOT / "lightsail" / "_entry.py").read_text())
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert {a.name for n in top for a in n.names} <= {"os", "signal", "sys"}


def _wrapped_by_set_name(exc):
    """What Python makes of ``exc`` raised while a class body's descriptor gets its name
    (a signal landing there: seen in the stdlib's ipaddress at SIGTERM +0.11 s; Python
    3.11 wraps it in RuntimeError with the signal as its cause)."""
    class Descriptor:
        def __set_name__(self, owner, name):
            raise exc

    try:
        type("Owner", (), {"attr": Descriptor()})
    except BaseException as e:  # noqa: BLE001 - the wrapper is what we want to look at
        return e
    raise AssertionError("no exception")


@pytest.mark.parametrize("exc, kind", [(KeyboardInterrupt(), "interrupted"), (None, "terminated")])
def test_a_signal_wrapped_by_set_name_still_counts_as_the_signal(exc, kind):
    from lightsail import errors

    wrapped = _wrapped_by_set_name(exc or errors.Terminated())
    if sys.version_info < (3, 12):  # 3.12 stopped wrapping __set_name__'s errors
        assert isinstance(wrapped, RuntimeError) and "__set_name__" in str(wrapped)
    assert errors.classify(wrapped) == kind
    assert errors.classify(RuntimeError("unrelated")) == "internal"


def test_a_wrapped_signal_while_the_parser_is_built_gives_one_line_and_143(monkeypatch, capsys):
    from lightsail import cli, errors

    def build():
        raise _wrapped_by_set_name(errors.Terminated())

    monkeypatch.setattr(cli, "build_parser", build)
    assert cli.main(["plan"]) == 143
    assert capsys.readouterr().err.strip().splitlines() == ["lightsail: terminated (SIGTERM); temporary files removed"]


def test_a_wrapped_early_signal_is_recognised_before_lightsail_errors_is_whole():
    from lightsail import cli

    assert cli._early_signal_code(_wrapped_by_set_name(cli._TerminatedEarly())) == 143
    assert cli._early_signal_code(_wrapped_by_set_name(KeyboardInterrupt())) == 130
    assert cli._early_signal_code(RuntimeError("unrelated")) is None


def _lost_in_a_weakref_callback(signum):
    """The CLI's handler raising inside a weakref callback, as when the signal lands in
    importlib's module-lock cleanup during an import (seen: SIGTERM +0.16 s, 2 runs in
    240): Python prints "Exception ignored", drops the exception, and goes on."""
    import gc
    import weakref

    from lightsail import cli

    class Thing:
        pass

    thing = Thing()
    ref = weakref.ref(thing, lambda _: cli._on_signal(signum, None))
    del thing
    gc.collect()
    return ref


def _replaced_by_a_type_error(signum):
    """The handler's exception replaced by a C function's own (seen in numpy's import at
    SIGTERM +0.14 s: ``TypeError: expected a message argument``, no context left)."""
    from lightsail import cli

    try:
        cli._on_signal(signum, None)
    except BaseException:  # noqa: BLE001 - dropped, as the C function did
        pass
    raise TypeError("expected a message argument")


@pytest.mark.parametrize("lose", [_lost_in_a_weakref_callback, _replaced_by_a_type_error])
@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_whose_exception_python_lost_still_ends_the_command_as_that_signal(lose, signum, code,
                                                                                      monkeypatch, capsys):
    """Exit 130 / 143 with one line on stderr (no "Exception ignored" traceback, no exit 0
    or 1) whether Python dropped the handler's exception and the command went on, or
    replaced it; the next command starts with no signal noted."""
    from lightsail import cli

    def run(argv):
        lose(signum)
        return 0

    monkeypatch.setattr(cli, "_main", run)
    assert cli.main(["plan"]) == code
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("lightsail: ") and "Traceback" not in err[0], err
    monkeypatch.setattr(cli, "_main", lambda argv: 0)
    assert cli.main(["plan"]) == 0 and capsys.readouterr().err == ""
