"""A complex scalar field bound to its sampling grid and wavelength."""

from dataclasses import dataclass

import numpy as np

from ._units import positive, to_si
from . import _fft
from .errors import ParameterError
from .grid import Grid, _centred

__all__ = ["Field"]


@dataclass(frozen=True, eq=False)
class Field:
    """Immutable sampled complex field.

    The physical field is ``data * exp(i k r² curvature / 2)``: a spherical reference
    wave of curvature ``curvature`` [1/m] (radius 1/curvature; > 0 diverging, < 0
    converging, 0 plane; time dependence exp(-iωt), Goodman's convention) is carried
    analytically, so a km-scale aperture focused at 10^8 m needs no sampling of its
    focus phase. ``|data|²`` is irradiance [W/m²]; ``power`` is in watts.

    Parameters
    ----------
    data : array_like of complex, shape ``grid.shape``
        Complex amplitude [√(W/m²)]; copied and made read-only; must be finite.
    grid : Grid
        Sampling of ``data``.
    wavelength : float or Quantity
        Vacuum wavelength [m], > 0.
    curvature : float or Quantity, optional
        Curvature of the analytic reference sphere [1/m].
    """

    data: np.ndarray
    grid: Grid
    wavelength: float
    curvature: float = 0.0

    def __post_init__(self):
        if not isinstance(self.grid, Grid):
            raise ParameterError(f"grid must be a waveoptics.Grid, got {type(self.grid).__name__}")
        src = np.asarray(self.data)
        data = _aligned_empty(src.shape, np.result_type(src, np.complex64))
        data[...] = src
        if data.shape != self.grid.shape:
            raise ParameterError(f"data shape {data.shape} does not match grid shape {self.grid.shape}")
        if not np.isfinite(data).all():
            raise ParameterError("field data contains NaN or inf: every sample must be finite")
        data.setflags(write=False)
        object.__setattr__(self, "data", data)
        object.__setattr__(self, "wavelength", positive(self.wavelength, "m", "wavelength"))
        object.__setattr__(self, "curvature", to_si(self.curvature, "1/m", "curvature"))

    @classmethod
    def _trusted(cls, data, grid, wavelength, curvature=0.0) -> "Field":
        """Build without copying or validating (for propagators whose inputs were validated)."""
        self = object.__new__(cls)
        data.setflags(write=False)
        for name, value in (("data", data), ("grid", grid), ("wavelength", wavelength),
                            ("curvature", float(curvature))):
            object.__setattr__(self, name, value)
        return self

    def replace(self, data=None, grid=None, curvature=None) -> "Field":
        """A new field with some attributes replaced (validated)."""
        return Field(self.data if data is None else data, self.grid if grid is None else grid,
                     self.wavelength, self.curvature if curvature is None else curvature)

    # --- derived quantities -------------------------------------------------------
    @property
    def k(self) -> float:
        """Wavenumber 2π/λ [rad/m]."""
        return 2 * np.pi / self.wavelength

    @property
    def intensity(self) -> np.ndarray:
        """Irradiance |U|² [W/m²]."""
        return np.abs(self.data) ** 2

    @property
    def power(self) -> float:
        """Total power Σ|U|² dx² [W]."""
        return float(np.vdot(self.data, self.data).real) * self.grid.dx**2

    @property
    def phase(self) -> np.ndarray:
        """Phase of ``data`` [rad] (relative to the reference sphere)."""
        return np.angle(self.data)

    def total_phase(self) -> np.ndarray:
        """Phase including the reference sphere [rad], unwrapped radially: k r² c / 2 + arg(data)."""
        return self.phase + 0.5 * self.k * self.curvature * self.grid.r2()

    def physical(self) -> np.ndarray:
        """Complex field including the reference sphere (aliases if the sphere is undersampled)."""
        return self.data * np.exp(0.5j * self.k * self.curvature * self.grid.r2())

    # --- sampling changes ------------------------------------------------------------
    def with_curvature(self, curvature) -> "Field":
        """The same physical field expressed against another reference sphere [1/m].

        The difference of the two spheres is multiplied into ``data``; check it is
        sampled (|Δc| k r_max dx < π) before relying on the result.
        """
        c = to_si(curvature, "1/m", "curvature")
        chirp = np.exp(0.5j * self.k * (self.curvature - c) * self.grid.r2())
        return Field._trusted((self.data * chirp).astype(self.data.dtype), self.grid, self.wavelength, c)

    def pad(self, shape) -> "Field":
        """Zero-pad about the origin to ``shape`` (each side >= the current one)."""
        return self._resize(shape, grow=True)

    def crop(self, shape) -> "Field":
        """Crop about the origin to ``shape`` (each side <= the current one)."""
        return self._resize(shape, grow=False)

    def _resize(self, shape, grow: bool) -> "Field":
        new = self.grid.resized(shape)
        old_shape, new_shape = self.grid.shape, new.shape
        if any((b < a) if grow else (b > a) for a, b in zip(old_shape, new_shape)):
            raise ParameterError(f"cannot {'pad' if grow else 'crop'} shape {old_shape} to {new_shape}")
        out = np.zeros(new_shape, self.data.dtype) if grow else None
        big, small = (new_shape, old_shape) if grow else (old_shape, new_shape)
        sl = tuple(slice(b // 2 - s // 2, b // 2 - s // 2 + s) for b, s in zip(big, small))
        if grow:
            out[sl] = self.data
        else:
            out = self.data[sl].copy()
        return Field._trusted(out, new, self.wavelength, self.curvature)

    def resample(self, grid: Grid) -> "Field":
        """Band-limited (Fourier / trigonometric) interpolation onto ``grid``.

        Exact for fields band-limited to the current grid's Nyquist band; the new grid
        may have any pitch and shape. Energy outside the new window is dropped (compare
        ``power`` before and after). Cost O(N² M) by separable matrix DFTs.
        """
        spectrum = np.fft.fftshift(_fft.get_backend("scipy").fft2(np.fft.ifftshift(self.data).astype(complex)))
        ay = _interp_matrix(self.grid.shape[0], self.grid.dx, grid.y)
        ax = _interp_matrix(self.grid.shape[1], self.grid.dx, grid.x)
        out = (ay @ spectrum @ ax.T).astype(self.data.dtype)
        return Field._trusted(out, grid, self.wavelength, self.curvature)

    # --- arithmetic -----------------------------------------------------------------
    def _check_compatible(self, other: "Field") -> None:
        if self.grid != other.grid:
            raise ParameterError(f"fields have different sampling: {self.grid} vs {other.grid}")
        if self.wavelength != other.wavelength:
            raise ParameterError(
                f"fields have different wavelength: {self.wavelength:.9g} m vs {other.wavelength:.9g} m")
        if self.curvature != other.curvature:
            raise ParameterError(
                f"fields have different reference curvature: {self.curvature:.6g} vs {other.curvature:.6g} 1/m;"
                " convert one with with_curvature()")

    def _binary(self, other, op) -> "Field":
        if isinstance(other, Field):
            self._check_compatible(other)
            other = other.data
        return Field(op(self.data, other), self.grid, self.wavelength, self.curvature)

    def __add__(self, other):
        return self._binary(other, np.add)

    def __sub__(self, other):
        return self._binary(other, np.subtract)

    def __mul__(self, other):
        return self._binary(other, np.multiply)

    __radd__ = __add__
    __rmul__ = __mul__

    def __neg__(self):
        return Field._trusted(-self.data, self.grid, self.wavelength, self.curvature)

    def __repr__(self) -> str:
        return (f"Field({self.grid!r}, wavelength={self.wavelength:.6g} m, "
                f"curvature={self.curvature:.6g} 1/m, power={self.power:.6g} W, dtype={self.data.dtype})")


def _aligned_empty(shape, dtype, alignment: int = 64) -> np.ndarray:
    """An uninitialised C-contiguous array whose data start on a 64-byte boundary
    (so FFTW's SIMD plans can read field data in place)."""
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(nbytes + alignment, np.uint8)
    offset = (-raw.ctypes.data) % alignment
    return raw[offset:offset + nbytes].view(dtype).reshape(shape)


def _interp_matrix(n: int, dx: float, x_out: np.ndarray) -> np.ndarray:
    """Matrix mapping a centred length-``n`` DFT spectrum to samples at ``x_out``.

    The Nyquist bin of an even ``n`` is split evenly between ±f_N so the interpolant
    of a real sequence stays real (trigonometric interpolation).
    """
    f = _centred(n, 1.0 / (n * dx))
    mat = np.exp(2j * np.pi * np.outer(x_out, f)) / n
    if n % 2 == 0:
        mat[:, 0] = np.cos(2 * np.pi * x_out * f[0]) / n
    return mat
