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
