"""Segment draws: correlated per-segment piston/tip/tilt on the lattice, and what the
AO leaves (:class:`SegmentErrors`).

The draws sample the lattice alias spectrum (:func:`atmosphere.segment_statistics.alias_spectrum`)
by FFT over a periodic patch, with the lowest frequencies drawn at random in-cell
frequencies and nested subharmonics. Part of the segment model (:mod:`atmosphere.segments`).

References
----------
Paulson, Wu & Davis, JOSA B 36, 3249 (2019) (randomised spectral sampling);
Lane et al. (1992) (subharmonics); Troy, M. & Chanan, G., Appl. Opt. 42, 3745 (2003).
"""

from dataclasses import dataclass
import math

import numpy as np

from ._units import positive
from .segment_ao import intrasegment_variance, segment_term_variance
from .segment_geometry import Lattice
from .segment_statistics import _fft_size, _grid_q, alias_spectrum
from .spectra import check_scales

__all__ = ["SegmentErrors", "segment_draws", "segment_errors", "segment_errors_batch"]


@dataclass(frozen=True)
class SegmentErrors:
    """Per-segment turbulence errors and what an AO correction leaves.

    Attributes
    ----------
    piston, tip, tilt : ndarray (K,)
        Turbulent segment piston OPD [m] (array mean removed), tip (about x, gradient
        along y) and tilt (about y, gradient along x) [rad], G-tilt definition.
    residual_piston, residual_tip, residual_tilt : ndarray (K,)
        After the AO: corrected terms are replaced by their measurement error, the
        others are left as they are.
    intra_variance : float
        Mean-square phase inside a segment beyond piston and tilt [rad²] at
        ``wavelength`` (:func:`intrasegment_variance`).
    wavelength : float
        Wavelength [m] for the phase statements.
    segment_size : float
        Flat-to-flat width [m].
    """

    piston: np.ndarray
    tip: np.ndarray
    tilt: np.ndarray
    residual_piston: np.ndarray
    residual_tip: np.ndarray
    residual_tilt: np.ndarray
    intra_variance: float
    wavelength: float
    segment_size: float

    @property
    def segment_phase_variance(self) -> float:
        """Aperture-averaged residual phase variance from the per-segment terms [rad²]:
        k² [var(piston) + <x²> mean(tip² + tilt²)], <x²> = 5 s²/72 for a hexagon.

        Exact when tip/tilt are corrected (independent noise); for uncorrected G-tilt
        the small cross-term with the intra-segment residual is neglected."""
        p = self.residual_piston - self.residual_piston.mean()
        return segment_term_variance(self.wavelength, self.segment_size, float(np.mean(p**2)),
                                     float(np.mean(self.residual_tip**2 + self.residual_tilt**2)))

    @property
    def eta_a(self) -> float:
        """Coherent-fraction estimate of η_a: exp(−σ²_intra) exp(−σ²_segments).

        The power in the diffraction-limited core relative to the unaberrated case
        (extended Maréchal approximation, valid for σ² ≲ 1); power scattered into the
        halo counts as lost, so for a sail larger than the core this is a lower bound.
        The exact composition with the segmented aperture and propagation is done in
        :mod:`validation`.
        """
        return float(math.exp(-self.intra_variance - self.segment_phase_variance))



def _check_correct(correct) -> tuple:
    correct = (correct,) if isinstance(correct, str) else tuple(correct)
    bad = [c for c in correct if c not in ("piston", "tip", "tilt")]
    if bad:
        raise ValueError(f"correct must name terms among 'piston', 'tip', 'tilt', got {bad}")
    return correct


