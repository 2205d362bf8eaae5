"""The library API (issue 11 item 2): the README's Python example runs as printed, and
``lightsail.launch`` / ``efficiency`` / ``return_light`` return what the commands write."""

import json
import re
from pathlib import Path

import astropy.units as u
import pytest

import lightsail

README = Path(__file__).resolve().parents[2] / "README.md"


def _readme_python_example() -> str:
    text = README.read_text(encoding="utf-8")
    section = text[text.index("## Python API"):]
    match = re.search(r"```python\n(.*?)```", section, re.S)
    assert match, "README's Python API section has no ```python block"
    return match.group(1)


def test_readme_python_example_runs(tmp_path, monkeypatch, capsys):
    """The example, extracted from the README text, runs and writes the launch folder."""
    monkeypatch.chdir(tmp_path)
    exec(compile(_readme_python_example(), str(README), "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("s ") and len(printed) == 3
    summary = json.loads((tmp_path / "launch-py" / "summary.json").read_text())
    assert summary["out_dir"] == "launch-py" and "return_light" in summary
    assert float(printed[2]) == pytest.approx(0.58, abs=0.01)  # README: 1 nm after 0.58 s


@pytest.fixture(scope="module")
def short_launch():
    return lightsail.launch(eta="closed-form", compare=("constant:0.5",), t_end="100 s", dt_out=5.0)


def test_launch_result_is_frozen_with_a_table_with_units(short_launch):
    table = short_launch.trajectory
    assert table["t"].unit == u.s and table["r"].unit == u.m and table["v"].unit == u.m / u.s
    assert table["beta"][-1] == pytest.approx(short_launch.summary["beta_end"])
    assert [r.label for r in short_launch.runs] == ["closed-form", "constant:0.5"]
    with pytest.raises(AttributeError):
        short_launch.summary = {}


def test_launch_write_matches_the_summary_and_plot_returns_a_figure(short_launch, tmp_path):
    from matplotlib.figure import Figure

    paths = short_launch.write(tmp_path / "o")
    assert paths[-1].name == "summary.json" and (tmp_path / "o" / "timeseries_constant-0.5.ecsv").is_file()
    written = json.loads(paths[-1].read_text())
    assert written["beta_end"] == short_launch.summary["beta_end"] and written["out_dir"] == str(tmp_path / "o")
    assert isinstance(short_launch.plot(), Figure)


def test_launch_overrides_and_scenario_forms_agree():
    from lightsail.scenario import default_scenario

    a = lightsail.launch(eta=0.8, compare=(), laser_power="100 GW", t_end="20 s")
    b = lightsail.launch(default_scenario().replace(laser_power=1e11, t_end=20.0), eta="constant:0.8", compare=())
    assert a.summary["beta_end"] == b.summary["beta_end"]


def test_bad_library_input_is_an_input_error():
    with pytest.raises(lightsail.InputError, match="constant"):
        lightsail.launch(eta="constant:2")
    with pytest.raises(lightsail.UnitError, match="--wavelength"):
        lightsail.efficiency(4e9, aperture_diameter="4 km", sail_diameter="2 m", wavelength="12 bananas")


def test_efficiency_accepts_quantities_strings_and_numbers():
    a = lightsail.efficiency(4e9 * u.m, aperture_diameter=4 * u.km, sail_diameter="2 m", wavelength=1.06e-6)
    b = lightsail.efficiency("4e9 m", aperture_diameter=4000.0, sail_diameter=2, wavelength="1060 nm")
    assert a.records[0]["eta"] == b.records[0]["eta"] and "Slepian" in a.table()


def test_return_light_from_a_result_equals_from_its_folder(short_launch, tmp_path):
    opts = dict(n_nodes=3, max_nodes=4, tolerance=0.5, n=48, n_sail=48)
    short_launch.write(tmp_path / "o", plot=False)
    direct = lightsail.return_light(short_launch, **opts)
    folder = lightsail.return_light(tmp_path / "o", **opts)
    assert direct.summary["t_separation_s"] == folder.summary["t_separation_s"]
    assert direct.columns["collected_fraction"] == pytest.approx(folder.columns["collected_fraction"], rel=1e-12)
