"""The FFT backend module: agreement, scoping, caching, wisdom."""

import ast
import json
import os
import pickle
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

from waveoptics import Field, Grid
from waveoptics import _fft, propagators
from waveoptics._fft import FFTWBackend, ScipyBackend, get_backend, use_backend


@pytest.mark.parametrize("dtype, tol", [(np.complex128, 1e-12), (np.complex64, 1e-5)])
def test_fftw_and_scipy_transforms_agree_with_numpy(dtype, tol):
    """Unnormalised forward / inverse pairs equal numpy.fft (reference implementation)."""
    rng = np.random.default_rng(1)
    a = (rng.standard_normal((64, 48)) + 1j * rng.standard_normal((64, 48))).astype(dtype)
    ref_f, ref_i = np.fft.fft2(a), np.fft.ifft2(a) * a.size
    for be in (FFTWBackend(wisdom=False), ScipyBackend()):
        buf = be.empty(a.shape, dtype)
        buf[...] = a
        np.testing.assert_allclose(be.fft2(buf), ref_f, rtol=tol, atol=tol * np.abs(ref_f).max())
        buf[...] = a
        np.testing.assert_allclose(be.ifft2(buf), ref_i, rtol=tol, atol=tol * np.abs(ref_i).max())
        out = be.empty(a.shape, dtype)
        np.testing.assert_allclose(be.fft2_into(a, out), ref_f, rtol=tol, atol=tol * np.abs(ref_f).max())


def test_backend_selection_is_scoped_and_restored():
    before = get_backend()
    with use_backend("scipy") as be:
        assert be.name == "scipy" and get_backend() is be
    assert get_backend() is before
    with pytest.raises(ValueError, match="backend"):
        get_backend("cuda")


