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
0.74-0.92x the 4096² FFT pair, against 1.07-1.35x for the pruned whole-array schedule
it replaces; peak memory: the band, not the padded array).

Every pass is split between ``workers`` threads (numpy's copies and multiplies and
FFTW's executes release the GIL), each with its own single-thread FFTW plans, prepared
before any worker starts (planning is not thread-safe). Results equal the whole padded
transforms to rounding (``tests/waveoptics/test_transfer_paths.py``).
"""

import numpy as np

__all__ = ["band_transfer", "chunks"]

BLOCK_BYTES = 512 << 10
"""Target size of one worker's scratch row block [bytes]: it and its transfer-function
rows stay in a 1 MiB L2 cache (measured at 4096 columns, complex128: 256 KiB 0.92x,
512 KiB 0.86x the padded pair)."""


def chunks(n: int, parts: int) -> list:
    """``parts`` contiguous slices covering range(n), sizes differing by at most one."""
    edges = [n * i // parts for i in range(parts + 1)]
    return [slice(a, b) for a, b in zip(edges[:-1], edges[1:])]


def _row_blocks(n_rows: int, block: int, parts: int) -> list:
    """Per worker, the (start, stop) row blocks it owns: whole blocks of ``block`` rows
    dealt out in contiguous runs, so only the last block of all can be short (one
    extra plan shape at most)."""
    starts = list(range(0, n_rows, block))
    return [[(s, min(s + block, n_rows)) for s in starts[run]] for run in chunks(len(starts), parts)]


def band_transfer(be, data: np.ndarray, shape: tuple, multiply, keep: tuple, workers: int) -> np.ndarray:
    """Unnormalised IFFT(multiply(FFT(data zero-padded to ``shape``))), the centred
    ``keep`` window, by the band schedule (module notes).

    Parameters
    ----------
    be : FFTWBackend
        Supplies aligned arrays (``empty``), single-thread plans (``plan1``, wisdom
        saved by ``save_learnt``), the worker threads (``parallel``) and the lock
        under which plans are made (``_lock``).
    data : ndarray, shape (ny, nx)
        The field samples (not modified).
    shape, keep : tuple of int
        The padded window and the centred output window (each axis >= the data's /
        <= the padded window's).
    multiply : callable with ``rows(block, start)``
        Multiplies rows ``start .. start + len(block)`` of the spectrum (FFT order),
        given in ``block``, in place by the transfer function.
    workers : int
        Threads sharing each pass (1: all in the calling thread).
    """
    from ._fft import _centre

    (py, px), (ny, nx), dtype = shape, data.shape, data.dtype
    rows, cols = _centre(shape, data.shape)
    krows, kcols = _centre(shape, keep)
    workers = max(1, min(workers, nx, keep[1], -(-py // 2)))
    block = max(1, min(py, BLOCK_BYTES // (px * dtype.itemsize)))
    band = be.empty((py, nx), dtype)
    kband = band if kcols == cols else be.empty((py, keep[1]), dtype)
    out = be.empty(keep, dtype)
    cpart, kpart = chunks(nx, workers), chunks(keep[1], workers)
    blocks = _row_blocks(py, block, workers)
    scratch = [be.empty((block, px), dtype) for _ in range(workers)]
    with be._lock:  # plans made here, one set per worker, held until done; the workers only execute
        col_f = [be.plan1(band, (slice(None), c), 0, "FFTW_FORWARD", t, shape) for t, c in enumerate(cpart)]
        col_b = [be.plan1(kband, (slice(None), c), 0, "FFTW_BACKWARD", t, shape) for t, c in enumerate(kpart)]
        row_plans = [{k: tuple(be.plan1(s, (slice(0, k), slice(None)), 1, d, t, shape)
                                   for d in ("FFTW_FORWARD", "FFTW_BACKWARD"))
                      for k in {b - a for a, b in blocks[t]}} for t, s in enumerate(scratch)]
        be.save_learnt()

        def columns_forward(t):
            c = cpart[t]
            band[:rows.start, c] = 0
            band[rows.stop:, c] = 0
            band[rows, c] = data[:, c]
            col_f[t].execute()

        def rows_through(t):
            s = scratch[t]
            for a, b in blocks[t]:
                v = s[:b - a]
                v[:, :cols.start] = 0
                v[:, cols.stop:] = 0
                v[:, cols] = band[a:b]
                fwd, inv = row_plans[t][b - a]
                fwd.execute()
                multiply.rows(v, a)
                inv.execute()
                kband[a:b] = v[:, kcols]

        def columns_back(t):
            c = kpart[t]
            col_b[t].execute()
            out[:, c] = kband[krows, c]

        for phase in (columns_forward, rows_through, columns_back):
            be.parallel(phase, workers)
    return out
