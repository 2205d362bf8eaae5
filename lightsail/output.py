"""Output files and folders, written atomically: each file goes to a temporary name in
its target folder and is renamed into place; a folder of outputs is written into a
temporary folder beside it and its files moved in one rename each, the file that marks
it whole (``summary.json``) last. An error or Ctrl-C never leaves a half-written result."""

import contextlib
import json
import os
import shutil
import tempfile
from pathlib import Path

__all__ = ["atomic_write_bytes", "atomic_write_text", "atomic_write_json", "atomic_path", "dumps_json",
           "write_folder"]


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    Use for writers that want a file name (``np.savez``, ``fig.savefig``,
    ``Table.write``). The temporary file keeps ``path``'s suffix so format
    detection by extension still works.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual file mode
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def atomic_write_text(path, text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path, obj) -> Path:
    """Write ``obj`` as indented JSON (NaN/inf become null) atomically."""
    return atomic_write_text(path, dumps_json(obj) + "\n")


def dumps_json(obj) -> str:
    """JSON text with numpy scalars converted and non-finite floats as null."""
    return json.dumps(_clean(obj), indent=2)


def _clean(obj):
    import math

    import numpy as np

    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_folder(out_dir, writers: dict, *, last: str, managed=()) -> list:
    """Write a folder of outputs: ``writers`` maps file name -> ``write(path)``; all are
    written into a temporary folder beside ``out_dir``, then moved in (each rename
    atomic), ``last`` after the others. Files in ``out_dir`` matching a ``managed``
    glob pattern and not written now (left by an earlier run) are removed; other
    files are left alone. Returns the written paths.

    Raises
    ------
    lightsail.errors.InputError
        If ``out_dir`` exists and is not a folder.
    """
    from lightsail.errors import InputError

    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"--out {out_dir} exists and is not a folder; give a folder name")
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    try:
        for name, write in writers.items():
            write(tmp / name)
        out_dir.mkdir(parents=True, exist_ok=True)
        names = sorted(n for n in writers if n != last) + ([last] if last in writers else [])
        stale = {p.name for pattern in managed for p in out_dir.glob(pattern) if p.is_file()} - set(names)
        for name in stale:
            (out_dir / name).unlink()
        mode = 0o666 & ~_umask()  # mkstemp files are 0600; give them the usual mode
        for name in names:
            os.chmod(tmp / name, mode)
            os.replace(tmp / name, out_dir / name)
        return [out_dir / n for n in names]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
