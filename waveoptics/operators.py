"""Linear operators of the propagation as objects holding their matrices, with an
adjoint (prysm's ``MDFT``, hcipy's forward/backward): built once per geometry, applied
to many fields (Monte Carlo draws, per-segment fields, wave-front sensing), and tested
by the dot-product identity <A x, y> = <x, A^H y>.

:class:`ZoomOperator` is the Fresnel integral onto an arbitrary output window by the
separable matrix Fourier transform (:func:`waveoptics.propagators.zoom_fresnel` is
``ZoomOperator(...)(field)``):

    A x = s · A_y (x ⊙ C) A_xᵀ,    A^H y = conj(C) ⊙ (conj(s) · A_y^H y conj(A_x)),

with C = exp(i k (c + 1/z) r1²/2) the input chirp (c the input's reference curvature),
A_y, A_x the matrices exp(−2πi x2 x1/(λz)) and s = e^{ikz} dx1²/(iλz). The output is
referenced to the sphere 1/z, the adjoint's output to c. The matrices depend on λz and
both grids, so they are shared between operators of the same geometry (the transfer
function cache of :mod:`waveoptics.propagators`), not across distances.

References
----------
Soummer et al., Opt. Express 15, 15935 (2007) (matrix Fourier transform); Goodman,
*Introduction to Fourier Optics*, eq. 4-17; Claerbout, *Basic Earth Imaging* (2010),
§5.1 (the dot-product test of an adjoint).
"""

from __future__ import annotations

import math

import numpy as np

from ._units import positive, to_si
from .errors import ParameterError
from .field import Field
from .grid import Grid

__all__ = ["ZoomOperator"]


class ZoomOperator:
    """Fresnel propagation over ``z`` from ``in_grid`` onto ``out_grid`` (module notes).

    Parameters
    ----------
    in_grid, out_grid : Grid
        Input sampling and output window.
    wavelength : float
        Wavelength [m].
    z : float
        Distance [m], non-zero.
    curvature : float
        Reference curvature of the input fields [1/m] (``Field.curvature``).
    dtype : numpy dtype
        complex64 or complex128, the dtype of the fields it is applied to.
    """

    __slots__ = ("in_grid", "out_grid", "wavelength", "z", "curvature", "dtype", "_ay", "_ax", "_chirp", "_scale")

    def __init__(self, in_grid: Grid, out_grid: Grid, wavelength, z, curvature=0.0, dtype=np.complex128):
        from .propagators import _check_z, _mft_matrix, _plane_phase

        for name, g in (("in_grid", in_grid), ("out_grid", out_grid)):
            if not isinstance(g, Grid):
                raise ParameterError(f"{name} must be a waveoptics.Grid, got {type(g).__name__}")
        lam, zz = positive(wavelength, "m", "wavelength"), _check_z(z)
        c = to_si(curvature, "1/m", "curvature")
        dt = np.dtype(dtype)
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        for key, value in (("in_grid", in_grid), ("out_grid", out_grid), ("wavelength", lam), ("z", zz),
                           ("curvature", c), ("dtype", dt)):
            set_(key, value)
        lz = lam * zz
        set_("_ay", _mft_matrix(out_grid.y, in_grid.y, lz, dt))
        set_("_ax", _mft_matrix(out_grid.x, in_grid.x, lz, dt))
        c_in = c + 1.0 / zz
        chirp = None if c_in == 0 else np.exp(0.5j * (2 * math.pi / lam) * c_in * in_grid.r2())
        if chirp is not None:
            chirp.setflags(write=False)
        set_("_chirp", chirp)
        set_("_scale", _plane_phase(zz, lam) * in_grid.dx**2 / (1j * lz))

    def __setattr__(self, key, value):
        raise AttributeError("ZoomOperator is immutable")

    @property
    def input_chirp(self) -> float:
        """Residual input chirp c + 1/z [1/m] (must be sampled over the field's support)."""
        return self.curvature + 1.0 / self.z

    def apply(self, data: np.ndarray) -> np.ndarray:
        """A x on a bare array sampled on ``in_grid`` (no checks)."""
        src = data if self._chirp is None else data * self._chirp
        out = self._ay @ src.astype(self.dtype, copy=False) @ self._ax.T
        out *= self._scale
        return out

    def apply_adjoint(self, data: np.ndarray) -> np.ndarray:
        """A^H y on a bare array sampled on ``out_grid`` (no checks)."""
        back = self._ay.conj().T @ np.asarray(data).astype(self.dtype, copy=False) @ self._ax.conj()
        back *= np.conj(self._scale)
        return back if self._chirp is None else (back * self._chirp.conj()).astype(self.dtype, copy=False)

    def __call__(self, field: Field) -> Field:
        """The propagated Field on ``out_grid`` (reference curvature 1/z). The input chirp
        must be sampled over the field's support (:class:`SamplingError` otherwise)."""
        from .propagators import _check_chirp

        self._check(field, self.in_grid, self.curvature, "input")
        _check_chirp(field, self.input_chirp, "zoom_fresnel")
        return Field._trusted(self.apply(field.data), self.out_grid, self.wavelength, 1.0 / self.z)

    def adjoint(self, field):
        """A^H applied to a Field on ``out_grid`` (referenced to 1/z), returning a Field on
        ``in_grid`` referenced to ``curvature``; a bare array gives a bare array."""
        if not isinstance(field, Field):
            return self.apply_adjoint(field)
        self._check(field, self.out_grid, 1.0 / self.z, "adjoint input")
        return Field._trusted(self.apply_adjoint(field.data), self.in_grid, self.wavelength, self.curvature)

    def _check(self, field: Field, grid: Grid, curvature: float, what: str) -> None:
        if not isinstance(field, Field):
            raise ParameterError(f"the {what} must be a waveoptics.Field, got {type(field).__name__}")
        same = (field.grid.shape == grid.shape and math.isclose(field.grid.dx, grid.dx, rel_tol=1e-12)
                and math.isclose(field.wavelength, self.wavelength, rel_tol=1e-12)
                and math.isclose(field.curvature, curvature, rel_tol=1e-12, abs_tol=1e-300))
        if not same:
            raise ParameterError(f"ZoomOperator: the {what} ({field.grid}, wavelength {field.wavelength:.6g} m, "
                                 f"curvature {field.curvature:.6g} 1/m) does not match the operator's "
                                 f"({grid}, {self.wavelength:.6g} m, {curvature:.6g} 1/m)")

    def __repr__(self) -> str:
        return (f"ZoomOperator({self.in_grid} -> {self.out_grid}, wavelength={self.wavelength:.6g} m, "
                f"z={self.z:.6g} m, curvature={self.curvature:.6g} 1/m)")
