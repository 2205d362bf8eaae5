"""Options shared by the study commands (``sweep``, ``montecarlo``, ``optimize``): the
launch options of ``lightsail launch`` (the same names, units and meanings, so a point
of a study is the launch ``lightsail launch`` runs with those options) and the Dask
options (``--scheduler``, ``--scheduler-file``, ``--workers``)."""

from __future__ import annotations

import sys

__all__ = ["add_launch_options", "add_dask_options", "launch_spec", "study_log", "overrides"]

_NOT_FOR_STUDIES = ("--out", "--json", "--quiet", "--progress", "--max-temperature", "--overwrite", "--memory-budget")


class _LaunchOptions:
    """Forwards ``add_argument`` to ``parser`` except the options a study replaces."""

    def __init__(self, parser):
        self.parser = parser

    def add_argument(self, *names, **kwargs):
        if names and names[0] in _NOT_FOR_STUDIES:
            return None
        return self.parser.add_argument(*names, **kwargs)


def add_launch_options(parser) -> None:
    """The options of ``lightsail launch`` (scenario, --eta, --set, ...) but --out/--json/--quiet."""
    from lightsail.commands import launch

    launch.add_arguments(_LaunchOptions(parser))


def add_dask_options(parser) -> None:
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on an existing Dask cluster, e.g. tcp://HOST:8786 (default: a LocalCluster here)")
    parser.add_argument("--scheduler-file", default=None, metavar="FILE",
                        help="run on the Dask cluster described by this scheduler file (dask scheduler --scheduler-file; "
                             "default: a LocalCluster here)")
    parser.add_argument("--workers", type=int, default=None, metavar="N",
                        help="worker processes of the LocalCluster (default: the cores available)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar or log lines on stderr")
    parser.add_argument("--json", action="store_true", help="print the study's summary as JSON on stdout")


def overrides(args) -> dict:
    from lightsail.commands import launch

    return launch._overrides(args)


def launch_spec(args, changes: dict, errors=None):
    """The :class:`~lightsail.studies.work.LaunchSpec` of ``lightsail launch``'s options."""
    from lightsail.commands import launch
    from lightsail.studies.work import LaunchSpec
    from lightsail.units import duration

    return LaunchSpec(eta="numerical" if args.eta is None else args.eta, numerical=launch._numerical(args),
                      eta_a=launch._eta_a(args, changes), ao=launch._ao(args), dt_out=duration(args.dt_out, "--dt-out"),
                      stop_at_vf=not args.no_stop_at_vf, errors=errors)


def study_log(args, command: str):
    """A logger to stderr (None with --quiet)."""
    if args.quiet:
        return None
    return lambda text: print(f"{command}: {text}", file=sys.stderr, flush=True)
