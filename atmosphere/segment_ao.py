"""Segment AO: what a per-segment piston/tip/tilt correction leaves, and η_a from it.

The intra-segment residual (everything left inside a segment after its piston and
G-tilt) is computed for the hexagon by quadrature, or taken from Noll's Δ_J for the
equal-area circle (:func:`intrasegment_variance`): the two agree to 0.6 % for piston
removal; with tilt removed the hexagon's G-tilt residual is 12 % above Noll's Δ_3
(Z-tilt on the hexagon is within 1.1 % of Δ_3). :func:`corrected_eta_a` composes it
with white measurement noise (extended Maréchal). Part of the segment model
(:mod:`atmosphere.segments`).

References
----------
Noll, R. J., JOSA 66, 207 (1976) — modal residuals Δ_J.
Mahajan, JOSA 73, 860 (1983) — extended Maréchal approximation.
Troy, M. & Chanan, G., Appl. Opt. 42, 3745 (2003).
"""

import math

import numpy as np
from scipy import integrate

from . import zernike
from ._units import positive
from .segment_geometry import _equal_area_diameter, segment_transform
from .segment_statistics import _radial_nodes
from .spectra import check_scales, phase_psd

__all__ = ["segment_term_variance", "corrected_eta_a", "intrasegment_variance", "intrasegment_strehl"]


def segment_term_variance(wavelength: float, segment_size: float, piston_var: float,
                          tip_tilt_var: float) -> float:
    """Phase variance [rad²] over a hexagonal segment from a piston OPD variance [m²]
    and the summed tip² + tilt² [rad²]: k² (σ_p² + <x²> σ_tt²), <x²> = 5 s²/72 (second
    moment of a regular hexagon of flat-to-flat width s about a diameter)."""
    k = 2.0 * math.pi / wavelength
    return k**2 * (piston_var + 5.0 * segment_size**2 / 72.0 * tip_tilt_var)


def corrected_eta_a(segment_size, r0, *, wavelength, L0=math.inf, piston_noise=0.0, tilt_noise=0.0,
                    intra_shape: str = "hexagon") -> float:
    """η_a of a segmented projector whose AO corrects every segment's piston, tip and tilt
    down to white measurement noise: exp(−σ²_intra) exp(−k²(σ_p² + <x²> 2σ_t²)).

    The mean over the noise of what :attr:`SegmentErrors.eta_a` gives for one draw
    (extended Maréchal, coherent fraction; a lower bound when the sail is larger than
    the diffraction core). Needs no lattice, so it serves any segment count (a 4 km
    projector with 10 cm segments has ~1e9).

    Parameters
    ----------
    segment_size : float or Quantity
        Flat-to-flat width [m].
    r0 : float or Quantity
        Fried parameter [m] at ``wavelength``.
    wavelength : float or Quantity
        Wavelength [m].
    L0 : float
        Outer scale [m].
    piston_noise, tilt_noise : float
        Residual piston OPD rms [m] and per-axis tip/tilt rms [rad].
    intra_shape : {"hexagon", "circle"}
        As in :func:`segment_errors`.

    References
    ----------
    Noll (1976); Mahajan, JOSA 73, 860 (1983) (extended Maréchal); Troy & Chanan (2003).
    """
    s = positive(segment_size, "m", "segment_size")
    lam = positive(wavelength, "m", "wavelength")
    for name, v in (("piston_noise", piston_noise), ("tilt_noise", tilt_noise)):
        if not (math.isfinite(v) and v >= 0):
            raise ValueError(f"{name} must be a finite rms >= 0, got {v!r}")
    intra = intrasegment_variance(s, r0, 3, L0=L0, shape=intra_shape)
    return math.exp(-intra - segment_term_variance(lam, s, float(piston_noise) ** 2, 2 * float(tilt_noise) ** 2))



def intrasegment_variance(segment_size, r0, modes_removed: int = 3, *, L0=math.inf,
                          shape: str = "circle") -> float:
    """Mean-square phase inside one segment after removing its low-order modes [rad²].

    ``shape="circle"`` (default, the model's intra-segment term): Noll's Δ_J for the
    circle of equal area, d = 1.0501 s, i.e. Δ_J (d/r0)^(5/3) with exact constants
    (von Kármán by quadrature for finite L0), any J (3 = piston and Z-tilt).
    ``shape="hexagon"``: the regular hexagon itself by quadrature, J = 1 (piston,
    ∫Φ(1 − Ŝ²)) or J = 3 with the model's G-tilt removed,

        ∫ Φ [1 − Ŝ² + 4π² f² <x²> Ŝ² + 2 Ŝ f ∂Ŝ/∂f] d²f,   <x²> = 5 s²/72,

    which is what the lattice model leaves exactly (G-tilt is not the least-squares
    tilt, so it leaves a little more than Z-tilt).

    References
    ----------
    Noll (1976) Table IV / eq. (A2) (exact constants: :func:`atmosphere.zernike.noll_residual`);
    the G-tilt residual follows from the mean gradient over the segment.
    """
    s = positive(segment_size, "m", "segment_size")
    r0, L0, _ = check_scales(r0, L0)
    J = int(modes_removed)
    if shape == "circle":
        return zernike.residual_variance(J, _equal_area_diameter(s), r0, L0)
    if shape != "hexagon" or J not in (1, 3):
        raise ValueError(f"shape='hexagon' supports modes_removed 1 or 3 (got shape={shape!r}, J={J}); "
                         "use shape='circle' for other J")
    return _hexagon_residual(s, r0, L0, J)


def _hexagon_residual(s, r0, L0, J):
    """Quadrature of the hexagon intra-segment residual (see :func:`intrasegment_variance`)."""
    f, w = _radial_nodes(0.25 / s, 100.0 / s, 0.1 / s)
    th = (np.arange(32) + 0.5) * (math.pi / 3.0) / 32
    cx, cy = np.cos(th), np.sin(th)
    S = lambda ff: segment_transform(ff[:, None] * cx, ff[:, None] * cy, s)
    S0 = S(f)
    E = 1.0 - S0**2
    if J == 3:
        dS = (S(f * (1 + 1e-5)) - S(f * (1 - 1e-5))) / 2e-5  # f ∂Ŝ/∂f
        E = E + 4.0 * math.pi**2 * f[:, None] ** 2 * (5.0 * s**2 / 72.0) * S0**2 + 2.0 * S0 * dS
    # Below f s = 1e-2 use the leading small-f terms (avoids cancellation): piston-removed
    # 1 − Ŝ² = (5π²/18)(fs)² + O(f⁴); tilt-removed E = O(f⁴), negligible there.
    small = (5.0 * math.pi**2 / 18.0) * (f[:, None] * s) ** 2 if J == 1 else 0.0
    E = np.where(f[:, None] * s < 1e-2, small, E).mean(axis=1)
    tail = integrate.quad(lambda ff: phase_psd(ff, r0, L0) * 2.0 * math.pi * ff, 100.0 / s, np.inf)[0]
    return float(np.sum(w * phase_psd(f, r0, L0) * E * 2.0 * math.pi * f) + tail)


def intrasegment_strehl(segment_size, r0, modes_removed: int = 3, *, L0=math.inf,
                        shape: str = "circle") -> float:
    """Extended Maréchal factor exp(−σ²) of the intra-segment residual
    (:func:`intrasegment_variance`; default Noll's Δ_J (d/r0)^(5/3), equal-area circle).

    References
    ----------
    Noll (1976); Mahajan, JOSA 73, 860 (1983).
    """
    return math.exp(-intrasegment_variance(segment_size, r0, modes_removed, L0=L0, shape=shape))
