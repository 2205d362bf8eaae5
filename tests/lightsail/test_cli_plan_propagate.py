"""`lightsail plan` and `lightsail propagate`: outputs, keys, and one-line errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

from lightsail.cli import main


def _run(*argv):
    return subprocess.run([sys.executable, "-m", "lightsail.cli", *argv], capture_output=True, text=True, timeout=120)


def test_plan_json_names_the_zoom_transform_for_the_launch_geometry(capsys):
    rc = main(["plan", "--source-diameter", "4km", "--dx", "8m", "--distance", "1.9e8m",
               "--wavelength", "1060nm", "--window", "2m", "--focus", "1.9e8m", "--json"])
    assert rc == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["steps"][0]["kind"] == "zoom-fresnel" and plan["output_n"] * plan["output_dx"] >= 2.0


def test_propagate_writes_npz_with_the_documented_keys(tmp_path):
    """Gaussian w0 = 1 cm over 10 m (z/z_R = 0.034): power kept, w grows by √(1+(z/z_R)²)."""
    out, png = tmp_path / "field.npz", tmp_path / "field.png"
    rc = main(["propagate", "--source", "gaussian", "--w0", "1cm", "--wavelength", "1064nm", "--distance", "10m",
               "--n", "256", "--dx", "0.4mm", "--out", str(out), "--plot", str(png)])
    assert rc == 0 and png.stat().st_size > 0
    d = np.load(out)
    for key in ("field", "dx", "wavelength", "z", "plan", "power_lost"):
        assert key in d.files
    assert np.iscomplexobj(d["field"]) and float(d["z"]) == 10.0 and float(d["wavelength"]) == pytest.approx(1.064e-6)
    energy = json.loads(str(d["power_lost"]))
    assert energy["lost_fraction"] < 1e-9
    json.loads(str(d["plan"]))
    dx, field = float(d["dx"]), d["field"]
    n = field.shape[0]
    r2 = ((np.arange(n) - n // 2) * dx) ** 2
    inten = np.abs(field) ** 2
    w = np.sqrt(2 * (inten * (r2[None, :] + r2[:, None])).sum() / inten.sum())
    zr = np.pi * 1e-2**2 / 1.064e-6
    assert w == pytest.approx(1e-2 * np.sqrt(1 + (10 / zr) ** 2), rel=1e-6)


@pytest.mark.parametrize("argv, needle", [
    (["plan", "--source-diameter", "4km", "--dx", "4kg", "--distance", "1e8m", "--wavelength", "1um"], "--dx"),
    (["plan", "--source-diameter", "4km", "--dx", "64m", "--distance", "2e10m", "--wavelength", "1060nm",
      "--window", "100km"], "no propagation method fits"),
    (["plan", "--source-diameter", "4km", "--dx", "4m", "--distance", "1e8m", "--wavelength", "-1um"], "wavelength"),
    (["propagate", "--source", "gaussian", "--wavelength", "1um", "--distance", "1m", "--n", "64", "--dx", "1mm",
      "--out", "x.npz"], "--w0"),
    (["propagate", "--source", "gaussian", "--w0", "1cm", "--wavelength", "1um", "--distance", "1m", "--n", "4096",
      "--dx", "1mm", "--out", "x.npz", "--memory-budget", "1 MiB"], "memory"),
])
def test_bad_input_is_one_line_exit_2(argv, needle, tmp_path):
    r = subprocess.run([sys.executable, "-m", "lightsail.cli", *argv], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [line for line in r.stderr.splitlines() if line.strip() and "Warning" not in line]
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr
