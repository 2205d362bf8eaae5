"""The FFT of the atmosphere package: pyfftw's scipy.fft interface when importable,
else scipy.fft.

A private copy (``waveoptics/_fft.py`` owns the application's backends and wisdom):
the physics packages never import each other (tests/test_architecture.py), and this
package needs only a few plain transforms (Fourier shifts and rotations of screens).
"""

__all__ = ["scipy_fft"]


def scipy_fft():
    """scipy.fft-compatible module: pyfftw's interface if importable, else scipy.fft."""
    try:
        from pyfftw.interfaces import scipy_fft as fft
        return fft
    except ImportError:  # pragma: no cover - pyfftw is a dependency
        import scipy.fft
        return scipy.fft
