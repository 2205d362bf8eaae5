"""An exception and everything behind it (standard library only: :mod:`lightsail.cli`
reads it before :mod:`lightsail.errors` is importable)."""

__all__ = ["exception_chain"]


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
