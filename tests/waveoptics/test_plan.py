"""The planner: method choice from the sampling constraints, errors, split steps."""

import json
import math

import numpy as np
import pytest

from validation.analytic import against_reference_sphere, gaussian_beam, relative_l2
from waveoptics import Field, Grid, ParameterError, SamplingError
from waveoptics.plan import absorbing_boundary, execute, plan_for_field, plan_propagation
from waveoptics.propagators import angular_spectrum

WAVELENGTH = 1.064e-6


def test_launch_geometry_focused_at_sail_uses_the_zoom_transform():
    """4 km aperture focused at 1.9e8 m: the residual chirp vanishes, so the zoom
    transform samples the 2 m sail window at the far-field Nyquist pitch λz/(qD)."""
    plan = plan_propagation(n=512, dx=8.0, z=1.9e8, wavelength=1060e-9, source_diameter=4000.0,
                            window=2.0, curvature=-1 / 1.9e8)
    assert [s.kind for s in plan.steps] == ["zoom-fresnel"]
    assert plan.output_grid.dx <= 1.06e-6 * 1.9e8 / (2 * 4000) * (1 + 1e-12)
    assert plan.output_grid.n * plan.output_grid.dx >= 2.0


def test_collimated_km_beam_whose_rim_waves_the_grid_cannot_carry_is_refused():
    """Unfocused 4 km beam at 1.9e8 m, 8 m pitch: the transfer function is sampled, but the
    waves from the rim that reach the 2 m window travel at (D1 + D2)/(2z) ≈ 1e-5 rad, a
    spatial frequency 9.9 /m far above the grid's 1/(2dx) = 0.0625 /m (Schmidt 2010 §9.1
    constraint 1: dx <= λz/(D1 + D2) = 0.0503 m). Dropping them gave an on-axis
    irradiance of 1.000 I0 instead of |1 − e^{iψ}|² I0 = 3.99 I0; the planner refuses."""
    with pytest.raises(SamplingError, match=r"Schmidt §9.1 constraint 1") as e:
        plan_propagation(n=512, dx=8.0, z=1.9e8, wavelength=1.06e-6, source_diameter=4000.0, window=2.0)
    assert "need dx <= 0.0503" in str(e.value)


def test_no_method_fits_raises_sampling_error_naming_constraints():
    """A flat 4 km source on a 64 m grid: chirp aliases (far) and the window + spread
    need a large FFT (near) — the error must name both and the N / pitch needed."""
    with pytest.raises(SamplingError) as e:
        plan_propagation(n=64, dx=64.0, z=2e10, wavelength=1.06e-6, source_diameter=4000.0,
                         window=1e5, pad_max=1)
    msg = str(e.value)
    assert "angular-spectrum" in msg and "zoom-fresnel" in msg and "need dx <=" in msg and "N_fft >=" in msg


def test_memory_budget_is_enforced():
    with pytest.raises(SamplingError, match="memory"):
        plan_propagation(n=4096, dx=1e-4, z=1.0, wavelength=WAVELENGTH, memory_budget="10 MiB")


@pytest.mark.parametrize("kwargs, name", [
    (dict(wavelength=-1e-6), "wavelength"), (dict(z=0), "z"), (dict(dx="nan m"), "dx"),
    (dict(memory_budget="lots"), "memory_budget"), (dict(n=1), "n"), (dict(window=-2.0), "window"),
])
def test_bad_planner_input_names_the_parameter(kwargs, name):
    base = dict(n=64, dx=1e-3, z=1.0, wavelength=WAVELENGTH)
    with pytest.raises(ParameterError, match=name):
        plan_propagation(**{**base, **kwargs})


