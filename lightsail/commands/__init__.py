"""The ``lightsail`` subcommands, one module each, discovered by :mod:`lightsail.cli`.

Each module defines ``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``
and is a thin shell over the library (:mod:`lightsail.launch`, :mod:`lightsail.efficiency`,
:mod:`lightsail.return_light`, ...). This package also holds the two pieces every entry
point shares: the argparse parser with one-line errors, and :func:`run_command`, which
turns an exception into its exit code and message (:func:`lightsail.errors.report`).
"""

import argparse
import sys

__all__ = ["OneLineParser", "run_command"]


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line usage errors (exit code 2, no usage dump) and the help layout
    of :class:`lightsail.commands._help.HelpFormatter` (defaults with units, examples)."""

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
