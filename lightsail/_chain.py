"""What lies behind an exception: its chain, and the signal the CLI's handler raised
(standard library only: :mod:`lightsail.cli` reads it before :mod:`lightsail.errors` is
importable).

Python can lose a signal's exception on its way out: raised inside a weakref callback
(importlib's module-lock cleanup during an import) it is printed as "Exception ignored"
and dropped, and a C function running when it arrives may replace it (seen:
``TypeError: expected a message argument`` from numpy's import). So the handler also
notes the signal (:func:`note_signal`): for the one command :func:`lightsail.cli.main`
runs, whatever then escapes, or a normal return, ends as that signal.
"""

__all__ = ["exception_chain", "note_signal", "noted_signal", "forget_signals"]

_noted: list = []
"""Signal numbers the CLI's handler raised during the current ``cli.main`` call."""


def exception_chain(exc: BaseException):
    """``exc``, then every exception in its ``__context__`` / ``__cause__`` chain, each
    once (Python wraps some exceptions raised inside its machinery: a signal landing
    in a class body's ``__set_name__`` becomes a RuntimeError caused by it)."""
    seen, todo = set(), [exc]
    while todo:
        e = todo.pop()
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        yield e
        todo += [e.__context__, e.__cause__]


def note_signal(signum: int) -> None:
    """Record that the CLI's handler raised the exception of signal ``signum``."""
    _noted.append(int(signum))


def noted_signal() -> int | None:
    """The first signal noted since :func:`forget_signals`, else None."""
    return _noted[0] if _noted else None


def forget_signals() -> None:
    """Start a command with no signal noted (``cli.main`` calls it on entry and exit)."""
    _noted.clear()
