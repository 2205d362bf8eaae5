"""Segment geometry: the hexagonal lattice, segment indicators and the segment filter.

Flat-to-flat width ``segment_size``, nearest neighbours along ±x and ±60° (lattice
angle 0), as :func:`waveoptics.apertures.hexagonal_segmented`. The segment filter Ŝ
is the exact regular-hexagon transform (polygon formula); ``shape="circle"`` gives the
equal-area circle 2J1(x)/x instead. Part of the segment model (:mod:`atmosphere.segments`).

References
----------
Lee, S.-W. & Mittra, R., "Fourier transform of a polygonal shape function", IEEE
Trans. Antennas Propag. 31, 99 (1983) — polygon transform.
Kittel (reciprocal lattice, Brillouin zone).
"""

from dataclasses import dataclass
import math

import numpy as np
from scipy import special
from scipy.spatial import cKDTree

from ._units import positive

__all__ = ["SHAPES", "Lattice", "hexagon_area", "hexagonal_lattice", "segment_weights", "segment_map",
           "segment_transform"]

SHAPES = ("hexagon", "circle")
_SQRT3 = math.sqrt(3.0)


def hexagon_area(segment_size: float) -> float:
    """Area (√3/2) s² [m²] of a regular hexagon of flat-to-flat width s [m]."""
    return 0.5 * _SQRT3 * float(segment_size) ** 2


def _equal_area_diameter(segment_size: float) -> float:
    """Diameter [m] of the circle with the hexagon's area: s √(2√3/π) = 1.0501 s."""
    return float(segment_size) * math.sqrt(2.0 * _SQRT3 / math.pi)


@dataclass(frozen=True)
class Lattice:
    """Hexagonal Bravais lattice R = n1 a1 + n2 a2, |a1| = |a2| = pitch, 60° apart.

    Attributes
    ----------
    pitch : float
        Centre-to-centre distance of neighbours [m].
    angle : float
        Direction of a1 [rad] from +x (0 for waveoptics' layout).
    """

    pitch: float
    angle: float = 0.0

    @property
    def vectors(self) -> np.ndarray:
        """Rows a1, a2 [m]."""
        t = self.angle + np.array([0.0, math.pi / 3.0])
        return self.pitch * np.stack([np.cos(t), np.sin(t)], axis=1)

    @property
    def reciprocal(self) -> np.ndarray:
        """Rows b1, b2 [1/m] with a_i · b_j = δ_ij (G = g1 b1 + g2 b2)."""
        return np.linalg.inv(self.vectors).T

    @property
    def cell_area(self) -> float:
        """Area of one lattice cell [m²] (= 1 / Brillouin-zone area)."""
        return abs(float(np.linalg.det(self.vectors)))

    def indices(self, centers) -> np.ndarray:
        """Integer lattice coordinates (K, 2) of ``centers`` (K, 2) [m] relative to centre 0.

        Raises
        ------
        ValueError
            If a centre is off the lattice by more than 1e-6 pitch.
        """
        c = np.asarray(centers, dtype=float)
        n = np.linalg.solve(self.vectors.T, (c - c[0]).T).T
        k = np.rint(n)
        if np.max(np.abs(n - k), initial=0.0) > 1e-6:
            raise ValueError("centers are not on a hexagonal lattice of pitch "
                             f"{self.pitch:.6g} m at angle {self.angle:.6g} rad")
        return k.astype(int)

    @classmethod
    def from_centers(cls, centers) -> "Lattice":
        """The lattice through ``centers`` (K >= 2): pitch = nearest-neighbour distance,
        angle = direction of a nearest neighbour reduced to [0, 60°)."""
        c = np.asarray(centers, dtype=float)
        if c.ndim != 2 or c.shape[1] != 2 or len(c) < 2:
            raise ValueError(f"centers must have shape (K, 2) with K >= 2, got {c.shape}")
        dist, idx = cKDTree(c).query(c, k=2)
        i = int(np.argmin(dist[:, 1]))
        d = c[idx[i, 1]] - c[i]
        ang = float(np.mod(math.atan2(d[1], d[0]), math.pi / 3.0))
        ang = 0.0 if abs(ang - math.pi / 3.0) < 1e-9 else ang
        lat = cls(float(np.hypot(*d)), ang)
        lat.indices(c)
        return lat


def hexagonal_lattice(rings: int, pitch, *, angle: float = 0.0) -> np.ndarray:
    """Centres (K, 2) [m] of a hexagonal patch of ``rings`` rings (K = 3r(r+1) + 1).

    Ordered with the centre first. Same layout as waveoptics' segmented aperture for
    ``angle = 0`` (neighbours along ±x and ±60°).
    """
    pitch = positive(pitch, "m", "pitch")
    r = int(rings)
    if r < 0:
        raise ValueError(f"rings must be >= 0, got {rings!r}")
    q, s = (a.ravel() for a in np.mgrid[-r:r + 1, -r:r + 1])
    keep = np.maximum.reduce([np.abs(q), np.abs(s), np.abs(q + s)]) <= r
    n = np.stack([q[keep], s[keep]], axis=1)
    n = n[np.argsort(np.abs(n).sum(axis=1) + np.abs(n.sum(axis=1)), kind="stable")]
    return n @ Lattice(pitch, angle).vectors