def test_wisdom_is_persisted_in_the_user_cache(tmp_path, monkeypatch):
    """Without LIGHTSAIL_CACHE_DIR the file lives under $XDG_CACHE_HOME/lightsail-optics."""
    monkeypatch.delenv("LIGHTSAIL_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    be = FFTWBackend(effort="FFTW_ESTIMATE")
    buf = be.empty((32, 32), np.complex128)
    buf[...] = 1
    be.fft2(buf)
    path = tmp_path / "lightsail-optics" / "fftw-wisdom.json"
    assert _fft.wisdom_path() == path
    assert _fft._read_wisdom(path, _headers()) is not None


def test_cache_dir_variable_is_read_at_call_time(tmp_path, monkeypatch):
    monkeypatch.setenv("LIGHTSAIL_CACHE_DIR", str(tmp_path))
    assert _fft.wisdom_path() == tmp_path / "fftw-wisdom.json"


def test_test_session_never_uses_the_users_cache():
    """tests/conftest.py points the cache at a temporary directory for the session."""
    home_cache = Path(os.path.expanduser("~")) / ".cache"
    assert os.environ.get("LIGHTSAIL_CACHE_DIR")
    assert home_cache not in _fft.wisdom_path().parents


# --- the wisdom file: never unpickled, checked before FFTW sees it --------------------

ROOT = Path(__file__).resolve().parents[2]

# Creates backends twice in a fresh process (FFTW can abort the process on bad wisdom, so
# pytest must not be that process); prints warnings per creation and the FFT's error.
_PROBE = """
import json, warnings
import numpy as np
from waveoptics._fft import FFTWBackend
a = np.random.default_rng(20261217).standard_normal((16, 32)).view(np.complex128)
ref = np.fft.fft2(a)
counts, messages, errors = [], [], []
for _ in range(2):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        be = FFTWBackend(effort="FFTW_ESTIMATE", threads=1)
        buf = be.empty(a.shape, a.dtype)
        buf[...] = a
        out = be.fft2(buf)
    counts.append(len(caught))
    messages += [str(w.message) for w in caught]
    errors.append(float(np.abs(out - ref).max() / np.abs(ref).max()))
print(json.dumps({"warnings": counts, "messages": messages, "errors": errors}))
"""


def _run(code: str, cache: Path, *args) -> subprocess.CompletedProcess:
    env = dict(os.environ, LIGHTSAIL_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=ROOT,
                          env=env, timeout=120)


def _headers() -> list:
    import pyfftw

    return _fft._headers(pyfftw.export_wisdom())


def _valid_texts() -> tuple:
    """This FFTW's wisdom, with at least one entry per precision in use."""
    import pyfftw

    for dtype in (np.complex128, np.complex64):
        a = pyfftw.empty_aligned((8, 8), dtype=dtype)
        pyfftw.FFTW(a, a, axes=(-2, -1), flags=("FFTW_ESTIMATE", "FFTW_DESTROY_INPUT"), threads=1)
    return pyfftw.export_wisdom()


def _with_double(texts, double: str) -> str:
    """A correctly checksummed file whose double-precision text is ``double``."""
    return _fft._wisdom_document((double.encode("ascii"),) + tuple(texts[1:]))


def _edit_first_entry(text: str, field: int, value: str) -> str:
    """``text`` with field ``field`` of its first entry line replaced by ``value``."""
    entry = text.split("\n")[1]
    fields = entry.split(" ")
    fields[field + 2] = value  # the line starts with two spaces
    return text.replace(entry, " ".join(fields), 1)


def _first_entry_field(text: str, field: int) -> str:
    return text.split("\n")[1].split(" ")[field + 2]


class _Exploit:
    """Unpickling this creates ``marker`` (stands for arbitrary code)."""

    def __init__(self, marker: str):
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _crafted_pickle(marker: Path) -> bytes:
    return pickle.dumps(_Exploit(str(marker)))


def _corrupt(case: str, path: Path, rng) -> None:
    """Put the ``case`` corruption of a wisdom file at ``path``."""
    texts = _valid_texts()
    doc, double = _fft._wisdom_document(texts), texts[0].decode("ascii")
    header = double.partition("\n")[0]
    if case == "directory":
        path.mkdir(parents=True)
        return
    data = {
        "pickle": lambda: _crafted_pickle(path.parent / "exploited"),
        "truncated": lambda: doc[: len(doc) // 2].encode(),
        "bit_flip": lambda: _flip_in_payload(doc),
        "wrong_checksum": lambda: json.dumps(dict(json.loads(doc), sha256="0" * 64)).encode(),
        "empty": lambda: b"",
        "random_bytes": lambda: rng.bytes(4096),
        # l field one hex digit wider than FFTW's 20-bit field: FFTW itself aborts on it
        "flag_overflow": lambda: _with_double(texts, _overflowed(double)).encode(),
        "unknown_solver": lambda: _with_double(texts, _edit_first_entry(double, 0, "(fftw_codelet_nonexistent")
                                               ).encode(),
        "foreign_header": lambda: _with_double(texts, double.replace(header, header[:-1] + "0f"[header[-1] == "0"], 1)
                                               ).encode(),
        "not_json_object": lambda: b"[1, 2, 3]",
    }[case]()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)


def _overflowed(double: str) -> str:
    return _edit_first_entry(double, 2, _first_entry_field(double, 2) + "0")


def _flip_in_payload(doc: str) -> bytes:
    """One bit flipped inside the double-precision FFTW text of a valid file."""
    raw = bytearray(doc.encode())
    i = doc.index("fftw_wisdom #x") + len("fftw_wisdom #x")
    raw[i] ^= 0x01
    return bytes(raw)


# case -> the check that must reject it (part of the warning)
CORRUPTIONS = {"pickle": "not a JSON text", "truncated": "not a JSON text", "bit_flip": "checksum",
               "wrong_checksum": "checksum", "empty": "empty file", "directory": "cannot be read",
               "random_bytes": "not a JSON text", "flag_overflow": "wisdom format",
               "unknown_solver": "FFTW rejected it", "foreign_header": "is not this FFTW's",
               "not_json_object": "not a lightsail-optics wisdom file"}


@pytest.mark.parametrize("case", CORRUPTIONS)
def test_corrupt_wisdom_warns_once_and_is_rebuilt(case, tmp_path, rng):
    """Every corruption: no abort (returncode 0), exactly one warning naming the file
    and that it will be rebuilt, a correct FFT (vs numpy.fft), and a valid file after
    the run (then no warning) — except a directory, which cannot be replaced."""
    path = tmp_path / "fftw-wisdom.json"
    _corrupt(case, path, rng)
    out = _run(_PROBE, tmp_path)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["warnings"] == ([1, 1] if case == "directory" else [1, 0]), res["messages"]
    assert str(path) in res["messages"][0] and "rebuilt" in res["messages"][0]
    assert CORRUPTIONS[case] in res["messages"][0]
    assert max(res["errors"]) < 1e-12
    if case != "directory":
        assert _fft._read_wisdom(path, _headers()) is not None
    assert not (tmp_path / "exploited").exists()
    assert not list(tmp_path.glob(".fftw-wisdom.json.*.tmp"))


def test_flag_overflow_case_really_aborts_fftw_unchecked(tmp_path):
    """The malformed payload above is one FFTW cannot survive (kernel/planner.c CK
    assertion): proof that the format check, not luck, keeps the process alive."""
    bad = _overflowed(_valid_texts()[0].decode("ascii"))
    code = ("import sys, pyfftw; t = sys.argv[1].encode(); print(pyfftw.import_wisdom((t, b'', b'')))")
    out = _run(code, tmp_path, bad)
    assert out.returncode != 0 and "assertion failed" in out.stderr


def test_crafted_pickle_is_never_executed(tmp_path):
    """A pickle that runs code when loaded, at the new and the old (pickle) file name,
    is not executed; the control shows the payload is live."""
    control = tmp_path / "control"
    pickle.loads(_crafted_pickle(control)).close()
    assert control.exists()
    marker = tmp_path / "exploited"
    for name in ("fftw-wisdom.json", "fftw-wisdom.pickle"):
        (tmp_path / name).write_bytes(_crafted_pickle(marker))
    out = _run(_PROBE, tmp_path)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["warnings"] == [1, 0]
    assert not marker.exists()


def test_fft_module_never_imports_pickle():
    tree = ast.parse(Path(_fft.__file__).read_text(encoding="utf-8"))
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not any(n and n.split(".")[0] in ("pickle", "dill", "shelve", "marshal") for n in names)


_ROUND_TRIP = """
import sys, warnings
import numpy as np, pyfftw
warnings.simplefilter("error")
from waveoptics._fft import FFTWBackend
be = FFTWBackend(effort="FFTW_MEASURE", threads=1)
a = be.empty((24, 40), np.complex128)
flags = ("FFTW_MEASURE", "FFTW_DESTROY_INPUT", "FFTW_WISDOM_ONLY")
if sys.argv[1] == "write":
    a[...] = 1
    be.fft2(a)
else:
    pyfftw.FFTW(a, a, axes=(-2, -1), flags=flags, threads=1)  # RuntimeError without wisdom
    try:
        b = be.empty((24, 44), np.complex128)
        pyfftw.FFTW(b, b, axes=(-2, -1), flags=flags, threads=1)
        raise SystemExit("FFTW_WISDOM_ONLY planned a shape never learned")
    except RuntimeError:
        pass
"""


def test_saved_wisdom_round_trips_to_a_new_process(tmp_path):
    """Wisdom learned (FFTW_MEASURE) in one process plans WISDOM_ONLY in the next."""
    for step in ("write", "read"):
        out = _run(_ROUND_TRIP, tmp_path, step)
        assert out.returncode == 0, (step, out.stderr)


def test_wisdom_file_round_trips_exactly(tmp_path):
    texts = _valid_texts()
    path = tmp_path / "sub" / "fftw-wisdom.json"
    _fft._write_wisdom(path, texts)
    assert _fft._read_wisdom(path, _headers()) == tuple(texts)
    assert _fft._read_wisdom(tmp_path / "missing.json", _headers()) is None


def test_concurrent_writers_never_expose_a_partial_file(tmp_path):
    """Atomic replace with unique temporary names: readers see no file or a valid one."""
    texts, headers = _valid_texts(), _headers()
    path = tmp_path / "fftw-wisdom.json"
    errors = []

    def write():
        for _ in range(20):
            _fft._write_wisdom(path, texts)

    def read():
        for _ in range(200):
            try:
                _fft._read_wisdom(path, headers)
            except _fft._WisdomError as e:
                errors.append(e)

    threads = [threading.Thread(target=f) for f in (write, write, write, read)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert [p.name for p in tmp_path.iterdir()] == ["fftw-wisdom.json"]


def test_transfer_functions_are_cached_not_rebuilt(monkeypatch):
    calls = []
    real = propagators._build_asm
    monkeypatch.setattr(propagators, "_build_asm", lambda *a: calls.append(1) or real(*a))
    propagators.clear_cache()
    g = Grid(32, 1e-3)
    f = Field(np.exp(-g.r2() / 5e-3**2), g, 1e-6)
    for _ in range(3):
        propagators.angular_spectrum(f, 0.5)
    assert len(calls) == 1


def test_nothing_is_created_at_import():
    """No backend exists until first use (module state is caches only)."""
    import importlib
    import sys

    saved = sys.modules.pop("waveoptics._fft")
    try:
        fresh = importlib.import_module("waveoptics._fft")
        assert fresh._defaults == {}
    finally:
        sys.modules["waveoptics._fft"] = saved


def test_large_buffers_are_recycled_only_after_every_view_dies():
    """The FFTW backend's pool hands a buffer out again only when nothing references it
    (a field's data, or any view of it), so immutable outputs stay intact."""
    import pyfftw

    be = FFTWBackend(effort="FFTW_ESTIMATE", wisdom=False)
    shape = (1024, 1024)  # 16 MiB: pooled
    a = be.empty(shape, np.complex128)
    ptr = a.ctypes.data
    assert pyfftw.is_byte_aligned(a) and a.flags.writeable
    view = a[::2, 1:]
    del a
    b = be.empty(shape, np.complex128)
    assert b.ctypes.data != ptr  # the view keeps the first buffer alive
    del view
    c = be.empty(shape, np.complex128)
    assert c.ctypes.data == ptr
    small = be.empty((64, 64), np.complex128)
    assert type(small.base).__name__ != "_Recycled"


def test_recycled_output_does_not_alias_a_live_field():
    """Two successive steps whose first result is kept must not share memory."""
    g = Grid(1024, 1e-4)
    f = Field(np.exp(-g.r2() / (0.01) ** 2), g, 1e-6)
    be = FFTWBackend(effort="FFTW_ESTIMATE", wisdom=False)
    first = propagators.angular_spectrum(f, 1.0, backend=be)
    saved = first.data.copy()
    second = propagators.angular_spectrum(f, 2.0, backend=be)
    assert not np.shares_memory(first.data, second.data)
    np.testing.assert_array_equal(first.data, saved)


_INTERFACES = """
import sys
from waveoptics._fft import _import_pyfftw
pyfftw = _import_pyfftw()
print("dask.array" in sys.modules, "scipy.fftpack" in sys.modules)   # not loaded by our import
import numpy as np
a = np.arange(16.0).reshape(4, 4) + 0j
ok = np.allclose(pyfftw.interfaces.scipy_fft.fft2(a), np.fft.fft2(a))   # read as an attribute (hcipy does)
print(ok, hasattr(pyfftw.interfaces, "scipy_fftpack"), hasattr(pyfftw.interfaces, "no_such_interface"))
"""


def test_skipped_pyfftw_interfaces_stay_readable_as_attributes(tmp_path):
    """_import_pyfftw keeps dask.array and scipy.fftpack out of the import (start-up), yet a
    library that reads pyfftw.interfaces.scipy_fft after `import pyfftw` (hcipy's
    hcipy._math.fft) still gets it; the reference is numpy.fft.fft2."""
    out = _run(_INTERFACES, tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["False", "False", "True", "True", "False"]


_FORGET_WHILE_PLANNING = """
import threading
import numpy as np
from waveoptics._fft import FFTWBackend
a, b = FFTWBackend(wisdom=False), FFTWBackend(wisdom=False)  # FFTW_MEASURE: planning takes a while
done = threading.Event()

def forget():
    while not done.is_set():
        a.forget_wisdom()

t = threading.Thread(target=forget)
t.start()
try:
    for n in range(8, 48):
        b.release_buffers()
        x = b.empty((n, n + 1), "complex128")
        x[...] = 1.0
        b.fft2(x)
        assert abs(x[0, 0] - n * (n + 1)) < 1e-9
finally:
    done.set()
    t.join()
print("ok")
"""


def test_one_backend_forgetting_wisdom_while_another_plans_does_not_crash_the_process():
    """FFTW's planner and wisdom are process-global and pyfftw locks only plan creation:
    without the module's planner lock, ``forget_wisdom`` on one backend while another
    plans killed the interpreter (SIGFPE, 3 runs of 3). Run in a child process so a
    crash is a failed assertion, not a dead test session."""
    import subprocess
    import sys
    from pathlib import Path

    out = subprocess.run([sys.executable, "-c", _FORGET_WHILE_PLANNING], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[2], timeout=300)
    assert out.returncode == 0 and out.stdout.strip() == "ok", (out.returncode, out.stderr[-400:])
