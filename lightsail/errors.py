"""One small error hierarchy for the application, and how the CLI reports each kind.

Bad input is the user's to fix; everything else is ours:

======================  =======================================================  ====
kind                    classes                                                  exit
======================  =======================================================  ====
bad input               :class:`InputError` (a :class:`waveoptics.errors.          2
                        ParameterError`), :class:`UnitError`, :class:`ConfigError`,
                        ``ParameterError``, ``SamplingError``, any other
                        ``ValueError`` raised by the physics packages' checks, and
                        ``OSError`` (a file or folder the user named)
solver failure          :class:`SolverError`, ``kinematics.IntegrationError``          3
internal failure (bug)  :class:`InternalError` and anything else: ``KeyError``,          3
                        ``TypeError``, ``AttributeError``, ... -- never reported as
                        a typo of the user
interrupted             ``KeyboardInterrupt`` (Ctrl-C, SIGINT)                       130
terminated              :class:`Terminated` (SIGTERM, raised by the handler that     143
                        :func:`lightsail.cli.main` installs)
======================  =======================================================  ====

``kinematics.IntegrationError`` derives from ``ValueError`` (its package's choice), so
it is classified before the ValueError rule. Bad input prints one line; a solver
failure prints one line saying it is not bad input; an internal failure prints one
line, how to report it, and the traceback to include.
"""

from __future__ import annotations

import traceback

from waveoptics.errors import ParameterError, SamplingError

__all__ = ["ParameterError", "SamplingError", "InputError", "UnitError", "ConfigError", "SolverError",
           "InternalError", "Terminated", "signal_cause", "EXIT_BAD_INPUT", "EXIT_FAILURE", "EXIT_INTERRUPTED", "EXIT_TERMINATED",
           "classify", "report"]

EXIT_BAD_INPUT = 2
EXIT_FAILURE = 3
EXIT_INTERRUPTED = 130
EXIT_TERMINATED = 143  # 128 + SIGTERM, what a shell reports for a process killed by it
REPORT_HINT = ("this is a bug, not bad input: please report it to the lightsail-optics issue tracker with the "
               "command line, the output of `lightsail --version` and the traceback below")


class InputError(ParameterError):
    """Bad user input at the application's edge (CLI option, TOML, Python argument)."""


class UnitError(InputError):
    """A value without the unit it needs, with the wrong dimension, or unreadable."""


class ConfigError(InputError):
    """An unreadable or incomplete configuration or input folder (scenario file, launch folder)."""


class SolverError(RuntimeError):
    """A numerical solver failed on input that passed every check (not the user's typo)."""


class InternalError(RuntimeError):
    """An internal inconsistency (a bug)."""


class Terminated(BaseException):
    """SIGTERM arrived (raised by the CLI's handler, so every ``finally`` and the
    temporary-file cleanup of :mod:`lightsail.output` run as for Ctrl-C)."""


def _is_solver_failure(exc: BaseException) -> bool:
    from kinematics import IntegrationError

    return isinstance(exc, (SolverError, IntegrationError))


def signal_cause(exc: BaseException):
    """The KeyboardInterrupt or :class:`Terminated` behind ``exc`` (itself, or anywhere in
    its ``__cause__`` / ``__context__`` chain), else None. Python wraps an exception
    raised inside some machinery: a signal arriving while a class body's descriptors
    get their names becomes ``RuntimeError: Error calling __set_name__`` (seen at
    SIGTERM +0.11 s, in the stdlib's ipaddress), which must still end the command as
    the signal does. Once the CLI's handler has raised a signal's exception in this
    command, any exception stands for that signal (:mod:`lightsail._chain`: Python may
    have replaced it)."""
    import signal

    from lightsail._chain import exception_chain, noted_signal

    found = next((e for e in exception_chain(exc) if isinstance(e, (KeyboardInterrupt, Terminated))), None)
    if found is None and noted_signal() is not None:
        return KeyboardInterrupt() if noted_signal() == signal.SIGINT else Terminated()
    return found


def classify(exc: BaseException) -> str:
    """``"input"``, ``"solver"``, ``"internal"``, ``"interrupted"`` or ``"terminated"`` (module
    table); a signal wrapped in another exception (:func:`signal_cause`) counts as the signal."""
    exc = signal_cause(exc) or exc
    if isinstance(exc, KeyboardInterrupt):
        return "interrupted"
    if isinstance(exc, Terminated):
        return "terminated"
    if _is_solver_failure(exc):
        return "solver"
    if isinstance(exc, (ValueError, OSError)) and not isinstance(exc, InternalError):
        return "input"
    return "internal"


def one_line(exc: BaseException) -> str:
    """The exception's message on one line (an OSError as "reason: file name")."""
    text = str(exc) or type(exc).__name__
    if isinstance(exc, OSError) and exc.filename:
        text = f"{exc.strerror or text}: {exc.filename}"
    return " ".join(text.split())


def report(exc: BaseException, command: str) -> tuple:
    """(exit code, text for stderr) for an exception that ended ``lightsail COMMAND``."""
    kind, prog = classify(exc), f"lightsail {command}".rstrip()
    if kind == "interrupted":
        return EXIT_INTERRUPTED, f"{prog}: interrupted"
    if kind == "terminated":
        return EXIT_TERMINATED, f"{prog}: terminated (SIGTERM); temporary files removed"
    if kind == "input":
        return EXIT_BAD_INPUT, f"{prog}: error: {one_line(exc)}"
    if kind == "solver":
        return EXIT_FAILURE, (f"{prog}: solver failure (the input passed its checks): {one_line(exc)}; "
                              "try a smaller step or other tolerances, and report it if the input is physical")
    trace = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    return EXIT_FAILURE, (f"{prog}: internal failure: {type(exc).__name__}: {one_line(exc)}; "
                          f"{REPORT_HINT}\n{trace.rstrip()}")
