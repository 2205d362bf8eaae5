"""`lightsail wisdom` (issue 16): plans the listed sizes into the wisdom file, so a later
FFTW_WISDOM_ONLY plan of those transforms succeeds."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_wisdom_command_plans_the_sizes_into_the_cache(tmp_path):
    env = dict(os.environ, LIGHTSAIL_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-m", "lightsail", "wisdom", "--sizes", "16", "--dtype", "complex128",
                          "--pad", "1", "2", "--effort", "FFTW_ESTIMATE"], capture_output=True, text=True,
                         cwd=ROOT, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("16x16 complex128") == 2
    assert (tmp_path / "fftw-wisdom.json").is_file()


def test_wisdom_command_refuses_a_size_below_two(tmp_path):
    env = dict(os.environ, LIGHTSAIL_CACHE_DIR=str(tmp_path))
    out = subprocess.run([sys.executable, "-m", "lightsail", "wisdom", "--sizes", "1"], capture_output=True,
                         text=True, cwd=ROOT, env=env, timeout=300)
    assert out.returncode == 2 and "--sizes" in out.stderr


_HAS_PLAN = """
import sys
from waveoptics._fft import FFTWBackend
import numpy as np
be = FFTWBackend()
for n in map(int, sys.argv[1:]):
    a = be._pyfftw.empty_aligned((n, n), dtype="complex128")
    try:
        be._pyfftw.FFTW(a, a, axes=(-2, -1), direction="FFTW_BACKWARD", threads=be.threads,  # the step's inverse
                        flags=("FFTW_MEASURE", "FFTW_DESTROY_INPUT", "FFTW_WISDOM_ONLY"))
        print(n, "stored")
    except RuntimeError:
        print(n, "none")
"""


def test_replan_discards_the_stored_plans_and_keeps_the_listed_sizes(tmp_path):
    """After `--replan --sizes 16`, a size-20 plan planned before is gone from the file and
    size 16 is there (FFTW_WISDOM_ONLY succeeds only for stored plans)."""
    env = dict(os.environ, LIGHTSAIL_CACHE_DIR=str(tmp_path))

    def wisdom(*args):
        out = subprocess.run([sys.executable, "-m", "lightsail", "wisdom", "--dtype", "complex128", "--pad", "1",
                              *args], capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
        assert out.returncode == 0, out.stderr
        return out

    def stored():
        out = subprocess.run([sys.executable, "-c", _HAS_PLAN, "16", "20"], capture_output=True, text=True, cwd=ROOT,
                             env=env, timeout=300)
        assert out.returncode == 0, out.stderr
        return out.stdout.split()

    wisdom("--sizes", "16", "20")
    assert stored() == ["16", "stored", "20", "stored"]
    assert "replanning" in wisdom("--sizes", "16", "--replan").stderr
    assert stored() == ["16", "stored", "20", "none"]
