"""Trust at the edges: every 2-D plan the planner accepts is right within its reported
error, and every refusal names a sampling that is accepted.

Random geometries (hypothesis, derandomized so the run is reproducible): aperture
0.5–10 km, uniform or truncated Gaussian, sail 0.5–5 m, distance from the near field
(Fresnel number a²/(λz) = 1e4) to 1e11 m, focus on the sail, collimated, at any
distance or the defocus-to-fill schedule, source grids N = 32–2048. The reference is
the 1-D Hankel path (Goodman eq. 4-17 as a Hankel transform, rounding-level against
Airy and Lommel; tests/waveoptics/test_hankel.py), whose own error is ~1e-12.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from waveoptics import SamplingError
from waveoptics.efficiency import (_setup, plan_transfer_efficiency_2d, transfer_efficiency,
                                   transfer_efficiency_2d)
from waveoptics.hankel import fresnel_intensity

WAVELENGTH = 1.06e-6
N_CHOICES = (32, 64, 128, 256, 512, 1024, 2048)


@st.composite
def geometries(draw):
    d_b = 10 ** draw(st.floats(math.log10(500.0), 4.0))
    a = d_b / 2
    z_near = a * a / (WAVELENGTH * 1e4)
    z = 10 ** draw(st.floats(math.log10(z_near), 11.0))
    kind = draw(st.sampled_from(["sail", "none", "distance", "schedule"]))
    focus = z * 10 ** draw(st.floats(-0.5, 0.5)) if kind == "distance" else kind
    beam = draw(st.sampled_from(["uniform", "gaussian"]))
    return dict(z=z, aperture_diameter=d_b, sail_diameter=draw(st.floats(0.5, 5.0)), focus=focus,
                beam=beam, truncation=draw(st.floats(0.6, 1.5)) if beam == "gaussian" else None,
                n=draw(st.sampled_from(N_CHOICES)))


def _kwargs(g, **extra):
    kw = dict(wavelength=WAVELENGTH, sail_diameter=g["sail_diameter"], aperture_diameter=g["aperture_diameter"],
              beam=g["beam"], truncation=g["truncation"], focus=g["focus"])
    return {**kw, **extra}


def _hankel_irradiance(g, grid):
    """|U|² of the Hankel path at the window pixels inside the sail (1 W after the aperture)."""
    setup = _setup(WAVELENGTH, g["sail_diameter"], g["aperture_diameter"], g["beam"], g["truncation"],
                   g["focus"], "circular", {})
    r = np.sqrt(grid.r2())
    inside = r <= g["sail_diameter"] / 2
    return fresnel_intensity(setup.radial(g["z"]), g["z"], r[inside]), inside


def _check_accepted(g, n, n_out=256):
    res, out = transfer_efficiency_2d(g["z"], n=n, n_out=n_out, return_field=True, **_kwargs(g))
    ref = transfer_efficiency(g["z"], method="hankel", **_kwargs(g))
    assert abs(res.eta - ref.eta) <= res.eta_error + ref.eta_error, (g, res.eta, ref.eta)
    irr_ref, inside = _hankel_irradiance(g, out.grid)
    dev = np.abs(np.abs(out.data[inside]) ** 2 - irr_ref).max()
    assert dev <= res.plan["irradiance_error_estimate"], (g, dev, res.plan["irradiance_error_estimate"])
    return res


@settings(max_examples=24, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(geometries())
def test_every_accepted_2d_plan_is_within_its_error_of_hankel_and_every_refusal_names_an_accepted_n(g):
    try:
        plan_transfer_efficiency_2d(g["z"], n=g["n"], **_kwargs(g))
    except SamplingError as e:
        need = e.suggestion
        assert need is not None and need["n"] >= g["n"], str(e)
        assert f"n >= {need['n']}" in str(e)
        plans = plan_transfer_efficiency_2d(g["z"], **need, **_kwargs(g))  # accepted, or this raises
        assert len(plans) == 3
        if need["n"] <= 1024 and need.get("n_out", 256) <= 1024 and "memory_budget" not in need:
            _check_accepted(g, need["n"], need.get("n_out", 256))
        return
    _check_accepted(g, g["n"])
