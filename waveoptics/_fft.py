"""FFT backends: the one module that owns them.

Two backends share one small interface (``empty``, ``fft2``, ``ifft2`` — unnormalised,
in place, over the last two axes — ``fft2_into(src, dst)``, out of place, which saves
the copy pass of an unpadded propagation step, and ``transfer(data, shape, multiply,
keep)``, the whole FFT → transfer function → inverse FFT of a propagation step):

- :class:`FFTWBackend` — pyfftw, FFTW_MEASURE by default (planning cost amortises over
  the many steps of a propagation and is paid once per machine thanks to wisdom
  persisted in the user cache directory), threads = available cores, complex64 and
  complex128. Plans are built once per (shape, strides, dtype, direction, alignment)
  from that wisdom and kept, so a step pays no per-call planning; a zero-padded step
  runs on a column band, its row transforms and multiply in cache-sized blocks
  (:mod:`waveoptics._band`, :meth:`FFTWBackend.transfer`).
- :class:`ScipyBackend` — ``scipy.fft`` with ``workers`` = available cores; the fallback
  when pyfftw is missing.

Selection is scoped, like ``scipy.fft.set_backend``::

    with use_backend("scipy"):
        out = angular_spectrum(field, z)

Wisdom is kept as FFTW's own text in a JSON file with a SHA-256 checksum
(:func:`wisdom_path`), checked (checksum, structure, FFTW's text format and field widths,
this library's header) before FFTW sees it; a file that fails is ignored with one warning
and rewritten. Writes are atomic (temporary file + ``os.replace``).

Nothing happens at import: the default backend is created on first use. The only state
is caches (FFTW plans, wisdom, recycled buffers), never configuration. A cached plan
references the last arrays it ran on (at most one set per plan) until the next
transform of its kind or :meth:`FFTWBackend.release_buffers`.

Planning a size this machine has no wisdom for takes seconds at 1024² and more (FFTW
measures candidate algorithms); the first such plan of a process says so in one
warning (:class:`PlanningNotice`), and ``lightsail wisdom`` plans the common sizes
ahead (:func:`plan_ahead`).

Large work arrays (>= 4 MiB) handed out by :meth:`FFTWBackend.empty` come from a
small, byte-bounded pool: when the last array viewing a buffer is garbage-collected the
buffer goes back to the pool instead of to the OS, so the next propagation step does
not pay for fresh zeroed pages (measured: a 2048² complex128 step drops from ~1.5× to
~1.1× an FFT pair). A buffer is never reused while anything still references it.
"""

import contextlib
import contextvars
import hashlib
import json
import os
import re
import tempfile
import threading
import warnings
from pathlib import Path

import numpy as np

__all__ = ["FFTWBackend", "ScipyBackend", "PlanningNotice", "get_backend", "use_backend", "describe",
           "available_backends", "plan_ahead"]

_current = contextvars.ContextVar("waveoptics_fft_backend", default=None)
_defaults: dict = {}
_defaults_lock = threading.Lock()
_planner_lock = threading.RLock()
"""Held around every call into FFTW's planner and wisdom (plan, import, export, forget):
FFTW's planner state is global to the process and pyfftw locks only plan creation, so
one backend forgetting wisdom while another plans killed the process (SIGFPE)."""


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - non-Linux
        return os.cpu_count() or 1


def wisdom_path() -> Path:
    """Where FFTW wisdom is kept, read from the environment at each call.

    ``$LIGHTSAIL_CACHE_DIR/fftw-wisdom.json`` when that variable is set (tests point it
    at a temporary directory), else ``$XDG_CACHE_HOME/lightsail-optics/fftw-wisdom.json``,
    else ``~/.cache/lightsail-optics/fftw-wisdom.json``.
    """
    base = os.environ.get("LIGHTSAIL_CACHE_DIR")
    if not base:
        xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        base = os.path.join(xdg, "lightsail-optics")
    return Path(base) / "fftw-wisdom.json"


