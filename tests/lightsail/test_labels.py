"""Labels say what was run (issue 12 item 6): the launch title (summary, figure, console)
lists every scenario change, η_a with its source, and a non-circular aperture."""

import json

import lightsail
from lightsail.eta import NumericalOptions
from lightsail.launch import launch_title


def test_title_of_the_unchanged_scenario_is_its_name():
    result = lightsail.launch(eta="closed-form", compare=(), dt_out=5.0)
    assert result.summary["title"] == result.scenario.name


def test_title_lists_set_keys_and_the_computed_eta_a():
    ao = lightsail.SegmentAO(segment_size=0.1, zenith=0.5, piston_noise=2e-8)
    result = lightsail.launch(eta="closed-form", compare=(), eta_a="atmosphere", ao=ao, laser_power=1e11,
                              t_end=20.0, dt_out=5.0)
    title, eta_a = result.summary["title"], result.summary["eta_a_source"]["eta_a"]
    assert "laser_power = 100 GW" in title and "t_end = 20 s" in title
    assert f"η_a = {eta_a:.3g} (HV5/7 with AO" in title
    assert result.plot()._suptitle.get_text() == title


def test_title_names_a_hexagonal_aperture():
    opts = NumericalOptions(aperture="hexagonal", aperture_options={"segment_size": 400.0})
    assert launch_title("Seed Table 3", {}, None, opts) == "Seed Table 3; hexagonal aperture, 400 m segments"


def test_cli_summary_and_console_carry_the_title(tmp_path, capsys):
    from lightsail.cli import main

    out = tmp_path / "run"
    assert main(["launch", "--eta", "closed-form", "--t-end", "20s", "--dt-out", "5s", "--set",
                 "laser_power=100GW", "--eta-a", "0.9", "--out", str(out), "--quiet"]) == 0
    title = json.loads((out / "summary.json").read_text())["title"]
    assert "laser_power = 100 GW" in title and "η_a = 0.9 (constant)" in title
    assert capsys.readouterr().out.splitlines()[0] == f"launch: {title}"
