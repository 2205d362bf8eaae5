"""The ``lightsail`` console command.

Each subcommand is a module in :mod:`lightsail.commands` defining ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``; they are discovered, so adding a
subcommand touches no shared file. Exit codes (:mod:`lightsail.errors`): 0 success,
1 failed validation checks, 2 bad input (one line ``lightsail <cmd>: error: ...``),
3 a solver or internal failure (said to be one, with how to report it), 130 interrupted
(Ctrl-C), 143 terminated (SIGTERM), 141 stdout's reader closed the pipe (``lightsail plan | head``: no message). Each
subcommand's ``EXAMPLES`` (command lines) end its ``--help``; every subcommand takes
``--quiet`` and ``--progress`` (:func:`lightsail.progress.add_progress_arguments`).
"""

import argparse
import importlib
import os
import pkgutil
import signal
import sys
import threading

import lightsail.commands as _commands
from lightsail._chain import exception_chain, forget_signals, note_signal, noted_signal  # stdlib only
from lightsail.commands import OneLineParser, run_command
from lightsail.progress import add_progress_arguments

__all__ = ["main", "build_parser", "EXIT_BROKEN_PIPE"]

EXIT_BROKEN_PIPE = 141
"""Exit code when stdout's reader closed the pipe: 128 + SIGPIPE, as a shell reports it."""

_ORDER = ["plan", "propagate", "efficiency", "launch", "atmosphere", "return-light", "validate"]


def _command_modules() -> list:
    mods = [importlib.import_module(f"{_commands.__name__}.{m.name}")
            for m in pkgutil.iter_modules(_commands.__path__) if not m.name.startswith("_")]
    mods = [m for m in mods if hasattr(m, "NAME")]
    rank = {name: i for i, name in enumerate(_ORDER)}
    return sorted(mods, key=lambda m: (rank.get(m.NAME, len(rank)), m.NAME))