# Wisdom file: JSON {"format", "version", "wisdom": {precision: FFTW's own text}, "sha256"}.
# Never pickle (a crafted cache file would run code). FFTW itself aborts the process
# (CK assertion in kernel/planner.c imprt) when a flag field of an entry overflows its
# bit field, so every text is checked against FFTW's export format, field widths included,
# and its header against this library's, before pyfftw.import_wisdom sees it.
_WISDOM_FORMAT = "lightsail-optics fftw wisdom"
_WISDOM_VERSION = 1
_WISDOM_KEYS = ("double", "single", "long double")  # the order of pyfftw.export_wisdom()
_WISDOM_MAX_BYTES = 64 << 20
# "  (solver reg_id #x<l> #x<u> #x<timelimit> #x<md5> x4)": l, u are 20-bit fields.
_WISDOM_ENTRY = (r"  \([A-Za-z0-9_]{1,63} [0-9]{1,5} #x[0-9a-f]{1,5} #x[0-9a-f]{1,5} #x([0-9a-f]{1,3})"
                 r"(?: #x[0-9a-f]{1,8}){4}\)\n")
_WISDOM_HEADER = r"\(fftw-[0-9][0-9a-z.-]* fftw[fl]?_wisdom(?: #x[0-9a-f]{1,8}){4}\n"


def _import_pyfftw():
    """``import pyfftw``. Its package init imports ``pyfftw.interfaces``, which imports
    dask.array and scipy.fftpack when they are installed (1.5 s and 0.4 s of a 3 s import
    on 2 loaded cores, for interfaces this library never uses); those two optional
    imports are skipped when not loaded yet. The skipped interfaces stay importable
    (``from pyfftw.interfaces import scipy_fft`` imports the submodule on demand) and
    readable as attributes (:func:`_lazy_interfaces`)."""
    import sys

    if "pyfftw" in sys.modules:
        return sys.modules["pyfftw"]
    blocked = [m for m in ("dask.array.fft", "scipy.fftpack") if m not in sys.modules]
    for m in blocked:
        sys.modules[m] = None  # makes `import m` / `from m import ...` raise ImportError
    try:
        import pyfftw
    finally:
        for m in blocked:
            if m in sys.modules and sys.modules[m] is None:
                del sys.modules[m]
    _lazy_interfaces(pyfftw.interfaces)
    return pyfftw


_SKIPPED_INTERFACES = ("scipy_fftpack", "scipy_fft", "dask_fft")
"""The submodules ``pyfftw.interfaces`` skips when scipy.fftpack / dask.array.fft do not
import (:func:`_import_pyfftw` blocks those two while it imports pyfftw)."""


def _lazy_interfaces(interfaces) -> None:
    """Give ``pyfftw.interfaces`` back the submodules its init skipped, as attributes
    imported on first use (PEP 562 ``__getattr__``): a library that reads
    ``pyfftw.interfaces.scipy_fft`` after ``import pyfftw`` (hcipy does) gets it, at
    the import cost it would have paid anyway; one that cannot be imported reads as
    absent (AttributeError, so ``hasattr`` is False)."""
    missing = {n for n in _SKIPPED_INTERFACES if n not in vars(interfaces)}
    if not missing or "__getattr__" in vars(interfaces):
        return

    def __getattr__(name):
        if name in missing:
            import importlib

            try:
                return importlib.import_module(f"{interfaces.__name__}.{name}")
            except ImportError as e:
                raise AttributeError(f"module {interfaces.__name__!r} has no attribute {name!r} ({e})") from e
        raise AttributeError(f"module {interfaces.__name__!r} has no attribute {name!r}")

    interfaces.__getattr__ = __getattr__


class _WisdomError(ValueError):
    """A wisdom file that is not valid wisdom for this FFTW (the reason is the message)."""


def _checksum(wisdom: dict) -> str:
    return hashlib.sha256(json.dumps(wisdom, sort_keys=True, separators=(",", ":")).encode("ascii")).hexdigest()


def _wisdom_document(texts) -> str:
    """The file text for wisdom ``texts`` (pyfftw.export_wisdom(): bytes per precision)."""
    wisdom = {k: t.decode("ascii") for k, t in zip(_WISDOM_KEYS, texts, strict=True)}
    doc = {"format": _WISDOM_FORMAT, "version": _WISDOM_VERSION, "wisdom": wisdom, "sha256": _checksum(wisdom)}
    return json.dumps(doc, indent=1) + "\n"


def _headers(texts) -> list:
    """First line (with its newline) of each wisdom text: FFTW's version, precision and
    solver-configuration hash, which wisdom must match to be importable."""
    return [t.decode("ascii").partition("\n")[0] + "\n" for t in texts]


