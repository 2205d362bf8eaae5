"""Memory budget of a command: every command estimates its peak before it allocates and
refuses (bad input, exit 2) when the estimate exceeds ``--memory-budget``, saying what
would fit.

The default budget is :data:`DEFAULT_FRACTION` (50 %) of the memory available when the
command starts (``MemAvailable`` in ``/proc/meminfo``; elsewhere the free physical pages
from ``os.sysconf``; 4 GiB if neither is known). Estimates are upper bounds of the
arrays a command holds at once, calibrated against measured peaks (``tracemalloc`` and
``ru_maxrss``; tests/lightsail/test_memory_budget.py), not counting the interpreter and
its libraries (about 150-250 MB resident, the same for every command).
"""

from __future__ import annotations

import argparse
import os

__all__ = ["DEFAULT_FRACTION", "FALLBACK_BYTES", "available_bytes", "default_budget", "budget_bytes",
           "budget_type", "add_memory_option", "check_memory", "format_bytes"]

DEFAULT_FRACTION = 0.5
"""Default budget: this fraction of the memory available at start."""
FALLBACK_BYTES = 4 * 2**30
"""Default budget where the available memory is unknown [bytes]."""


def available_bytes() -> int | None:
    """Memory available to a new process [bytes]: ``MemAvailable`` (Linux), else the
    free physical pages, else None."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, ValueError, OSError):
        return None


def default_budget() -> int:
    """:data:`DEFAULT_FRACTION` of :func:`available_bytes` (or :data:`FALLBACK_BYTES`)."""
    avail = available_bytes()
    return int(DEFAULT_FRACTION * avail) if avail else FALLBACK_BYTES


def budget_bytes(value) -> int:
    """A budget in bytes: None means :func:`default_budget`; text "2GiB", "500 MB", an int."""
    from waveoptics._units import to_bytes

    return default_budget() if value is None else to_bytes(value, "--memory-budget")


def budget_type(text: str) -> int:
    """argparse type of ``--memory-budget``."""
    from waveoptics.errors import ParameterError

    try:
        return budget_bytes(text)
    except ParameterError as e:
        raise argparse.ArgumentTypeError(str(e)) from e
    except OverflowError:
        raise argparse.ArgumentTypeError(f"--memory-budget must be a finite size, e.g. 2GiB, got {text!r}") from None


def add_memory_option(parser) -> None:
    """``--memory-budget BYTES`` (default: 50 % of the available memory)."""
    parser.add_argument("--memory-budget", type=budget_type, default=None, metavar="BYTES",
                        help="largest peak memory, e.g. 2GiB or 500MB; the command refuses (exit 2) when its "
                             "estimate is larger (default: 50%% of MemAvailable at start)")


def format_bytes(n: float) -> str:
    """``n`` bytes as "1.5 GiB", "12 MiB", "900 KiB"."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if abs(n) >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def check_memory(need: float, budget, what: str, fits: str = "") -> int:
    """Refuse (InputError, exit 2) when ``need`` bytes exceed ``budget`` (None: the
    default); ``fits`` says what would fit. Returns the budget in bytes."""
    from lightsail.errors import InputError

    limit = budget_bytes(budget) if not isinstance(budget, int) else budget
    if need > limit:
        raise InputError(f"{what} needs about {format_bytes(need)} of memory, more than --memory-budget "
                         f"{format_bytes(limit)}" + (f"; {fits}" if fits else "")
                         + " (or raise --memory-budget)")
    return limit
