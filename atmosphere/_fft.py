"""The FFT of the atmosphere package: pyfftw's scipy.fft interface when importable,
else scipy.fft.

A private copy (``waveoptics/_fft.py`` owns the application's backends and wisdom):
the physics packages never import each other (tests/test_architecture.py), and this
package needs only a few plain transforms (Fourier shifts and rotations of screens).
"""

import os

__all__ = ["scipy_fft", "aligned_empty", "inverse_fft2_in_place"]

_plan_cache: dict = {}   # (shape, dtype, threads) -> in-place inverse FFTW plan, re-pointed at each buffer


def scipy_fft():
    """scipy.fft-compatible module: pyfftw's interface if importable, else scipy.fft."""
    try:
        from pyfftw.interfaces import scipy_fft as fft
        return fft
    except ImportError:  # pragma: no cover - pyfftw is a dependency
        import scipy.fft
        return scipy.fft


def aligned_empty(shape, dtype="complex128"):
    """An uninitialised SIMD-aligned array (numpy's when pyfftw is missing)."""
    try:
        import pyfftw
    except ImportError:  # pragma: no cover - pyfftw is a dependency
        import numpy as np
        return np.empty(shape, dtype)
    return pyfftw.empty_aligned(shape, dtype=dtype)


def inverse_fft2_in_place(buf):
    """Unnormalised inverse 2-D FFT of ``buf`` (an :func:`aligned_empty` array), in place,
    on all cores. The FFTW plan is kept per (shape, dtype) and re-pointed at each buffer
    (it references the last one until the next call); see :func:`_inverse_plan`."""
    try:
        import pyfftw
    except ImportError:  # pragma: no cover - pyfftw is a dependency
        import scipy.fft
        buf[...] = scipy.fft.ifft2(buf, norm="forward", overwrite_x=True, workers=os.cpu_count() or 1)
        return buf
    threads = os.cpu_count() or 1
    key = (buf.shape, buf.dtype.str, threads)
    plan = _plan_cache.get(key)
    if plan is None:
        if len(_plan_cache) >= 4:
            _plan_cache.clear()
        tmp = pyfftw.empty_aligned(buf.shape, dtype=buf.dtype)   # FFTW_MEASURE overwrites what it plans on
        plan = _plan_cache[key] = _inverse_plan(pyfftw, tmp, threads)
    plan.update_arrays(buf, buf)
    plan.execute()
    return buf


def _inverse_plan(pyfftw, buf, threads):
    """The in-place inverse plan of ``buf``: from the FFTW wisdom in this process when it
    has this transform (the same 2-D complex128 inverse a propagation step uses, so an
    application that loaded its wisdom, or ran ``lightsail wisdom``, plans instantly
    with the measured plan: 164 ms at 2048² on 2 loaded cores), else FFTW_MEASURE with
    planning capped at 1 s (its plan ran 359 ms; unlimited measuring took 26 s)."""
    kw = dict(axes=(-2, -1), direction="FFTW_BACKWARD", threads=threads)
    try:
        return pyfftw.FFTW(buf, buf, flags=("FFTW_MEASURE", "FFTW_DESTROY_INPUT", "FFTW_WISDOM_ONLY"), **kw)
    except RuntimeError:
        return pyfftw.FFTW(buf, buf, flags=("FFTW_MEASURE", "FFTW_DESTROY_INPUT"), planning_timelimit=1.0, **kw)
