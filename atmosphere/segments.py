"""Segment-level turbulence model for segmented apertures far larger than r0.

A km-class projector has D/r0 ~ 1e4: no grid resolves r0 over it. Here the phase is
described on the segment lattice instead. For segment i centred at R_i with the
normalised segment indicator s(r) (∫ s = 1),

    piston  p_i = ∫ φ(r) s(r − R_i) d²r,
    G-tilt  t_i = ∫ ∇φ(r) s(r − R_i) d²r      (mean wavefront gradient),

so (p, t) is the phase filtered by v(f) = Ŝ(f) [1, 2πi fx, 2πi fy] and sampled on the
lattice. Its covariance is the 2-D integral C_ab(d) = ∫ Φ(f) v_a v_b* cos(2π f·d) d²f
(:func:`piston_structure_function` evaluates the piston part by quadrature), and its
spectrum on the lattice's Brillouin zone is the alias sum

    S(q) = Σ_G Φ(|q + G|) v(q + G) v(q + G)^H,     G on the reciprocal lattice,

which :func:`segment_errors` samples by FFT over the lattice. The segment filter Ŝ is
the exact regular-hexagon transform (polygon formula); ``shape="circle"`` gives the
equal-area circle 2J1(x)/x instead. Everything left inside a segment after its piston
and G-tilt (the intra-segment residual) is computed for the hexagon by quadrature, or
taken from Noll's Δ_J for the equal-area circle (:func:`intrasegment_variance`): the
two agree to 0.6 % for piston removal; with tilt removed the hexagon's G-tilt
residual is 12 % above Noll's Δ_3 (Z-tilt on the hexagon is within 1.1 % of Δ_3).

Geometry follows :func:`waveoptics.apertures.hexagonal_segmented`: flat-to-flat width
``segment_size``, nearest neighbours along ±x and ±60° (lattice angle 0), tip =
wavefront angle about x (gradient along y), tilt = about y (gradient along x).

The model lives in four modules, one concept each, re-exported here so that
``atmosphere.segments.<name>`` keeps working: :mod:`~atmosphere.segment_geometry`
(lattice, hexagon, segment filter), :mod:`~atmosphere.segment_statistics` (structure
functions, alias spectrum), :mod:`~atmosphere.segment_draws` (draws, AO residuals per
draw) and :mod:`~atmosphere.segment_ao` (intra-segment residual, corrected η_a).

References
----------
Noll, R. J., JOSA 66, 207 (1976) — modal residuals Δ_J.
Chanan, G. et al., "Phasing the mirror segments of the Keck telescopes", Appl. Opt.
37, 140 (1998); Troy, M. & Chanan, G., "Diffraction effects from giant segmented-
mirror telescopes", Appl. Opt. 42, 3745 (2003) — segment piston/tip/tilt statistics.
Lee, S.-W. & Mittra, R., "Fourier transform of a polygonal shape function", IEEE
Trans. Antennas Propag. 31, 99 (1983) — polygon transform.
Born & Wolf, *Principles of Optics*, §8.5 (sampling) / Kittel (reciprocal lattice,
Brillouin zone) — alias sum over the reciprocal lattice.
"""

from .segment_ao import corrected_eta_a, intrasegment_strehl, intrasegment_variance, segment_term_variance
from .segment_draws import SegmentErrors, segment_draws, segment_errors, segment_errors_batch
from .segment_geometry import (SHAPES, Lattice, hexagon_area, hexagonal_lattice, segment_map,
                               segment_transform, segment_weights)
from .segment_statistics import alias_spectrum, lattice_structure_function, piston_structure_function

__all__ = [
    "SHAPES",
    "Lattice",
    "hexagon_area",
    "hexagonal_lattice",
    "segment_weights",
    "segment_map",
    "segment_transform",
    "piston_structure_function",
    "alias_spectrum",
    "lattice_structure_function",
    "SegmentErrors",
    "segment_draws",
    "segment_errors",
    "segment_errors_batch",
    "intrasegment_variance",
    "intrasegment_strehl",
    "segment_term_variance",
    "corrected_eta_a",
]
