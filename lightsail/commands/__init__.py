"""The ``lightsail`` subcommands, one module each, discovered by :mod:`lightsail.cli`.

Each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``
and is a thin shell over the library (:mod:`lightsail.launch`, :mod:`lightsail.efficiency`,
:mod:`lightsail.return_light`, ...). This package also holds the two pieces every entry
point shares: the argparse parser with one-line errors, and :func:`run_command`, which
turns an exception into its exit code and message (:func:`lightsail.errors.report`).
"""

import argparse
import math
import sys

__all__ = ["OneLineParser", "run_command"]


def finite_float(text: str) -> float:
    """argparse type of every ``type=float`` option: a finite number whose square and
    reciprocal stay finite (|x| in [1e-150, 1e150], or 0): 1e-320 or 1e300 would
    overflow later as a ZeroDivisionError or inf far from the option that caused it."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or (value != 0 and not 1e-150 <= abs(value) <= 1e150):
        raise argparse.ArgumentTypeError(f"expected a finite number with |x| in [1e-150, 1e150] or 0, got {text!r}")
    return value


def nonempty_text(text: str) -> str:
    """argparse type of every free-text option: an empty value is refused (``--out ""``
    would mean the current folder; ``--beam ""`` is no beam)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty value is not allowed; give one, or leave the option out")
    return text


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit code 2, no usage dump) and the help layout
    of :class:`lightsail.commands._help.HelpFormatter` (defaults with units, examples);
    ``type=float`` options are read by :func:`finite_float`."""

    def add_argument(self, *args, **kwargs):
        if kwargs.get("type") is float:
            kwargs["type"] = finite_float
        elif kwargs.get("type") is None and kwargs.get("action") in (None, "store", "append") \
                and "choices" not in kwargs:
            kwargs["type"] = nonempty_text
        return super().add_argument(*args, **kwargs)

    def __init__(self, *args, **kwargs):
        from lightsail.commands._help import HelpFormatter

        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} (see --help)\n")


def run_command(run, args, command: str) -> int:
    """``run(args)`` as exit code: its return value, or the code of the exception it
    raised (bad input 2, solver or internal failure 3, interrupted 130, SIGTERM 143; the message,
    one line for bad input, goes to stderr)."""
    from lightsail.errors import Terminated, report

    try:
        return int(run(args) or 0)
    except BrokenPipeError:  # stdout's reader went away: lightsail.cli.main exits quietly (141)
        raise
    except (Exception, KeyboardInterrupt, Terminated) as e:  # noqa: BLE001 - every kind has its exit code and message
        code, text = report(e, command)
        print(text, file=sys.stderr)
        return code