def _check_fftw_text(text: str, header: str) -> None:
    """Raise _WisdomError unless ``text`` is FFTW export text that starts with ``header``
    and whose fields all fit FFTW's bit fields."""
    if not text.startswith(header) or not re.fullmatch(_WISDOM_HEADER, header):
        raise _WisdomError(f"header {text.partition(chr(10))[0][:80]!r} is not this FFTW's {header.strip()!r}")
    entries, closed = text[len(header):-2], text.endswith(")\n")
    if not closed or not re.fullmatch(f"(?:{_WISDOM_ENTRY})*", entries):
        raise _WisdomError("the FFTW text does not have FFTW's wisdom format")
    if any(int(t, 16) >= 1 << 9 for t in re.findall(_WISDOM_ENTRY, entries)):
        raise _WisdomError("an FFTW time-limit field is out of range")


def _parse_wisdom(raw: bytes, headers) -> tuple:
    """Wisdom texts (bytes per precision) from file contents ``raw``, checked against this
    FFTW's ``headers`` (first line of each export); raises _WisdomError."""
    try:
        doc = json.loads(raw.decode("ascii"))
    except (UnicodeDecodeError, ValueError) as e:
        raise _WisdomError("empty file" if not raw else f"not a JSON text ({type(e).__name__})") from e
    if not (isinstance(doc, dict) and doc.get("format") == _WISDOM_FORMAT and doc.get("version") == _WISDOM_VERSION
            and isinstance(doc.get("wisdom"), dict) and isinstance(doc.get("sha256"), str)):
        raise _WisdomError("not a lightsail-optics wisdom file (format/version/fields)")
    wisdom = doc["wisdom"]
    if sorted(wisdom) != sorted(_WISDOM_KEYS) or not all(isinstance(v, str) for v in wisdom.values()):
        raise _WisdomError(f"wisdom must hold one text for each of {_WISDOM_KEYS}")
    if _checksum(wisdom) != doc["sha256"]:
        raise _WisdomError("SHA-256 checksum mismatch")
    for key, header in zip(_WISDOM_KEYS, headers, strict=True):
        _check_fftw_text(wisdom[key], header)
    return tuple(wisdom[k].encode("ascii") for k in _WISDOM_KEYS)


def _read_wisdom(path: Path, headers) -> tuple | None:
    """Checked wisdom texts from ``path``; None when there is no file; raises _WisdomError."""
    try:
        if path.stat().st_size > _WISDOM_MAX_BYTES:
            raise _WisdomError(f"larger than {_WISDOM_MAX_BYTES} bytes")
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as e:
        raise _WisdomError(f"cannot be read ({type(e).__name__}: {e.strerror})") from e
    return _parse_wisdom(raw, headers)


