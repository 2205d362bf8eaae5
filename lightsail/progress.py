"""A dependency-free progress bar on stderr for long CLI computations.

Library functions take an optional ``progress`` callable ``progress(done, total)``;
the CLI passes :func:`bar` (or nothing with ``--quiet``/``--json``).
"""

import sys
import time

__all__ = ["ProgressBar", "bar"]


class ProgressBar:
    """Callable ``(done, total)`` that redraws one line on stderr, at most 10 times/s."""

    def __init__(self, label: str, stream=None, width: int = 30):
        self.label, self.stream, self.width = label, stream or sys.stderr, width
        self._start = time.monotonic()
        self._last = 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if done < total and now - self._last < 0.1:
            return
        self._last = now
        frac = done / total if total else 1.0
        filled = int(round(self.width * frac))
        elapsed = now - self._start
        eta = elapsed / frac - elapsed if frac > 0 else float("nan")
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (self.width - filled)}] "
                          f"{done}/{total} {elapsed:5.1f}s (eta {eta:4.1f}s)")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def bar(label: str):
    """A :class:`ProgressBar` when stderr is a terminal or always-on logging is wanted."""
    return ProgressBar(label)
