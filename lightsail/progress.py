"""Progress of long computations on stderr, drawn by tqdm.

Library functions take an optional callable ``progress(done, total)``; the commands
build one with :func:`progress_bar` and close it when the call returns::

    with progress_bar("launch: numerical η table", unit="distance", grows=True, quiet=args.quiet) as p:
        result = launch(..., progress=p)

A total fixed from the start (the distances of ``efficiency``, the screens of
``atmosphere screens``) is shown with its fraction and an estimated time left. Where the
total grows as the work refines (the η table and the return-light nodes:
:func:`waveoptics.tabulate.refine_log_z` adds distances where the interpolant misses),
the bar counts evaluations with their rate and elapsed time and shows no total, no
percentage and no time left: any of them would be a guess that resets each round.

The bar is drawn only when stderr is a terminal; ``show=True`` (``--progress``) draws it
anyway, and off a terminal it then writes plain lines (no carriage-return frames), at
most one every 10 s. ``quiet=True`` (``--quiet``) draws nothing.
"""

from __future__ import annotations

import sys

__all__ = ["Progress", "progress_bar", "bar", "add_progress_arguments", "from_args"]

LOG_INTERVAL_S = 10.0
"""Seconds between progress lines when stderr is not a terminal (``--progress``)."""
DELAY_S = 0.5
"""Work shorter than this draws no bar."""


class _Lines:
    """A stream for tqdm off a terminal: each redraw becomes one plain line (its
    carriage returns and padding dropped); empty redraws are skipped."""

    encoding = "utf-8"

    def __init__(self, stream):
        self._stream, self._last = stream, None

    def write(self, text: str) -> None:
        line = text.replace("\r", "").strip()
        if line and line != self._last:  # the closing redraw repeats an unchanged last line
            self._stream.write(line + "\n")
            self._last = line

    def flush(self) -> None:
        self._stream.flush()


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """Callable ``(done, total)`` driving one tqdm bar (module notes); inert when not shown.

    Parameters
    ----------
    label : str
        Text before the bar.
    unit : str
        What is counted (``"distance"``, ``"screen"``).
    grows : bool
        The caller's total grows as it refines: count without a total.
    show : bool or None
        None: only when ``stream`` is a terminal; True: always; False: never.
    stream : file, optional
        Default ``sys.stderr``.
    """

    def __init__(self, label: str, *, unit: str = "it", grows: bool = False, show: bool | None = None,
                 stream=None):
        stream = sys.stderr if stream is None else stream
        tty = _isatty(stream)
        self.grows, self._bar, self._stream, self._kwargs = grows, None, stream, None
        if show is None:
            show = tty
        if show:  # the bar starts at the first report, so a log never shows a line of 0 done
            count = "{desc}: {n_fmt} " + unit + "s [{elapsed}, {rate_fmt}]"
            self._kwargs = dict(desc=label, unit=unit, leave=True, file=stream if tty else _Lines(stream),
                                mininterval=0.2 if tty else LOG_INTERVAL_S, dynamic_ncols=tty, ascii=not tty,
                                ncols=None if tty else 100, delay=DELAY_S if tty else 0,
                                bar_format=count if grows else None)

    @property
    def shown(self) -> bool:
        return self._kwargs is not None

    def __call__(self, done: int, total: int | None = None) -> None:
        if self._kwargs is None:
            return
        total = None if self.grows or not total else int(total)
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=int(done), **self._kwargs)
            return
        if total is not None and self._bar.total != total:
            self._bar.total = total
        self._bar.update(max(0, int(done) - self._bar.n))

    def note(self, text: str) -> None:
        """Print one line on the bar's stream (stderr) without breaking the bar."""
        if self._bar is not None:
            self._bar.write(text, file=self._stream)
        else:
            print(text, file=self._stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        self._bar, self._kwargs = None, None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def progress_bar(label: str, *, unit: str = "it", grows: bool = False, quiet: bool = False,
                 show: bool | None = None, stream=None) -> Progress:
    """A :class:`Progress` (a context manager that closes the bar): nothing when ``quiet``,
    else drawn on a terminal, or always with ``show=True``."""
    return Progress(label, unit=unit, grows=grows, show=False if quiet else show, stream=stream)


def bar(label: str, **kwargs) -> Progress:
    """:func:`progress_bar` (the name the commands used before tqdm)."""
    return progress_bar(label, **kwargs)


def add_progress_arguments(parser) -> None:
    """``--quiet`` and ``--progress`` (exclusive): every command takes them."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--quiet", action="store_true",
                       help="no progress bar and no status lines on stderr (default: a bar when stderr is a terminal)")
    group.add_argument("--progress", action="store_true",
                       help="progress even when stderr is not a terminal (plain lines, one per 10 s, for logs)")


def from_args(args, label: str, **kwargs) -> Progress:
    """The bar a command's ``--quiet`` / ``--progress`` ask for."""
    quiet, show = getattr(args, "quiet", False), (True if getattr(args, "progress", False) else None)
    return progress_bar(label, quiet=quiet, show=show, **kwargs)
