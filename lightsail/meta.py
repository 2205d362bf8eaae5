"""Provenance recorded in every output: package and library versions, git revision,
FFT backend, machine."""

import os
import platform
import subprocess
from datetime import datetime, timezone
from pathlib import Path

__all__ = ["provenance", "git_revision"]


def git_revision() -> str | None:
    """The checkout's ``git describe --always --dirty``, or None outside a checkout."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty"], cwd=Path(__file__).parent,
                             capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


def provenance() -> dict:
    """Versions, revision, time and machine for the record of a run."""
    import astropy
    import numpy
    import scipy

    import waveoptics

    try:
        import pyfftw
        fftw = pyfftw.__version__
    except ImportError:
        fftw = None
    return {
        "package": "lightsail-optics", "version": waveoptics.__version__, "git_revision": git_revision(),
        "python": platform.python_version(), "numpy": numpy.__version__, "scipy": scipy.__version__,
        "astropy": astropy.__version__, "pyfftw": fftw,
        "machine": platform.machine(), "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(), "created_utc": datetime.now(timezone.utc).isoformat(timespec="seconds"),
    }