def segment_draws(centers, segment_size, r0, L0, rng, *, wavelength, count: int = 1,
                  pad: int = 2, aliases: int = 6, segment_shape: str = "hexagon") -> np.ndarray:
    """Turbulent per-segment [piston OPD [m], tip [rad], tilt [rad]], shape (count, K, 3).

    Draws on the segment lattice with the aliased spectrum :func:`alias_spectrum` on a
    periodic patch of ``pad`` times the array extent: FFT over the lattice for all
    but the lowest frequencies, which (a block of 13×13 cells and nested 3×3
    subharmonic cells down to 1/(30 L0), or to 1e-6 of the patch frequency for
    Kolmogorov) are drawn at random in-cell frequencies, so that the expected
    statistics are those of the spectrum (a plain FFT misses 25–40 % of the
    Kolmogorov D_p, :func:`lattice_structure_function`). Tip and tilt are G-tilts
    (mean wavefront gradient over the segment). Parameters as in :func:`segment_errors`.

    References
    ----------
    Paulson, Wu & Davis, JOSA B 36, 3249 (2019) (randomised spectral sampling);
    Lane et al. (1992) (subharmonics); Troy & Chanan (2003).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError("rng must be a numpy.random.Generator (np.random.default_rng(seed))")
    s = positive(segment_size, "m", "segment_size")
    r0s, L0s, _ = check_scales(r0, L0)
    lam = positive(wavelength, "m", "wavelength")
    lat = Lattice.from_centers(centers)
    if s > lat.pitch * (1 + 1e-9):
        raise ValueError(f"segment_size {s:.6g} m exceeds the lattice pitch {lat.pitch:.6g} m; "
                         "use segment_size <= pitch (pitch = segment_size + gap)")
    n = lat.indices(centers)
    n = n - n.min(axis=0)
    shape = tuple(_fft_size(max(8, int(pad) * (int(m) + 1))) for m in n.max(axis=0))
    spec = lambda q, terms="all": alias_spectrum(q, lat, s, r0s, L0s, wavelength=lam, aliases=aliases,
                                                 segment_shape=segment_shape, terms=terms)
    levels = _nest_levels(L0s, min(shape) * lat.pitch)
    return _draw_fields(spec, lat, shape, n, rng, levels, int(count))


def segment_errors(centers, segment_size, r0, L0, rng, *, wavelength,
                   correct=("piston", "tip", "tilt"), piston_noise=0.0, tilt_noise=0.0,
                   pad: int = 2, aliases: int = 6, segment_shape: str = "hexagon",
                   intra_shape: str = "hexagon") -> SegmentErrors:
    """Correlated per-segment piston/tip/tilt (one draw) and what the AO leaves.

    The turbulent terms come from :func:`segment_draws`; the AO replaces each
    corrected term by an independent Gaussian measurement error of rms
    ``piston_noise`` [m] or ``tilt_noise`` [rad] (perfect actuators, white noise:
    deliberately simple). The intra-segment residual is what is left after piston and
    G-tilt (:func:`intrasegment_variance`): by default the hexagon value, which is
    what the lattice model leaves exactly (11 % above Noll's Δ_3 for the equal-area
    circle, ``intra_shape="circle"``, because G-tilt is not the least-squares tilt).

    Parameters
    ----------
    centers : array_like
        Segment centres (K, 2) [m] on a hexagonal lattice (e.g.
        ``SegmentedAperture.centers``).
    segment_size : float or Quantity
        Flat-to-flat width [m] (<= pitch).
    r0 : float or Quantity
        Fried parameter [m] at ``wavelength``.
    L0 : float or Quantity
        Outer scale [m] (inf: Kolmogorov).
    rng : numpy.random.Generator
        Source of all draws.
    wavelength : float or Quantity
        Wavelength [m] at which r0 is given (OPD does not depend on it).
    correct : iterable of {"piston", "tip", "tilt"}
        Terms the AO corrects per segment.
    piston_noise, tilt_noise : float
        Measurement-error rms of the corrected piston OPD [m] and angles [rad].
    pad, aliases : int
        Patch size factor; reciprocal-lattice alias orders summed (±aliases).
    segment_shape : {"hexagon", "circle"}
        Segment filter.
    intra_shape : {"hexagon", "circle"}
        Intra-segment residual: hexagon with G-tilt removed, or Noll Δ_3 (equal-area
        circle, Z-tilt).

    Returns
    -------
    SegmentErrors

    References
    ----------
    Troy & Chanan (2003); Noll (1976) (intra-segment Δ_3).
    """
    return segment_errors_batch(centers, segment_size, r0, L0, rng, wavelength=wavelength, count=1,
                                correct=correct, piston_noise=piston_noise, tilt_noise=tilt_noise, pad=pad,
                                aliases=aliases, segment_shape=segment_shape, intra_shape=intra_shape)[0]


def segment_errors_batch(centers, segment_size, r0, L0, rng, *, wavelength, count: int,
                         correct=("piston", "tip", "tilt"), piston_noise=0.0, tilt_noise=0.0,
                         pad: int = 2, aliases: int = 6, segment_shape: str = "hexagon",
                         intra_shape: str = "hexagon") -> list:
    """``count`` independent :func:`segment_errors` draws from one lattice spectrum.

    The alias-folded spectrum is built once and the turbulence drawn for all
    realisations together (:func:`segment_draws` with ``count``), then each draw gets
    its own AO measurement noise, so ``count=1`` consumes the generator exactly as
    :func:`segment_errors` does. Parameters as there.

    Returns
    -------
    list of SegmentErrors
    """
    correct = _check_correct(correct)
    draws = segment_draws(centers, segment_size, r0, L0, rng, wavelength=wavelength, pad=pad,
                          aliases=aliases, segment_shape=segment_shape, count=count)
    s, lam = positive(segment_size, "m", "segment_size"), positive(wavelength, "m", "wavelength")
    intra = intrasegment_variance(s, r0, 3, L0=L0, shape=intra_shape)
    return [_corrected(X, correct, piston_noise, tilt_noise, rng, intra, lam, s) for X in draws]


def _corrected(X, correct, piston_noise, tilt_noise, rng, intra, lam, s) -> SegmentErrors:
    """One draw's turbulent terms and the AO residuals (corrected terms → noise)."""
    p, tp, tl = X.T
    p = p - p.mean()
    noise = lambda on, rms: rng.normal(0.0, float(rms), len(p)) if on else None
    res = [noise("piston" in correct, piston_noise), noise("tip" in correct, tilt_noise),
           noise("tilt" in correct, tilt_noise)]
    res = [v if r is None else r for v, r in zip((p, tp, tl), res)]
    return SegmentErrors(p, tp, tl, res[0], res[1], res[2], intra, lam, s)


