"""Band-limited Fourier shifts and rotations of (periodic) screens: sub-pixel motion
without interpolation, used by frozen flow (:func:`atmosphere.extrusion.frozen_flow`).

References
----------
Bracewell, *The Fourier Transform and Its Applications* (shift theorem).
Larkin, K. G., Oldfield, M. A. & Klemm, H., Opt. Commun. 139, 99 (1997) (three-shear rotation).
"""

import math

import numpy as np

from ._fft import scipy_fft as _fft

__all__ = ["fourier_shift", "fourier_rotate"]


def fourier_shift(screen, shift_x, shift_y=0.0):
    """Shift ``screen`` periodically by (shift_x, shift_y) pixels with Fourier phase ramps.

    Output(x) = screen(x − shift). Integer shifts equal ``np.roll`` (to rounding).
    At the Nyquist frequency of an even axis the ramp is replaced by its real part
    cos(π s) (the only choice that keeps a real array real): it is ±1 for integer
    shifts, and shifts compose exactly (two half shifts = one whole) for arrays
    with no Nyquist content (such as band-limited screens).

    Parameters
    ----------
    screen : ndarray
        Real array, shape (..., ny, nx).
    shift_x, shift_y : float
        Shifts along x (last axis) and y (second last) [pixels].

    References
    ----------
    Bracewell, *The Fourier Transform and Its Applications* (shift theorem).
    """
    a = np.asarray(screen, dtype=float)
    fft = _fft()
    spec = fft.fft2(a, axes=(-2, -1))
    ramp = _ramp(a.shape[-1], shift_x)[None, :] * _ramp(a.shape[-2], shift_y)[:, None]
    return fft.ifft2(spec * ramp, axes=(-2, -1)).real


def _ramp(n: int, s: float) -> np.ndarray:
    """exp(−2πi k s / n) on the FFT frequencies k, cos(π s) at the Nyquist bin."""
    k = np.fft.fftfreq(n) * n
    r = np.exp(-2j * np.pi * k * s / n)
    if n % 2 == 0:
        r[n // 2] = math.cos(math.pi * s)
    return r


def fourier_rotate(screen, angle: float):
    """Rotate ``screen`` (periodically) by ``angle`` [rad] counter-clockwise, band-limited.

    Quarter turns are exact (``np.rot90``); the rest (|θ| <= 45°) is three shears,
    each a row- or column-dependent :func:`fourier_shift` (no interpolation).
    Pad a non-periodic screen before rotating and crop afterwards.

    References
    ----------
    Larkin, K. G., Oldfield, M. A. & Klemm, H., "Fast Fourier method for the accurate
    rotation of sampled images", Opt. Commun. 139, 99 (1997); Unser, M., Thévenaz, P.
    & Yaroslavsky, L., IEEE Trans. Image Process. 4, 1371 (1995).
    """
    a = np.asarray(screen, dtype=float)
    quarter = int(np.round(angle / (math.pi / 2)))
    for _ in range(quarter % 4):
        a = _quarter_turn(a)
    rest = angle - quarter * math.pi / 2
    if rest == 0:
        return np.array(a)
    a = _shear(a, -math.tan(rest / 2), axis=-1)
    a = _shear(a, math.sin(rest), axis=-2)
    return _shear(a, -math.tan(rest / 2), axis=-1)


def _quarter_turn(a: np.ndarray) -> np.ndarray:
    """b(x, y) = a(y, −x) about the pixel (n//2, n//2): a 90° counter-clockwise turn."""
    b = np.swapaxes(a, -1, -2)
    return np.roll(np.flip(b, axis=-1), 1 if b.shape[-1] % 2 == 0 else 0, axis=-1)


def _shear(a: np.ndarray, t: float, axis: int) -> np.ndarray:
    """Shift each line along ``axis`` by t × (its centred index on the other axis) [pixels]."""
    fft = _fft()
    n, m = a.shape[axis], a.shape[-1 if axis == -2 else -2]
    other = np.arange(m) - m // 2
    ramps = np.stack([_ramp(n, t * o) for o in other])  # (m, n)
    if axis == -2:
        ramps = ramps.T
    return fft.ifft(fft.fft(a, axis=axis) * ramps, axis=axis).real

