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


def test_propagate_default_window_holds_a_gaussian_at_ten_rayleigh_ranges(tmp_path, capsys):
    """Without --window the output holds the propagated beam: w(10 z_R) = 10.05 w0 (Siegman
    §17.1), and the window |M| D1 + 2λz f_max keeps all but ~1e-12 of a Gaussian (the old
    default, the source window, lost 0.521)."""
    rc = main(["propagate", "--source", "gaussian", "--w0", "1mm", "--wavelength", "1064nm", "--distance", "29.5m",
               "--n", "256", "--dx", "0.1mm", "--out", str(tmp_path / "g.npz"), "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert rc == 0 and summary["lost_fraction"] < 1e-9 and summary["warnings"] == []
    assert summary["window_m"] > 2 * 3.7 * 10.05e-3  # the 1e-12 contour of w(z)


def test_propagate_reports_a_loss_above_1e_6_and_max_loss_makes_it_an_error(tmp_path):
    """A 2 mm window on a beam of w = 10 mm loses 1 − (1 − e^{−2(1mm)²/w²})... ≈ 0.975 of
    the power: a warning on stderr and in the JSON; with --max-loss 1e-6, exit 2."""
    argv = ["propagate", "--source", "gaussian", "--w0", "1mm", "--wavelength", "1064nm", "--distance", "29.5m",
            "--n", "256", "--dx", "0.1mm", "--window", "2mm", "--out", str(tmp_path / "g.npz")]
    r = subprocess.run([sys.executable, "-m", "lightsail.cli", *argv, "--json"], capture_output=True, text=True,
                       timeout=120)
    summary = json.loads(r.stdout)
    assert r.returncode == 0 and "warning" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert summary["lost_fraction"] > 0.9 and summary["warnings"]
    r = subprocess.run([sys.executable, "-m", "lightsail.cli", *argv, "--max-loss", "1e-6", "--overwrite"],
                       capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2 and "--max-loss" in r.stderr and "Traceback" not in r.stderr


def test_propagate_refuses_an_unresolved_source_naming_the_pitch(tmp_path):
    """w0 = 1 mm on a 1 m grid carried 636,620 W of the requested 1 W; now exit 2 naming dx."""
    r = _run("propagate", "--source", "gaussian", "--w0", "1mm", "--wavelength", "1064nm", "--distance", "1m",
             "--n", "64", "--dx", "1m", "--out", str(tmp_path / "y.npz"))
    assert r.returncode == 2 and "dx <= 0.0005 m" in r.stderr and not (tmp_path / "y.npz").exists()


def test_plan_refuses_the_aliased_far_field_window_and_lists_the_new_constraints(capsys):
    """N = 34 at 127.5 m, 2.03 m window at 1e8 m: the period λz/dx = 0.83 m is smaller than
    the window; refused with the sampling that fits. A 2 cm hard-edged source at 10 m lists
    the alias, rim-wave and band-limit constraints with value and limit."""
    r = _run("plan", "--source-diameter", "4km", "--dx", "127.5m", "--distance", "1e8m", "--wavelength", "1060nm",
             "--window", "2.03m", "--focus", "1e8m")
    assert r.returncode == 2 and "alias-free period" in r.stderr and "suggestion: N = 84" in r.stderr
    rc = main(["plan", "--source-diameter", "2cm", "--dx", "50um", "--distance", "10m", "--wavelength", "1um",
               "--window", "3cm"])
    text = capsys.readouterr().out
    assert rc == 0 and "alias-free period" in text and "Schmidt §9.1 constraint 1" in text and "band limit" in text