def test_plan_prints_as_table_and_serialises_to_json():
    plan = plan_propagation(n=128, dx=1e-3, z=10.0, wavelength=WAVELENGTH, window=0.1, source_bandwidth=60.0)
    text = str(plan)
    assert "method" in text and "constraints:" in text and plan.steps[0].kind in text
    data = json.loads(json.dumps(plan.as_dict()))
    assert data["steps"][0]["kind"] == plan.steps[0].kind and data["output_n"] == plan.output_grid.n


def test_execute_refuses_a_field_that_does_not_match_the_plan():
    plan = plan_propagation(n=64, dx=1e-3, z=1.0, wavelength=WAVELENGTH, source_bandwidth=60.0)
    f = Field(np.ones((64, 64)), Grid(64, 2e-3), WAVELENGTH)
    with pytest.raises(ParameterError, match="does not match the plan"):
        execute(plan, f)


def _beam(n=256, dx=2e-4, w0=3e-3):
    g = Grid(n, dx)
    return Field(gaussian_beam(g, 0.0, WAVELENGTH, w0), g, WAVELENGTH)


def test_split_step_with_zero_screens_equals_vacuum_propagation():
    """Zero phase screens at 3 planes: same field as the vacuum Gaussian beam, with the
    absorbing boundary taking < 1e-9 of a beam that stays far inside it (w <= 3.8 mm on
    a 51 mm grid: the absorber's 1 − exp(−(r/0.47L)^16) reaches 1e-4 at r = 0.27 L ≈ 3.7 w,
    where the irradiance is exp(−27) of the peak)."""
    src = _beam()
    plan = plan_for_field(src, 30.0, window=0.04, screen_z=[5.0, 10.0, 20.0])
    assert sum(s.screen is not None for s in plan.steps) == 3
    screens = [np.zeros(g.shape) for g in plan.screen_grids]
    result = execute(plan, src, screens)
    ref = against_reference_sphere(gaussian_beam(result.field.grid, 30.0, WAVELENGTH, 3e-3), result.field)
    assert relative_l2(result.field.data, ref) < 1e-8
    assert 0 <= result.absorbed_fraction < 1e-9


def test_split_step_partial_steps_respect_delta_z_max():
    """Schmidt 2010 §9.1 constraint 4: every partial step <= N dx² / λ."""
    src = _beam(n=128, dx=1e-4)
    plan = plan_for_field(src, 200.0, window=0.02, screen_z=[100.0, 200.0])
    dz_max = 128 * (1e-4) ** 2 / WAVELENGTH
    partial = [s for s in plan.steps if s.kind == "angular-spectrum"]
    assert len(partial) >= math.ceil(200.0 / dz_max)
    assert all(s.z <= dz_max * (1 + 1e-12) for s in partial)


def test_tilt_screen_steers_the_beam_by_theta_z():
    """A linear phase k θ x at the first plane deflects the centroid by θ (L − z1)
    (geometric optics of a prism; exact for the paraxial Gaussian)."""
    src = _beam()
    plan = plan_for_field(src, 40.0, window=0.05, screen_z=[10.0])
    g = plan.screen_grids[0]
    theta = 2e-5
    screen = np.broadcast_to(2 * np.pi / WAVELENGTH * theta * g.coords()[0], g.shape)
    out = execute(plan, src, [screen]).field
    x_centroid = (out.intensity * out.grid.coords()[0]).sum() / out.intensity.sum()
    assert x_centroid == pytest.approx(theta * 30.0, rel=1e-6)


def test_screens_must_match_the_plan_planes():
    src = _beam(n=64, dx=1e-3)
    plan = plan_for_field(src, 10.0, screen_z=[5.0])
    with pytest.raises(ParameterError, match="screen"):
        execute(plan, src, [])
    with pytest.raises(ParameterError, match="shape"):
        execute(plan, src, [np.zeros((32, 32))])


