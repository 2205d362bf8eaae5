"""The ``lightsail`` console command.

Each subcommand is a module in :mod:`lightsail.commands` defining ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``; they are discovered, so adding a
subcommand touches no shared file. Exit codes (:mod:`lightsail.errors`): 0 success,
1 failed validation checks, 2 bad input (one line ``lightsail <cmd>: error: ...``),
3 a solver or internal failure (said to be one, with how to report it), 130 interrupted.
"""

import importlib
import pkgutil
import sys

import lightsail.commands as _commands
from lightsail.commands import OneLineParser, run_command

__all__ = ["main", "build_parser"]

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
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run, _parser=p)
    return parser


def main(argv=None) -> int:
    """Entry point; returns the exit code (see the module notes)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "_run"):
        parser.print_help()
        return 2
    return run_command(args._run, args, args.command)


if __name__ == "__main__":
    sys.exit(main())
