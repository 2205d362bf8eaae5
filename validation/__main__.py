"""``python -m validation [--out DIR] [--quick] [CASE ...]``: the same as
``lightsail validate`` (same options, exit codes and messages).

It reuses the command module :mod:`lightsail.commands.validate` and the shared
parser and error handling of :mod:`lightsail.commands` (not :mod:`lightsail.cli`),
so the two entry points cannot drift apart.
"""

import sys

from lightsail.commands import OneLineParser, run_command
from lightsail.commands import validate as _validate


def main(argv=None) -> int:
    """Run ``lightsail validate ARGV``; returns its exit code."""
    parser = OneLineParser(prog="lightsail validate", description=_validate.HELP)
    _validate.add_arguments(parser)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    return run_command(_validate.run, args, _validate.NAME)


if __name__ == "__main__":
    sys.exit(main())