_BLOCK = 6  # low-order block half-width [FFT cells] drawn at random in-cell frequencies


def _nest_levels(L0: float, width: float) -> int:
    """3×3 subharmonic levels inside the central cell: down to cells < 1/(30 L0), or
    for Kolmogorov to 1e-6 of the patch frequency (the rest adds < 0.1 % to D_p)."""
    target = 30.0 * L0 / width if math.isfinite(L0) else 1e6
    return int(min(14, max(1, math.ceil(math.log(max(target, 1.0), 3.0)))))


def _low_cells(levels: int, shape):
    """Centres and sizes [FFT-cell units] of the block cells (but the central one; only
    cells of the M1 × M2 FFT lattice, k in [−M/2, M/2)) and of the nested 3×3
    subharmonic cells inside the central cell."""
    b1, b2 = (np.arange(max(-_BLOCK, -(m // 2)), min(_BLOCK, (m - 1) // 2) + 1) for m in shape)
    k = np.stack(np.meshgrid(b1, b2, indexing="ij"), -1).reshape(-1, 2).astype(float)
    k = k[np.any(k != 0, axis=1)]
    ring = np.array([(i, j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)], float)
    nest = [ring * 3.0**-p for p in range(1, levels + 1)]
    sizes = [np.ones(len(k))] + [np.full(8, 3.0**-p) for p in range(1, levels + 1)]
    return np.concatenate([k] + nest), np.concatenate(sizes)


def _factor(S) -> np.ndarray:
    """L with L L^H = S for stacked Hermitian PSD 3×3 matrices (clipped eigenvalues)."""
    vals, vecs = np.linalg.eigh(S)
    return vecs * np.sqrt(np.clip(vals, 0.0, None))[..., None, :]


def _draw_fields(spec, lat: Lattice, shape, n, rng, levels: int, count: int) -> np.ndarray:
    """One real draw (K, 3) of [piston, tip, tilt] at lattice offsets ``n`` (K, 2) >= 0.

    Cells outside the low-order block: FFT at the cell-centre frequency, weight
    S(q) ΔA (the real part of the transform of L z, L L^H = S ΔA, E|z|² = 2). Block
    and nested cells: one component each at a frequency uniform in the cell, weight
    S(q) ΔA size² (the G = 0 term at that frequency, the smooth alias terms at the
    cell centre), so that on average each cell contributes its exact G = 0 integral
    (randomised spectral sampling, as :mod:`atmosphere.screens` does for screens).
    """
    M1, M2 = shape
    dA = 1.0 / (lat.cell_area * M1 * M2)
    k1 = np.fft.fftfreq(M1, 1.0 / M1)[:, None]
    k2 = np.fft.fftfreq(M2, 1.0 / M2)[None, :]
    S = spec(_grid_q(lat, shape))
    S[(np.abs(k1) <= _BLOCK) & (np.abs(k2) <= _BLOCK)] = 0.0
    L = _factor(S * dA)
    normal = lambda *sh: rng.standard_normal(sh) + 1j * rng.standard_normal(sh)
    centres, sizes = _low_cells(levels, shape)
    B = lat.reciprocal
    to_q = lambda k: k[..., :1] / M1 * B[0] + k[..., 1:] / M2 * B[1]
    alias = spec(to_q(centres), "aliases")  # smooth across a cell: taken at its centre
    out = np.empty((count, len(n), 3))
    chunk = max(1, int(4e6 // (M1 * M2 * 3 + 20 * len(sizes) * (len(n) + 9))))
    for i in range(0, count, chunk):
        m = min(chunk, count - i)
        c = np.einsum("abij,kabj->kabi", L, normal(m, M1, M2, 3))
        X = (np.fft.ifft2(c, axes=(1, 2)) * (M1 * M2)).real[:, n[:, 0], n[:, 1]]
        kq = centres + sizes[:, None] * (rng.random((m,) + centres.shape) - 0.5)
        Sq = spec(to_q(kq), "zero") + alias
        amp = np.einsum("kcij,kcj->kci", _factor(Sq * (dA * sizes**2)[:, None, None]),
                        normal(m, len(sizes), 3))
        ph = np.exp(2j * math.pi * (n[None, :, None, 0] * kq[:, None, :, 0] / M1
                                    + n[None, :, None, 1] * kq[:, None, :, 1] / M2))
        out[i:i + m] = X + np.einsum("knc,kci->kni", ph, amp).real
    return out

