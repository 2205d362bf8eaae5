"""Sampled transverse grid: shape, pixel pitch, centred coordinates and frequencies."""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._units import positive
from .errors import ParameterError

__all__ = ["Grid"]


def _centred(n: int, step: float) -> np.ndarray:
    """FFT-centred sample positions: index ``n // 2`` is the origin."""
    return (np.arange(n) - n // 2) * step


@dataclass(frozen=True)
class Grid:
    """A square-pitch sampling grid, origin at index ``(ny // 2, nx // 2)``.

    Parameters
    ----------
    shape : tuple of int
        ``(ny, nx)`` number of samples; an int means a square grid.
    dx : float or Quantity
        Pixel pitch [m] (the same along both axes).
    """

    shape: tuple
    dx: float

    def __post_init__(self):
        shape = (self.shape, self.shape) if np.isscalar(self.shape) else tuple(self.shape)
        if len(shape) != 2 or any(int(s) != s or s < 1 for s in shape):
            raise ParameterError(f"shape must be two positive integers (ny, nx), got {self.shape!r}")
        object.__setattr__(self, "shape", (int(shape[0]), int(shape[1])))
        object.__setattr__(self, "dx", positive(self.dx, "m", "dx"))

    @property
    def n(self) -> int:
        """Side length of a square grid (raises for a rectangular one)."""
        if self.shape[0] != self.shape[1]:
            raise ParameterError(f"grid is not square: shape {self.shape}")
        return self.shape[0]

    @property
    def extent(self) -> tuple:
        """``(ny * dx, nx * dx)`` physical size [m]."""
        return (self.shape[0] * self.dx, self.shape[1] * self.dx)

    @property
    def x(self) -> np.ndarray:
        """1-D centred x coordinates [m] (axis 1)."""
        return _centred(self.shape[1], self.dx)

    @property
    def y(self) -> np.ndarray:
        """1-D centred y coordinates [m] (axis 0)."""
        return _centred(self.shape[0], self.dx)

    def coords(self) -> tuple:
        """Broadcastable ``(x, y)`` coordinate arrays [m] of shapes (1, nx), (ny, 1)."""
        return self.x[None, :], self.y[:, None]

    def radius(self) -> np.ndarray:
        """2-D radial distance from the origin [m]."""
        return self._r2 ** 0.5

    @cached_property
    def _r2(self) -> np.ndarray:
        x, y = self.coords()
        r2 = x**2 + y**2
        r2.setflags(write=False)
        return r2

    def r2(self) -> np.ndarray:
        """2-D squared radius [m²] (read-only, cached)."""
        return self._r2

    @property
    def df(self) -> tuple:
        """Frequency spacing ``(1/(ny dx), 1/(nx dx))`` [1/m]."""
        return (1.0 / self.extent[0], 1.0 / self.extent[1])

    def freqs(self) -> tuple:
        """Broadcastable centred spatial frequencies ``(fx, fy)`` [1/m], shapes (1, nx), (ny, 1)."""
        fx = _centred(self.shape[1], self.df[1])
        fy = _centred(self.shape[0], self.df[0])
        return fx[None, :], fy[:, None]

    def scaled(self, m: float) -> "Grid":
        """The same shape with pitch ``|m| * dx``."""
        return Grid(self.shape, abs(m) * self.dx)

    def resized(self, shape) -> "Grid":
        """The same pitch with another shape (pad or crop about the origin)."""
        return Grid(shape, self.dx)

    def __repr__(self) -> str:
        return f"Grid(shape={self.shape}, dx={self.dx:.6g} m, extent={self.extent[1]:.6g} m)"
