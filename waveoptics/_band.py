"""The zero-padded transfer step on a column band (issue 16): the schedule that
:meth:`waveoptics._fft.FFTWBackend.transfer` runs when a step is padded.

With ``data`` (ny × nx) centred in a padded window ``shape`` (Py × Px) and the centred
``keep`` window (ky × kx) wanted back, only nx columns of the padded array are ever
non-zero before the first column transform, and only kx columns are wanted after the
last. So the step is three passes, none of them over the whole padded array:

1. the *band*, Py × nx: the data in its centre rows, zeros above and below; a column
   FFT (length Py) of each of its nx columns;
2. for each block of rows, in a scratch block of a few hundred KiB that stays in the
   core's cache: the band's row placed in the centre of a zero row of length Px, the
   row FFT, the transfer function's rows (``multiply.rows``), the inverse row FFT, and
   the kx centre columns written to the *keep band* (Py × kx; the band itself when
   kx = nx);
3. the inverse column FFT of each of the keep band's kx columns, and its ky centre rows
   copied out.

That is nx + kx column transforms instead of the 2·Px of a padded FFT pair, one pass
over a band instead of two multiply/transform passes over the padded array, and the
transfer-function multiply done in cache (measured at N = 2048, 2x padding, 2 cores:
0.81-1.05x the 4096² FFT pair in four runs, against 1.07-1.35x for the pruned whole-array schedule
it replaces; peak memory: the band, not the padded array).

The FFTs run on FFTW's own threads (the backend's :attr:`threads`); the copies and the
multiply of a block, in cache, in the calling thread. Worker threads of our own that
shared the passes were faster on an idle machine (0.80x against 0.95x at 4096²) but
lost up to 2x at 1024² right after any OpenMP FFTW call (ours or a user's): FFTW's
OpenMP workers spin ~8 ms after each call and take the core they would run on.
Results equal the whole padded transforms to rounding
(``tests/waveoptics/test_transfer_paths.py``).
"""

import numpy as np

__all__ = ["band_transfer"]

BLOCK_BYTES = 512 << 10
"""Target size of the scratch row block per FFTW thread [bytes]: each thread's rows
stay in its core's 1 MiB L2 cache."""


def _row_blocks(n_rows: int, block: int) -> list:
    """(start, stop) of each block of ``block`` rows (the last may be short: one extra
    plan shape at most)."""
    return [(s, min(s + block, n_rows)) for s in range(0, n_rows, block)]


def band_transfer(be, data: np.ndarray, shape: tuple, multiply, keep: tuple) -> np.ndarray:
    """Unnormalised IFFT(multiply(FFT(data zero-padded to ``shape``))), the centred
    ``keep`` window, by the band schedule (module notes).

    Parameters
    ----------
    be : FFTWBackend
        Supplies aligned arrays (``empty``), its cached FFTW plans (``plan``) and the
        lock held while they run (``_lock``).
    data : ndarray, shape (ny, nx)
        The field samples (not modified).
    shape, keep : tuple of int
        The padded window and the centred output window (each axis >= the data's /
        <= the padded window's).
    multiply : callable with ``rows(block, start)``
        Multiplies rows ``start .. start + len(block)`` of the spectrum (FFT order),
        given in ``block``, in place by the transfer function.
    """
    from ._fft import _centre

    (py, px), nx, dtype = shape, data.shape[1], data.dtype
    rows, cols = _centre(shape, data.shape)
    krows, kcols = _centre(shape, keep)
    block = max(1, min(py, be.threads * BLOCK_BYTES // (px * dtype.itemsize)))
    band = be.empty((py, nx), dtype)
    kband = band if kcols == cols else be.empty((py, keep[1]), dtype)
    scratch = be.empty((block, px), dtype)
    blocks = _row_blocks(py, block)
    plan = lambda a, axis, direction: be.plan(a, a, (axis,), direction, shape)  # noqa: E731 - in place
    with be._lock:  # the cached plans are pointed at this step's arrays until it is done
        col_f = plan(band, 0, "FFTW_FORWARD")
        col_b = plan(kband, 0, "FFTW_BACKWARD")
        row_plans = {k: (plan(scratch[:k], 1, "FFTW_FORWARD"), plan(scratch[:k], 1, "FFTW_BACKWARD"))
                     for k in {b - a for a, b in blocks}}
        band[:rows.start] = 0
        band[rows.stop:] = 0
        band[rows] = data
        col_f.execute()
        for a, b in blocks:
            v = scratch[:b - a]
            v[:, :cols.start] = 0
            v[:, cols.stop:] = 0
            v[:, cols] = band[a:b]
            fwd, inv = row_plans[b - a]
            fwd.execute()
            multiply.rows(v, a)
            inv.execute()
            kband[a:b] = v[:, kcols]
        col_b.execute()
    if keep[0] == py:
        return kband
    out = be.empty(keep, dtype)  # from the buffer pool: no fresh pages to fault in, unlike a copy
    out[...] = kband[krows]
    return out
