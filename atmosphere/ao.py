"""AO residuals: modal removal per aperture or per segment, Maréchal and numerical Strehl.

Phase maps are plain arrays [rad] on a pupil grid; segment layouts enter as an integer
segment-id map (−1 outside, ids >= 0 inside), as produced by a segmented-aperture
model (this package does not import :mod:`waveoptics`).

References
----------
Noll, R. J., JOSA 66, 207 (1976) — modal residuals.
Maréchal, A. (1947); Born & Wolf, *Principles of Optics*, §9.1 (7th ed.) — S ≈ exp(−σ²)
(the "extended Maréchal approximation"; Mahajan, JOSA 73, 860 (1983)).
Goodman, J. W., *Introduction to Fourier Optics*, 3rd ed., §4.2 — far field = Fourier
transform of the pupil field.
"""

import math

import numpy as np

from . import zernike

__all__ = [
    "MODES",
    "n_modes",
    "remove_aperture_modes",
    "remove_segment_modes",
    "weighted_variance",
    "marechal_strehl",
    "numerical_strehl",
    "point_screens",
]

#: Named corrections and the number of Noll modes they remove.
MODES = {"piston": 1, "tiptilt": 3, "tip/tilt": 3}


def n_modes(modes) -> int:
    """Number of Noll modes J for ``"piston"`` (1), ``"tiptilt"`` (3) or an int J >= 1."""
    if isinstance(modes, str):
        if modes not in MODES:
            raise ValueError(f"modes must be one of {sorted(MODES)} or an int J >= 1, got {modes!r}")
        return MODES[modes]
    J = int(modes)
    if J < 1:
        raise ValueError(f"modes (Noll J) must be >= 1, got {modes!r}")
    return J


def remove_aperture_modes(phase, x, y, radius, modes="tiptilt", *, weights=None, center=(0.0, 0.0)):
    """Residual phase after removing piston, tip/tilt or Noll modes 1..J over one aperture.

    Parameters
    ----------
    phase : array_like
        Phase [rad], shape ``grid`` or ``(batch,) + grid``.
    x, y : array_like
        Pupil coordinates [m], broadcastable to the grid.
    radius : float
        Aperture radius [m] (Zernike normalisation).
    modes : {"piston", "tiptilt"} or int
        Correction (Noll J).
    weights : array_like, optional
        Aperture transmission / area weights >= 0 (anti-aliased masks welcome).
    center : (float, float)
        Aperture centre [m].

    Returns
    -------
    ndarray
        Residual [rad], zero where ``weights == 0``.

    References
    ----------
    Noll (1976) eq. (4) (modal projection).
    """
    res = zernike.remove_modes(phase, x, y, radius, n_modes(modes), weights=weights, center=center)
    if weights is not None:
        res = np.where(np.asarray(weights) > 0, res, 0.0)
    return res


def _segment_sums(ids, w, cols):
    """Per-segment weighted sums Σ w c_a c_b, shape (nseg, k, k) for columns ``cols``."""
    nseg = int(ids.max()) + 1
    k = len(cols)
    out = np.empty((nseg, k, k))
    for a in range(k):
        for b in range(a, k):
            out[:, a, b] = out[:, b, a] = np.bincount(ids, w * cols[a] * cols[b], minlength=nseg)
    return out


def remove_segment_modes(phase, x, y, segment_ids, modes="tiptilt", *, weights=None):
    """Residual phase after removing per-segment piston, tip/tilt (or Noll modes 1..J).

    Each segment is fitted on its own pixels (weighted least squares), about its
    weighted centroid; for J > 3 the Zernike radius is the largest centroid distance of
    the segment's pixels (the residual does not depend on that choice).

    Parameters
    ----------
    phase : array_like
        Phase [rad] on the grid (2-D).
    x, y : array_like
        Coordinates [m] broadcastable to the grid.
    segment_ids : array_like of int
        Segment id per pixel, −1 outside every segment.
    modes : {"piston", "tiptilt"} or int
        Correction applied on every segment.
    weights : array_like, optional
        Transmission / area weights >= 0 (default 1 inside segments).

    Returns
    -------
    ndarray
        Residual [rad], 0 outside the segments.

    References
    ----------
    Noll (1976) eq. (4), applied per segment.
    """
    phase = np.asarray(phase, dtype=float)
    ids = np.asarray(segment_ids)
    if ids.shape != phase.shape:
        raise ValueError(f"segment_ids shape {ids.shape} must equal phase shape {phase.shape}")
    w = np.ones(phase.shape) if weights is None else np.broadcast_to(np.asarray(weights, float), phase.shape)
    inside = (ids >= 0) & (w > 0)
    xb, yb = np.broadcast_to(x, phase.shape), np.broadcast_to(y, phase.shape)
    J = n_modes(modes)
    out = np.zeros_like(phase)
    if J <= 3:
        out[inside] = _remove_linear(phase[inside], xb[inside], yb[inside], ids[inside], w[inside], J)
        return out
    for s in np.unique(ids[inside]):
        m = inside & (ids == s)
        cx, cy = np.average(xb[m], weights=w[m]), np.average(yb[m], weights=w[m])
        rad = np.max(np.hypot(xb[m] - cx, yb[m] - cy))
        out[m] = zernike.remove_modes(phase[m], xb[m], yb[m], rad, J, weights=w[m], center=(cx, cy))
    return out


