"""`lightsail launch --eta-a`: η_a from the scenario, a number, or the atmosphere model."""

import json
import math

import pytest

from lightsail.cli import main


def _summary(tmp_path, capsys, *extra):
    rc = main(["launch", "--eta", "closed-form", "--t-end", "5s", "--quiet", "--json", "--out",
               str(tmp_path / "out"), *extra])
    assert rc == 0
    return json.loads(capsys.readouterr().out)


def test_eta_a_number_scales_the_starting_acceleration(tmp_path, capsys):
    """Seed eq. 7: P_b = η_a η_b P_l, so a0 ∝ η_a at fixed β0 and η_b(r0)."""
    one = _summary(tmp_path, capsys)
    half = _summary(tmp_path, capsys, "--eta-a", "0.5")
    assert half["accel_start_m_s2"] == pytest.approx(0.5 * one["accel_start_m_s2"], rel=1e-12)
    assert half["eta_a_source"] == {"source": "constant", "eta_a": 0.5}
    assert one["eta_a_source"]["source"] == "scenario"


def test_eta_a_atmosphere_uses_hv57_r0_and_the_corrected_segment_model(tmp_path, capsys):
    from atmosphere.cn2 import fried_parameter, hv57
    from atmosphere.segments import corrected_eta_a

    s = _summary(tmp_path, capsys, "--eta-a", "atmosphere", "--segment-size", "20cm", "--zenith", "30deg",
                 "--piston-noise", "30nm")
    rec = s["eta_a_source"]
    r0 = fried_parameter(hv57(), 1060e-9, math.radians(30))
    assert rec["r0_m"] == pytest.approx(r0, rel=1e-12)
    assert rec["eta_a"] == pytest.approx(corrected_eta_a(0.2, r0, wavelength=1060e-9, piston_noise=30e-9), rel=1e-12)
    assert 0 < rec["eta_a"] < 1 and s["scenario"]["eta_a"]["value"] == pytest.approx(rec["eta_a"])


@pytest.mark.parametrize("value", ["1.5", "0", "lots"])
def test_bad_eta_a_is_refused(value, tmp_path, capsys):
    assert main(["launch", "--eta-a", value, "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "--eta-a" in capsys.readouterr().err
