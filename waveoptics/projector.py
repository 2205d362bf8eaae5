"""The projector as data: a frozen :class:`Projector` (diameter, illumination, aperture
kind, segment geometry and errors, focus) instead of ``beam=``/``focus=`` strings and
popped keyword arguments, and the one builder of "the projector focused on the sail":
its source grid (:func:`source_grid`) and the sail window (:func:`sail_window`), shared
by the 2-D eta (:mod:`waveoptics.efficiency_2d`), the return light
(:mod:`waveoptics.collection`) and the segment studies of :mod:`lightsail.uplink`.

References
----------
Hexagonal segment geometry: :func:`waveoptics.apertures.hexagonal_segmented`; focus
settings: :mod:`waveoptics.efficiency` (seed §3.2 for the schedule).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._units import positive, to_si
from .grid import Grid

__all__ = ["Projector", "glass_radius", "source_grid", "sail_window", "GRID_MARGIN", "RECEIVER_MARGIN",
           "WINDOW_MARGIN_PIXELS"]

GRID_MARGIN = 1.01  # source grid half-width / glass radius of the forward (projector -> sail) paths
# the return light lands back on the source grid, the receiver: it must also hold the aperture's image,
# magnified by D^2 = (1+beta)/(1-beta) (reflection module), so it keeps a wider margin
RECEIVER_MARGIN = 1.04
WINDOW_MARGIN_PIXELS = 4.0  # the sail window is D_s (1 + 4/n_out): two pixels beyond the rim on each side


@dataclass(frozen=True)
class Projector:
    """A ground projector (SI).

    Attributes
    ----------
    diameter : float
        Outer diameter D_b [m] (hexagonal: of the circle holding the segment centres).
    beam : {"uniform", "gaussian"}
        Illumination; ``truncation`` = w/a for a Gaussian.
    aperture : {"circular", "annular", "hexagonal"}
        ``inner_diameter`` [m] for annular; ``segment_size``, ``gap`` [m] and
        ``obscuration`` [fraction of D_b] for hexagonal, with optional per-segment
        ``piston`` [m], ``tip``/``tilt`` [rad].
    focus : "sail", "none", "schedule" or a distance [m]
        Focus setting (:mod:`waveoptics.efficiency`); ``fill`` for the schedule.
    """

    diameter: float
    beam: str = "uniform"
    truncation: float | None = None
    aperture: str = "circular"
    inner_diameter: float | None = None
    segment_size: float | None = None
    gap: float = 0.0
    obscuration: float = 0.0
    piston: object = None
    tip: object = None
    tilt: object = None
    focus: object = "sail"
    fill: float = 0.9

    def __post_init__(self):
        object.__setattr__(self, "diameter", positive(self.diameter, "m", "diameter"))
        for key in ("inner_diameter", "segment_size"):
            if getattr(self, key) is not None:
                object.__setattr__(self, key, positive(getattr(self, key), "m", key))
        object.__setattr__(self, "gap", to_si(self.gap, "m", "gap"))

    @property
    def glass_radius(self) -> float:
        """Radius reached by the glass [m]: D_b/2, plus a segment's corner f/√3."""
        return glass_radius(self.diameter, self.segment_size if self.aperture == "hexagonal" else None)

    def efficiency_kwargs(self) -> dict:
        """The keyword arguments of :func:`waveoptics.efficiency.transfer_efficiency` and
        its siblings that describe this projector (only the options that apply)."""
        kw = {"aperture_diameter": self.diameter, "beam": self.beam, "truncation": self.truncation,
              "focus": self.focus, "aperture": self.aperture, "fill": self.fill}
        if self.aperture == "annular":
            kw["inner_diameter"] = self.inner_diameter
        if self.aperture == "hexagonal":
            kw.update(segment_size=self.segment_size, gap=self.gap, obscuration=self.obscuration)
            kw.update({k: getattr(self, k) for k in ("piston", "tip", "tilt") if getattr(self, k) is not None})
        return kw


def glass_radius(diameter: float, segment_size: float | None = None) -> float:
    """D_b/2 + f/√3 [m]: segment centres lie within D_b/2, a corner f/√3 beyond."""
    return diameter / 2 + (0.0 if segment_size is None else segment_size / math.sqrt(3))


def source_grid(reach: float, n: int, margin: float = GRID_MARGIN) -> Grid:
    """The n x n source grid of a projector whose glass reaches radius ``reach`` [m]: the
    centred grid holds ((n - 1)//2 + 1/2) dx on its short side, ``margin`` x reach."""
    return Grid((int(n), int(n)), margin * reach / ((int(n) - 1) // 2 + 0.5))


def sail_window(sail_diameter: float, n_out: int) -> tuple:
    """(window side [m], window pitch [m]) of the ``n_out``-sample window over the sail."""
    window = sail_diameter * (1 + WINDOW_MARGIN_PIXELS / n_out)
    return window, window / n_out