def build_parser() -> OneLineParser:
    """The argument parser with every discovered subcommand."""
    from waveoptics import __version__

    parser = OneLineParser(
        prog="lightsail", description="Physical optics and kinematics of laser-driven light sails.")
    parser.add_argument("--version", action="version", version=f"lightsail-optics {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP, epilog=_epilog(getattr(mod, "EXAMPLES", ())))
        mod.add_arguments(p)
        _finish(p, getattr(mod, "EXAMPLES", ()))
        p.set_defaults(_run=mod.run, _parser=p)
    return parser


def _finish(parser, examples) -> None:
    """Every (sub)command takes --quiet and --progress; an action of a command with
    actions (``atmosphere profile``) ends its help with the command's examples of it."""
    actions = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not actions and "--quiet" not in parser._option_string_actions:
        add_progress_arguments(parser)
    for name, sub in (actions[0].choices.items() if actions else ()):
        mine = [e for e in examples if f" {name} " in f"{e} "]
        sub.epilog = sub.epilog or _epilog(mine)
        _finish(sub, ())


def _epilog(examples) -> str | None:
    """``examples:`` and the command lines ``examples``, one per line, after the options."""
    return "examples:\n" + "\n".join(f"  {line}" for line in examples) if examples else None


def _quiet_stdout() -> None:
    """After a closed pipe (``lightsail plan | head``): point stdout at /dev/null so the
    interpreter's final flush does not print "Broken pipe"."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout is not a real file (captured in tests)
        pass
    finally:
        os.close(devnull)


class _TerminatedEarly(BaseException):
    """SIGTERM before :mod:`lightsail.errors` is imported (nothing written yet)."""


def _on_signal(signum, frame):
    """SIGINT -> KeyboardInterrupt, SIGTERM -> :class:`~lightsail.errors.Terminated`, once:
    later signals are ignored so the cleanup the exception runs (temporary files) completes.
    Nothing is imported here: a signal during the import of lightsail.errors would find
    it half-initialised (an ImportError traceback); until it is whole, SIGTERM raises
    :class:`_TerminatedEarly`, which :func:`main` reports."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    note_signal(signum)
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    errors = sys.modules.get("lightsail.errors")
    raise (errors.Terminated if hasattr(errors, "report") else _TerminatedEarly)()  # report: its last definition


def _early_signal_code(exc: BaseException) -> int | None:
    """130 / 143 for a signal's exception that escaped :func:`_main` (raised before its
    handlers were in place: while lightsail.errors was imported), also when Python
    wrapped it in another exception (its ``__cause__`` / ``__context__`` chain:
    ``RuntimeError: Error calling __set_name__`` when it lands in a class body); None
    for anything else."""
    terminated = getattr(sys.modules.get("lightsail.errors"), "Terminated", _TerminatedEarly)
    for e in exception_chain(exc):
        if isinstance(e, KeyboardInterrupt):
            return 130
        if isinstance(e, (_TerminatedEarly, terminated)):
            return 143
    return _noted_code()


def _noted_code() -> int | None:
    """130 / 143 when the handler raised a signal's exception in this command (noted in
    :mod:`lightsail._chain`, whatever became of the exception), else None."""
    signum = noted_signal()
    return None if signum is None else (130 if signum == signal.SIGINT else 143)


def _quiet_unraisable(previous):
    """A ``sys.unraisablehook`` that drops a signal's exception Python could not raise
    (in a weakref callback: "Exception ignored", then the command went on) — :func:`main`
    reports the signal — and passes anything else to ``previous``."""
    def hook(unraisable):
        if _noted_code() is not None and _early_signal_code(unraisable.exc_value) is not None:
            return
        previous(unraisable)
    return hook


def main(argv=None) -> int:
    """Entry point; returns the exit code (see the module notes). SIGINT (Ctrl-C) and
    SIGTERM at any time after the start end the command with one line on stderr, its
    temporary files and folders removed, and exit 130 / 143 (handlers installed here,
    the previous ones restored on return)."""
    if threading.current_thread() is not threading.main_thread():
        return _main(argv)
    forget_signals()
    old = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    old_hook, sys.unraisablehook = sys.unraisablehook, _quiet_unraisable(sys.unraisablehook)
    try:
        code = _main(argv)
        lost = _noted_code()  # the signal's exception was dropped by Python and the command went on
        if lost is None or code in (130, 143):
            return code
        code = lost
    except BaseException as e:  # a signal before lightsail.errors could report it (during its import)
        code = _early_signal_code(e)
        if code is None:
            raise
    finally:
        sys.unraisablehook = old_hook
        forget_signals()
        for sig, handler in old.items():
            signal.signal(sig, signal.SIG_DFL if handler is None else handler)
    print(f"lightsail: {'interrupted' if code == 130 else 'terminated (SIGTERM)'}", file=sys.stderr)
    return code


def _wants_version(argv) -> bool:
    """True for ``lightsail --version`` (nothing else on the line)."""
    return (sys.argv[1:] if argv is None else list(argv)) == ["--version"]


def _version_only(argv) -> bool:
    """``lightsail --version``: answered before the subcommands (and the physics they
    import) are loaded; the same line argparse's version action prints."""
    if not _wants_version(argv):
        return False
    from importlib.metadata import PackageNotFoundError, version

    try:
        v = version("lightsail-optics")
    except PackageNotFoundError:
        v = "0+unknown"
    print(f"lightsail-optics {v}")
    return True


def _main(argv) -> int:
    if _version_only(argv):
        return 0
    from lightsail.errors import Terminated, report, signal_cause

    try:
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
        except (Exception, KeyboardInterrupt, Terminated) as e:  # a signal during the imports or parsing
            if signal_cause(e) is None:
                raise
            code, text = report(e, "")
            print(text, file=sys.stderr)
            return code
        except SystemExit as e:  # argparse's usage error (2, its line printed), --help (0)
            return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
        if not hasattr(args, "_run"):
            parser.print_help()
            return 2
        code = run_command(args._run, args, args.command)
        sys.stdout.flush()
        return code
    except BrokenPipeError:  # the reader of stdout went away (`| head`): stop quietly
        _quiet_stdout()
        return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    sys.exit(main())