def _write_wisdom(path: Path, texts) -> None:
    """Write wisdom atomically: a unique temporary file in the same folder, then
    os.replace, so concurrent writers and readers only ever see a whole file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="ascii") as f:
            f.write(_wisdom_document(texts))
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


class _BufferPool:
    """Free lists of SIMD-aligned buffers keyed by (shape, dtype), bounded in bytes."""

    min_bytes = 4 << 20

    def __init__(self, allocate, max_bytes: int = 1 << 30):
        self._allocate, self.max_bytes = allocate, max_bytes
        self._free: dict = {}
        self._bytes = 0
        self._lock = threading.Lock()

    def take(self, shape, dtype) -> np.ndarray:
        """An uninitialised array whose memory returns to the pool when it dies."""
        dtype = np.dtype(dtype)
        key = (tuple(shape), dtype.str)
        with self._lock:
            stack = self._free.get(key)
            raw = stack.pop() if stack else None
            if raw is not None:
                self._bytes -= raw.nbytes
        if raw is None:
            raw = self._allocate(shape, dtype)
        return np.asarray(_Recycled(raw, self))

    def clear(self) -> None:
        """Drop every free buffer (memory goes back to the OS)."""
        with self._lock:
            self._free.clear()
            self._bytes = 0

    def give_back(self, raw: np.ndarray) -> None:
        with self._lock:
            if self._bytes + raw.nbytes <= self.max_bytes:
                self._free.setdefault((raw.shape, raw.dtype.str), []).append(raw)
                self._bytes += raw.nbytes


class _Recycled:
    """Array-interface holder: the base object of a pooled array; its death (after the
    last view) hands the raw buffer back to the pool."""

    def __init__(self, raw: np.ndarray, pool: _BufferPool):
        self.raw, self.pool = raw, pool
        self.__array_interface__ = raw.__array_interface__

    def __del__(self):
        try:
            self.pool.give_back(self.raw)
        except Exception:  # noqa: BLE001 - interpreter shutdown: nothing to recycle into
            pass


class PlanningNotice(UserWarning):
    """FFTW is measuring plans for a size it has no wisdom for (seconds, once per machine)."""


# FFTW_MEASURE planning of a 2-D transform takes ~1 s from about 512 x 1024 samples up
# (9.8 s for the four transforms of a first 2048² step on 2 loaded cores).
_NOTICE_ELEMENTS = 1 << 19


def _centre(big, small) -> tuple:
    """Slices of the centred ``small`` window inside ``big`` (per axis)."""
    return tuple(slice(b // 2 - s // 2, b // 2 - s // 2 + s) for b, s in zip(big, small))


def _transfer_full(be, data: np.ndarray, shape: tuple, multiply, keep: tuple) -> np.ndarray:
    """transfer() by whole 2-D transforms (any backend): pad, fft2, multiply, ifft2, crop."""
    buf = be.empty(shape, data.dtype)
    if shape == data.shape:
        be.fft2_into(data, buf)
    else:
        buf[...] = 0
        buf[_centre(shape, data.shape)] = data
        be.fft2(buf)
    multiply(buf)
    be.ifft2(buf)
    return buf if keep == shape else buf[_centre(shape, keep)].copy()


class ScipyBackend:
    """``scipy.fft`` in place (``overwrite_x``), ``workers`` threads."""

    name = "scipy"

    def __init__(self, threads: int | None = None):
        import scipy.fft

        self._fft = scipy.fft
        self.threads = threads or _cpu_count()

    def empty(self, shape, dtype) -> np.ndarray:
        """An uninitialised array for in-place transforms."""
        return np.empty(shape, dtype)

    def fft2(self, a: np.ndarray) -> np.ndarray:
        """Unnormalised forward 2-D FFT of ``a`` (result written into ``a``)."""
        a[...] = self._fft.fft2(a, overwrite_x=True, workers=self.threads)
        return a

    def ifft2(self, a: np.ndarray) -> np.ndarray:
        """Unnormalised inverse 2-D FFT (no 1/N) of ``a``, in place."""
        a[...] = self._fft.ifft2(a, overwrite_x=True, workers=self.threads, norm="forward")
        return a

    def fft2_into(self, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
        """Unnormalised forward 2-D FFT of ``src`` written into ``dst`` (src untouched)."""
        dst[...] = self._fft.fft2(src, workers=self.threads)
        return dst

    def transfer(self, data: np.ndarray, shape, multiply, keep) -> np.ndarray:
        """Unnormalised IFFT(multiply(FFT(data zero-padded to ``shape``))), the centred
        ``keep`` window (see :meth:`FFTWBackend.transfer`)."""
        return _transfer_full(self, data, tuple(shape), multiply, tuple(keep))

    def describe(self) -> str:
        return f"scipy.fft (pocketfft), {self.threads} threads"


class FFTWBackend:
    """pyfftw with cached plans and persisted wisdom.

    The first transform of a kind (shape, strides, dtype, axes, direction, in/out of
    place, alignment) builds its plan on the real arrays with FFTW_WISDOM_ONLY (~0.2 ms,
    never touching the data); only when the wisdom lacks it is it first planned with
    ``effort`` on scratch arrays (FFTW_MEASURE overwrites what it plans on), which
    produces the wisdom (saved at once). The plan is then kept and re-pointed at each
    call's arrays (``update_arrays``, ~10 µs), so no step pays for planning.

    Parameters
    ----------
    effort : str
        FFTW planner flag, ``"FFTW_MEASURE"`` (default) or ``"FFTW_ESTIMATE"`` /
        ``"FFTW_PATIENT"``.
    threads : int, optional
        Number of threads (default: cores available to this process).
    wisdom : bool
        Load wisdom from :func:`wisdom_path` on creation and save it after new plans.
    """

    name = "fftw"

    def __init__(self, effort: str = "FFTW_MEASURE", threads: int | None = None, wisdom: bool = True):
        pyfftw = _import_pyfftw()
        self._pyfftw = pyfftw
        self.effort, self.threads, self._wisdom = effort, threads or _cpu_count(), wisdom
        self._planned: set = set()
        self._noticed: set = set()
        self._plans: dict = {}
        self._lock = threading.RLock()
        self._pool = _BufferPool(lambda shape, dtype: pyfftw.empty_aligned(shape, dtype=dtype))
        if wisdom:
            self._load_wisdom()

    def empty(self, shape, dtype) -> np.ndarray:
        """A SIMD-aligned uninitialised array; large ones are recycled through the buffer
        pool (module notes)."""
        if int(np.prod(shape)) * np.dtype(dtype).itemsize < _BufferPool.min_bytes:
            return self._pyfftw.empty_aligned(shape, dtype=dtype)
        return self._pool.take(shape, dtype)

    def release_buffers(self) -> None:
        """Return the pooled free work buffers to the OS and drop the cached plans (and
        with them the references to the last arrays each ran on)."""
        with self._lock:
            self._plans.clear()
        self._pool.clear()

    def _fftw(self, *args, **kwargs):
        """``pyfftw.FFTW(...)`` under the process-wide planner lock."""
        with _planner_lock:
            return self._pyfftw.FFTW(*args, **kwargs)

    def _flags(self, in_place: bool) -> tuple:
        return (self.effort, "FFTW_DESTROY_INPUT") if in_place else (self.effort,)

    def _notice(self, shape, dtype) -> None:
        """One PlanningNotice per new large shape: FFTW_MEASURE will take seconds."""
        if self.effort == "FFTW_ESTIMATE" or int(np.prod(shape)) < _NOTICE_ELEMENTS:
            return
        key = (tuple(shape), np.dtype(dtype).str)
        if key in self._noticed:
            return
        self._noticed.add(key)
        where = f"kept in {wisdom_path()}" if self._wisdom else "not kept (wisdom off)"
        # warn_explicit with a location that has no source line: one line on stderr
        warnings.warn_explicit(f"planning FFTW transforms for {shape[0]}x{shape[1]} {np.dtype(dtype).name} "
                               f"(new size on this machine: seconds, once; {where}; `lightsail wisdom` plans "
                               "the common sizes ahead)", PlanningNotice, "waveoptics._fft", 0)

    def _learn(self, shape, dtype, axes, direction: str, in_place: bool, size=None) -> None:
        """Plan once on scratch arrays with the full effort, so wisdom exists (``size``:
        the 2-D size the notice names, default ``shape``)."""
        key = (tuple(shape), np.dtype(dtype).str, axes, direction, in_place)
        if key in self._planned:
            return
        self._notice(size or shape, dtype)
        a = self._pyfftw.empty_aligned(shape, dtype=dtype)
        b = a if in_place else self._pyfftw.empty_aligned(shape, dtype=dtype)
        self._fftw(a, b, axes=axes, direction=direction, flags=self._flags(in_place), threads=self.threads)
        self._planned.add(key)
        if self._wisdom:
            self._save_wisdom()

    def _new_plan(self, src, dst, axes, direction: str, in_place: bool, size=None):
        """A plan on the real arrays from wisdom (learnt first if missing)."""
        flags = self._flags(in_place) + ("FFTW_WISDOM_ONLY",)
        build = lambda fl: self._fftw(src, dst, axes=axes, direction=direction,  # noqa: E731
                                      threads=self.threads, flags=fl)
        try:
            return build(flags)
        except RuntimeError:
            self._learn(src.shape, src.dtype, axes, direction, in_place, size)
        try:
            return build(flags)
        except RuntimeError:  # wisdom does not cover these arrays: ESTIMATE never touches data
            return build(("FFTW_ESTIMATE",) + (("FFTW_DESTROY_INPUT",) if in_place else ()))

    def plan(self, src: np.ndarray, dst: np.ndarray, axes: tuple, direction: str, size=None):
        """The cached plan of this kind of transform (shape, strides, dtype, axes,
        direction, in/out of place, alignment), pointed at ``src`` -> ``dst``; call with
        :attr:`_lock` held, which keeps it pointed there until released (``size``: the
        step's 2-D size, named by a planning notice)."""
        in_place = src is dst or (src.ctypes.data == dst.ctypes.data and src.strides == dst.strides)
        aligned = self._pyfftw.is_byte_aligned
        key = (src.shape, src.strides, dst.strides, src.dtype.str, axes, direction, in_place,
               aligned(src), aligned(dst))
        plan = self._plans.get(key)
        if plan is None:
            plan = self._plans[key] = self._new_plan(src, dst, axes, direction, in_place, size)
        else:
            plan.update_arrays(src, dst)
        return plan

    def _execute(self, src: np.ndarray, dst: np.ndarray, axes: tuple, direction: str, size=None) -> np.ndarray:
        """Run the cached plan of this kind of transform on ``src`` -> ``dst``."""
        with self._lock:
            self.plan(src, dst, axes, direction, size).execute()
        return dst

    def _run(self, src: np.ndarray, dst: np.ndarray, direction: str) -> np.ndarray:
        return self._execute(src, dst, (-2, -1), direction)

    def _usable(self, *arrays) -> bool:
        return all(self._pyfftw.is_byte_aligned(x) and x.flags.c_contiguous for x in arrays)

    def _in_place(self, a: np.ndarray, direction: str) -> np.ndarray:
        if not self._usable(a) or not a.flags.writeable:
            b = self.empty(a.shape, a.dtype)
            b[...] = a
            a[...] = self._run(b, b, direction)
            return a
        return self._run(a, a, direction)

    def fft2(self, a: np.ndarray) -> np.ndarray:
        """Unnormalised forward 2-D FFT of ``a``, in place."""
        return self._in_place(a, "FFTW_FORWARD")

    def fft2_into(self, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
        """Unnormalised forward 2-D FFT of ``src`` into ``dst`` (``src`` preserved)."""
        if not self._usable(src, dst) or src.shape != dst.shape or src.dtype != dst.dtype:
            dst[...] = src
            return self.fft2(dst)
        return self._run(src, dst, "FFTW_FORWARD")

    def ifft2(self, a: np.ndarray) -> np.ndarray:
        """Unnormalised inverse 2-D FFT of ``a`` (no 1/N), in place."""
        return self._in_place(a, "FFTW_BACKWARD")

    def transfer(self, data: np.ndarray, shape, multiply, keep) -> np.ndarray:
        """Unnormalised IFFT(multiply(FFT(data zero-padded to ``shape``))), the centred
        ``keep`` window: the FFT work of one transfer-function propagation step.

        ``multiply(spectrum)`` multiplies the full spectrum (FFT order) in place; a
        multiply that also has ``rows(block, start)`` (rows ``start ..`` of the spectrum,
        in place) lets a padded step run on a column band (:mod:`waveoptics._band`:
        nx + kx column transforms, the row transforms and the multiply in cache-sized
        blocks; measured 0.81-1.05x the padded FFT pair at N = 2048, 2x padding).
        Without it a padded step is pruned on the whole padded array: the forward row
        pass only on the rows that hold ``data``, the inverse row pass only on the rows
        of ``keep``. An unpadded step is the out-of-place 2-D FFT, the multiply and the
        in-place inverse. Results equal the unpruned transforms within rounding.
        """
        shape, keep = tuple(shape), tuple(keep)
        if shape == data.shape or data.ndim != 2:
            return _transfer_full(self, data, shape, multiply, keep)
        if callable(getattr(multiply, "rows", None)):
            from ._band import band_transfer

            return band_transfer(self, data, shape, multiply, keep)
        buf = self.empty(shape, data.dtype)
        rows, cols = _centre(shape, data.shape)
        buf[:rows.start] = 0
        buf[rows.stop:] = 0
        band = buf[rows]
        band[:, :cols.start] = 0
        band[:, cols.stop:] = 0
        band[:, cols] = data
        self._execute(band, band, (-1,), "FFTW_FORWARD", shape)
        self._execute(buf, buf, (-2,), "FFTW_FORWARD", shape)
        multiply(buf)
        self._execute(buf, buf, (-2,), "FFTW_BACKWARD", shape)
        krows, kcols = _centre(shape, keep)
        kept = buf[krows]
        self._execute(kept, kept, (-1,), "FFTW_BACKWARD", shape)
        return buf if keep == shape else kept[:, kcols].copy()

    def forget_wisdom(self) -> None:
        """Discard every plan this process knows (FFTW's wisdom, loaded or learnt, and
        the cached plans): the next transform of each kind is measured afresh, and the
        file then keeps only what is measured from here on (``lightsail wisdom
        --replan``: a plan measured while the machine was busy stays slow; one stored
        2048² complex128 inverse ran at twice its forward's time)."""
        with self._lock, _planner_lock:
            self._pyfftw.forget_wisdom()
            self._plans.clear()
            self._planned.clear()

    def _load_wisdom(self) -> None:
        """Import the persisted wisdom; a file that fails any check is ignored with one
        warning (it is rewritten after the next new plan)."""
        path = wisdom_path()
        try:
            with _planner_lock:
                texts = _read_wisdom(path, _headers(self._pyfftw.export_wisdom()))
                imported = texts is None or all(self._pyfftw.import_wisdom(texts))
            if not imported:
                raise _WisdomError("FFTW rejected it (another FFTW build or unknown solvers)")
        except _WisdomError as e:
            warnings.warn(f"ignoring the FFTW wisdom file {path}: {e}; it will be rebuilt", stacklevel=2)

    def _save_wisdom(self) -> None:
        with _planner_lock:
            texts = self._pyfftw.export_wisdom()
        try:  # write only what _load_wisdom accepts (an unknown FFTW text format is not kept)
            for text, header in zip(texts, _headers(texts)):
                _check_fftw_text(text.decode("ascii"), header)
            _write_wisdom(wisdom_path(), texts)
        except (_WisdomError, UnicodeDecodeError, OSError):
            pass  # no or a read-only cache only costs planning time

    def describe(self) -> str:
        v = getattr(self._pyfftw, "__version__", "?")
        return f"pyfftw {v} ({self.effort}), {self.threads} threads, wisdom {wisdom_path() if self._wisdom else 'off'}"


class _NoMultiply:
    """A transfer function of ones (plans the transforms of a step, multiplies nothing)."""

    def __call__(self, spectrum) -> None:
        pass

    def rows(self, block, start: int) -> None:
        pass


def plan_ahead(n: int, dtype="complex128", pad: int = 1, backend=None) -> None:
    """Plan (and keep as wisdom) every transform of an n x n propagation step with
    ``pad``-fold zero padding, the way :func:`waveoptics.angular_spectrum` runs it, so
    the first real step of that size pays no planning (``lightsail wisdom``)."""
    be = get_backend(backend)
    shape = (int(n) * int(pad), int(n) * int(pad))
    data = np.zeros((int(n), int(n)), dtype)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PlanningNotice)   # the caller says what it plans
        be.transfer(data, shape, _NoMultiply(), data.shape)
        if hasattr(be, "release_buffers"):
            be.release_buffers()


def available_backends() -> list:
    """Names of the backends that can be created here."""
    names = ["scipy"]
    try:
        _import_pyfftw()
        names.insert(0, "fftw")
    except ImportError:
        pass
    return names


def _make(name: str):
    if name == "fftw":
        return FFTWBackend()
    if name == "scipy":
        return ScipyBackend()
    raise ValueError(f"FFT backend must be one of {available_backends()}, got {name!r}")


def _default(name: str):
    with _defaults_lock:
        if name not in _defaults:
            _defaults[name] = _make(name)
        return _defaults[name]


def get_backend(backend=None):
    """The backend to use: ``backend`` (a name or instance), else the scoped one
    (:func:`use_backend`), else pyfftw when installed, else scipy.fft."""
    if backend is None:
        backend = _current.get()
    if backend is None:
        backend = available_backends()[0]
    return _default(backend) if isinstance(backend, str) else backend


@contextlib.contextmanager
def use_backend(backend):
    """Select an FFT backend (name or instance) for the ``with`` block (context-local)."""
    token = _current.set(get_backend(backend))
    try:
        yield _current.get()
    finally:
        _current.reset(token)


def describe(backend=None) -> str:
    """One line naming the backend in use, its planner effort and thread count."""
    return get_backend(backend).describe()