def test_absorbing_boundary_is_transparent_in_the_centre_and_opaque_at_the_edge():
    """Schmidt 2010 §9.2: exp(−(r/0.47L)^16): 1 − 1e-9 at r = 0.1 L, 0.068 at the edge."""
    g = Grid(128, 1.0)
    sg = absorbing_boundary(g)
    assert sg[64, 64] == pytest.approx(1.0, abs=1e-15)
    assert sg[64, 64 + 13] == pytest.approx(1.0, abs=1e-8)
    assert sg[64, 0] == pytest.approx(math.exp(-((64 / (0.47 * 128)) ** 16)), rel=1e-12)
    assert sg[0, 0] < 1e-10 and sg.max() <= 1.0


def _grating(periods=16, samples=32, wavelength=WAVELENGTH, period=2e-4):
    """Binary amplitude grating, 50 % duty, ``periods`` periods on the grid."""
    n = periods * samples
    g = Grid(n, period / samples)
    t = ((np.arange(n) % samples) < samples // 2).astype(float)
    return Field(np.broadcast_to(t, (n, n)), g, wavelength)


def _modal_reference(field, z):
    """Exact propagation of a periodic field as its sum of diffraction orders
    U = Σ c_m exp(2πi f_m·x) exp(ikz√(1 − λ²|f_m|²)) (Goodman §4.2.3), each order's
    coefficient by a direct (matrix) DFT, not the FFT; evanescent orders dropped."""
    n, dx, lam = field.grid.n, field.grid.dx, field.wavelength
    x = np.arange(n)
    dft = np.exp(-2j * np.pi * np.outer(x, x) / n)
    c = dft @ field.data @ dft.T / n**2
    f = np.fft.fftfreq(n, dx)
    s = (lam * f[:, None]) ** 2 + (lam * f[None, :]) ** 2
    h = np.where(s < 1, np.exp(2j * np.pi / lam * z * np.sqrt(np.maximum(1 - s, 0))), 0)
    return np.conj(dft) @ (c * h) @ np.conj(dft).T


def test_periodic_plan_keeps_every_diffraction_order_of_a_grating_at_its_talbot_distance():
    """16-period binary grating at the Talbot distance 2p²/λ: the plan for a periodic
    field (no band limit, no padding) equals the exact sum of diffraction orders to
    rounding, while the default band-limited angular spectrum, right for an isolated
    source, deletes true orders (max |ΔU| = 0.2, issue 10 item 6)."""
    src = _grating()
    z = 2 * (2e-4) ** 2 / WAVELENGTH
    plan = plan_propagation(n=src.grid.n, dx=src.grid.dx, z=z, wavelength=WAVELENGTH, periodic=True)
    assert [(s.kind, s.band_limit, s.pad) for s in plan.steps] == [("angular-spectrum", False, 1)]
    ref = _modal_reference(src, z)
    out = execute(plan, src).field
    assert np.abs(out.data - ref).max() < 1e-10  # measured 3.6e-11: rounding of the 512-point matrix DFT
    banded = angular_spectrum(src, z)
    assert np.abs(banded.data - ref).max() > 0.1


def test_isolated_source_plans_check_that_the_band_limit_keeps_the_window_frequencies():
    """Matsushima & Shimobaba 2009 eq. 13: the limit 1/(λ√((2z/L)² + 1)) must exceed the
    highest frequency reaching the window; the planner lists the constraint and pads L
    until it holds."""
    plan = plan_propagation(n=256, dx=1e-4, z=5.0, wavelength=WAVELENGTH, source_diameter=5e-3, window=0.02,
                            source_bandwidth=2000.0)
    row = next(c for c in plan.constraints if "band limit" in c["name"])
    pad = next(c for c in plan.constraints if "padding" in c["name"])["value"]
    assert row["satisfied"]
    f_need = min(2000.0, (5e-3 + 0.02) / (2 * WAVELENGTH * 5.0))
    limit = 1 / (WAVELENGTH * math.hypot(2 * 5.0 / (pad * 256 * 1e-4), 1))
    assert row["value"] == pytest.approx(f_need / limit, rel=1e-12) and f_need <= limit