def _remove_linear(p, x, y, ids, w, J):
    """Per-segment weighted LS removal of span{1} (J=1) or span{1, x, y} (J=2, 3)."""
    nseg = int(ids.max()) + 1
    sw = np.bincount(ids, w, minlength=nseg)
    cx, cy = np.bincount(ids, w * x, minlength=nseg) / sw, np.bincount(ids, w * y, minlength=nseg) / sw
    dx, dy = x - cx[ids], y - cy[ids]
    cols = [np.ones_like(p), dx, dy][: 1 if J == 1 else 3]
    A = _segment_sums(ids, w, cols)
    b = np.stack([np.bincount(ids, w * c * p, minlength=nseg) for c in cols], axis=-1)
    used = sw > 0
    coef = np.zeros_like(b)
    coef[used] = np.linalg.solve(A[used], b[used][..., None])[..., 0]
    if J == 2:  # Noll j=2 is x-tilt only
        coef[:, 2] = 0.0
    fit = sum(coef[ids, k] * cols[k] for k in range(len(cols)))
    return p - fit


def weighted_variance(phase, weights=None) -> float:
    """Weighted mean-square phase about its weighted mean [rad²] (σ² of Maréchal)."""
    phase = np.asarray(phase, dtype=float)
    w = np.ones(phase.shape) if weights is None else np.broadcast_to(np.asarray(weights, float), phase.shape)
    mean = np.sum(w * phase) / np.sum(w)
    return float(np.sum(w * (phase - mean) ** 2) / np.sum(w))


def marechal_strehl(variance):
    """Extended Maréchal Strehl ratio exp(−σ²) for phase variance σ² [rad²].

    References
    ----------
    Mahajan, JOSA 73, 860 (1983); Born & Wolf §9.1.
    """
    variance = np.asarray(variance, dtype=float)
    if np.any(variance < 0):
        raise ValueError("variance (σ² [rad²]) must be >= 0")
    return np.exp(-variance)


def numerical_strehl(phase, transmission, *, pad: int = 4) -> float:
    """Strehl ratio: peak of |FT(A e^{iφ})|² over the peak of |FT(A)|², by numpy FFT.

    The pupil is zero-padded to ``pad`` times its shape, so the far field is sampled
    at λ/(pad·L) for a pupil array of width L. The unaberrated peak is on axis,
    |Σ A|²; the aberrated peak is the largest sample, which for a phase with residual
    tilt can fall between samples (up to ~(π/2pad)²/3 low, 5 % at pad = 4).

    Parameters
    ----------
    phase : array_like
        Pupil phase [rad], 2-D.
    transmission : array_like
        Amplitude transmission A >= 0 on the same grid.
    pad : int
        Zero-padding factor (>= 1).

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, §4.2 (Fraunhofer = FT of the pupil);
    Born & Wolf §9.1 (Strehl ratio).
    """
    A = np.asarray(transmission, dtype=float)
    phase = np.asarray(phase, dtype=float)
    if A.shape != phase.shape or A.ndim != 2:
        raise ValueError(f"phase {phase.shape} and transmission {A.shape} must be equal 2-D shapes")
    if int(pad) < 1:
        raise ValueError(f"pad must be >= 1, got {pad}")
    shape = tuple(int(pad) * s for s in A.shape)
    far = np.fft.fft2(A * np.exp(1j * phase), s=shape)
    return float(np.max(np.abs(far) ** 2) / np.sum(A) ** 2)


def point_screens(x, y, r0, rng, count: int, *, L0=math.inf):
    """Gaussian phase samples [rad] at a few points with the exact turbulence statistics.

    Draws φ(r_i) − φ(0) with covariance ½[D(r_i) + D(r_j) − D(|r_i − r_j|)] from the
    exact structure function (Cholesky factor), so every spatial scale — including the
    low orders FFT screens miss — is right. Cost O(N³ + N² count) for N points: meant
    for pupils of a few thousand samples (tests, sub-apertures), not large screens.

    Parameters
    ----------
    x, y : array_like
        Point coordinates [m] (same shape).
    r0 : float or Quantity
        Fried parameter [m].
    rng : numpy.random.Generator
        Source of the draws.
    count : int
        Number of independent screens.
    L0 : float or Quantity
        Outer scale [m] (inf: Kolmogorov).

    Returns
    -------
    ndarray
        Shape ``(count,) + x.shape``.

    References
    ----------
    Fried (1965); Schmidt (2010) §9.2 (structure function); the covariance of
    increments is the standard structure-function identity.
    """
    from .spectra import structure_function

    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    px, py = x.ravel(), y.ravel()
    d0 = structure_function(np.hypot(px, py), r0, L0)
    dij = structure_function(np.hypot(px[:, None] - px, py[:, None] - py), r0, L0)
    B = 0.5 * (d0[:, None] + d0[None, :] - dij)
    vals, vecs = np.linalg.eigh(B)
    L = vecs * np.sqrt(np.clip(vals, 0.0, None))
    draws = L @ rng.standard_normal((px.size, int(count)))
    return draws.T.reshape((int(count),) + x.shape)