def _normals(angle: float) -> np.ndarray:
    """Unit normals (3, 2) of the three pairs of hexagon flats."""
    t = angle + np.arange(3) * math.pi / 3.0
    return np.stack([np.cos(t), np.sin(t)], axis=1)


def segment_weights(x, y, centers, segment_size, *, angle: float = 0.0, supersample: int = 4):
    """Area fraction of every pixel inside each segment, shape (K,) + grid.

    For r0-resolved sub-arrays and tests (the full-size aperture model is
    :func:`waveoptics.apertures.hexagonal_segmented`): segment piston of a sampled
    phase = Σ w_k φ / Σ w_k.

    Parameters
    ----------
    x, y : array_like
        Pixel-centre coordinates [m] of a uniform grid (``np.meshgrid``, 'xy').
    centers : array_like
        Segment centres (K, 2) [m].
    segment_size : float
        Flat-to-flat width [m].
    angle : float
        Lattice angle [rad] (flats face the neighbours).
    supersample : int
        Sub-samples per pixel side.
    """
    x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
    s = positive(segment_size, "m", "segment_size")
    nrm = _normals(angle)
    dx = abs(x[0, 1] - x[0, 0]) if x.shape[1] > 1 else s
    sub = (np.arange(supersample) - (supersample - 1) / 2.0) * dx / supersample
    out = np.zeros((len(centers),) + x.shape)
    for k, c in enumerate(np.asarray(centers, float)):
        inside = lambda px, py: np.all(np.abs(np.stack([px - c[0], py - c[1]], -1) @ nrm.T) <= 0.5 * s, -1)
        out[k] = sum(inside(x + a, y + b).astype(float) for a in sub for b in sub) / supersample**2
    return out


def segment_map(x, y, centers, segment_size, *, angle: float = 0.0, supersample: int = 4):
    """Segment ids (−1 outside) and transmission in [0, 1] on a pixel grid.

    Each pixel goes to the segment covering most of it; its transmission is the
    area fraction covered by all segments (see :func:`segment_weights`).
    """
    w = segment_weights(x, y, centers, segment_size, angle=angle, supersample=supersample)
    ids = np.where(w.max(axis=0) > 0, np.argmax(w, axis=0), -1)
    return ids, np.clip(w.sum(axis=0), 0.0, 1.0)


def segment_transform(fx, fy, segment_size, *, angle: float = 0.0, shape: str = "hexagon"):
    """Normalised segment transform Ŝ(f) = (1/A) ∫_seg exp(−2πi f·r) d²r (real).

    Hexagon (polygon formula, opposite flats paired, k = 2πf):

        Ŝ = (2L / (A |k|²)) Σ_{pairs} (k·n) sin(k·n s/2) sinc(k·t L/2),

    with flat normal n, tangent t, side L = s/√3, area A = (√3/2) s²; Ŝ(0) = 1 and,
    for a tiling hexagon, Ŝ(G) = 0 on the reciprocal lattice (G ≠ 0).
    ``shape="circle"``: 2 J1(π f d)/(π f d) with the equal-area diameter d = 1.0501 s.

    Parameters
    ----------
    fx, fy : array_like
        Spatial frequency [1/m].
    segment_size : float
        Flat-to-flat width s [m].
    angle : float
        Lattice angle [rad].
    shape : {"hexagon", "circle"}

    References
    ----------
    Lee & Mittra (1983) (polygon transform); Goodman, *Fourier Optics* §4.4 (circle).
    """
    fx, fy = np.broadcast_arrays(np.asarray(fx, float), np.asarray(fy, float))
    s = float(segment_size)
    if shape == "circle":
        x = math.pi * np.hypot(fx, fy) * _equal_area_diameter(s)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(x > 0, 2.0 * special.j1(x) / np.where(x > 0, x, 1.0), 1.0)
    if shape != "hexagon":
        raise ValueError(f"shape must be one of {SHAPES}, got {shape!r}")
    kx, ky = 2.0 * math.pi * fx, 2.0 * math.pi * fy
    k2 = kx**2 + ky**2
    side = s / _SQRT3
    acc = np.zeros_like(k2)
    for n in _normals(angle):
        kn = kx * n[0] + ky * n[1]
        kt = -kx * n[1] + ky * n[0]
        acc += kn * np.sin(0.5 * kn * s) * np.sinc(0.5 * kt * side / math.pi)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = 2.0 * side * acc / (hexagon_area(s) * np.where(k2 > 0, k2, 1.0))
    return np.where(k2 > 0, out, 1.0)

