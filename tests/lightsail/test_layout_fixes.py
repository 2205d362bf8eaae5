"""What the old layout caused, fixed (issue 11 item 6): the α switch in closed form and
only on the closed form, the reach from kinematics.analytic, a 2-D table labelled 2-D,
and return-light reading scenario.toml."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import brentq

import lightsail
from kinematics import integrate_launch
from lightsail.eta import ConstantEta, ParkinEta, TableEta, alpha_switch_distance, numerical_eta, reach_distance
from lightsail.launch import alpha_switch_crossing, run_launch
from lightsail.scenario import default_scenario
from waveoptics.closed_form import PARKIN_ALPHA_SWITCH, parkin_alpha


def test_alpha_switch_distance_inverts_parkin_alpha_in_closed_form():
    """z_s = π D_s D_b / (4 λ α_s²) (seed eqs. 1-2) is where α = α_s, and the root finder agrees."""
    s = default_scenario()
    z = alpha_switch_distance(s)
    geom = (s.wavelength, s.sail_diameter, s.aperture_diameter)
    assert parkin_alpha(z, *geom) == pytest.approx(PARKIN_ALPHA_SWITCH, rel=1e-14)
    root = math.exp(brentq(lambda lz: parkin_alpha(math.exp(lz), *geom) - PARKIN_ALPHA_SWITCH,
                           math.log(1e6), math.log(1e14), xtol=1e-15, rtol=1e-15))
    assert z == pytest.approx(root, rel=1e-12)


def test_reach_distance_is_the_eta_one_launch_in_closed_form():
    """kinematics.analytic (A2, A3) against the ODE the launch used to solve for it."""
    s = default_scenario()
    tr = integrate_launch(s, ConstantEta(1.0), stop_at_vf=False, output_times=[s.t_end])
    assert reach_distance(s) == pytest.approx(float(tr.r[-1]), rel=1e-9)


def test_numerical_eta_table_span_needs_no_ode_solve(monkeypatch):
    import kinematics
    import waveoptics.efficiency as eff

    seen = {}

    def no_solve(*args, **kwargs):
        raise AssertionError("the numerical η must not integrate a launch to find its reach")

    def fake_table(z, **kwargs):
        seen["z"] = z
        return SimpleNamespace(z=np.array(z), eta=np.ones(2), eta_error=np.zeros(2), aperture_transmission=1.0,
                               interpolation_error=0.0, method="m", parameters={})

    monkeypatch.setattr(kinematics, "integrate_launch", no_solve)
    monkeypatch.setattr(eff, "efficiency_table", fake_table)
    s = default_scenario()
    numerical_eta(s)
    assert seen["z"] == [s.r0, 1.05 * reach_distance(s)]


def test_only_the_closed_form_imposes_the_switch_breakpoint():
    """A smooth η gets no solver restart; the switch time is still recorded (located event)
    and equals the restart-located time of the old layout."""
    s = default_scenario()
    z_sw = alpha_switch_distance(s)
    closed = run_launch(s, ParkinEta(s.wavelength, s.sail_diameter, s.aperture_diameter), "closed-form")
    const = run_launch(s, ConstantEta(0.7), "constant:0.7")
    assert [z for z, _ in closed.trajectory.events.breakpoints] == [z_sw]
    assert const.trajectory.events.breakpoints == ()
    old = integrate_launch(s, ConstantEta(0.7), breakpoints=[z_sw])
    assert alpha_switch_crossing(const)[1] == pytest.approx(old.events.breakpoints[0][1], rel=1e-9)
    assert alpha_switch_crossing(closed)[1] == pytest.approx(192.834, abs=1e-3)


def test_two_d_table_is_labelled_two_d():
    """A 2-D η table reports the 2-D method in summary.json and in eta_numerical.ecsv."""
    from waveoptics.efficiency import METHOD_2D, METHOD_HANKEL

    fake = SimpleNamespace(z=np.array([1.0, 2.0]), eta=np.ones(2), eta_error=np.zeros(2), aperture_transmission=1.0,
                           interpolation_error=0.0, method=METHOD_HANKEL, parameters={"method": "2d"})
    eta = TableEta(fake)
    assert eta.describe()["method"] == METHOD_2D and eta.node_table().meta["method"] == METHOD_2D
    fake.parameters = {"method": "hankel"}
    assert eta.describe()["method"] == METHOD_HANKEL


def test_return_light_reads_the_scenario_from_scenario_toml(tmp_path):
    from lightsail.return_light import load_launch

    out = tmp_path / "o"
    lightsail.launch(eta="closed-form", compare=(), t_end="20 s", laser_power="50 GW").write(out, plot=False)
    summary = json.loads((out / "summary.json").read_text())
    summary["scenario"]["laser_power"]["value"] = 1.0  # a stale or edited summary must not matter
    (out / "summary.json").write_text(json.dumps(summary))
    _, _, scenario = load_launch(out)
    assert scenario.laser_power == 5e10
    (out / "scenario.toml").unlink()
    with pytest.raises(lightsail.ConfigError, match="scenario.toml is missing"):
        load_launch(out)
