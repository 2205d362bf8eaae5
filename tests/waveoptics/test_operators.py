"""ZoomOperator: the adjoint by the dot-product identity, the forward equal to
zoom_fresnel, its checks; execute(keep_planes=True) against piecewise runs."""

import numpy as np
import pytest

from waveoptics import Field, Grid, ParameterError
from waveoptics.operators import ZoomOperator
from waveoptics.plan import execute, plan_propagation
from waveoptics.propagators import zoom_fresnel
from waveoptics.sources import gaussian

WAVELENGTH = 1.064e-6


def _random(rng, shape, dtype=np.complex128):
    return (rng.standard_normal(shape) + 1j * rng.standard_normal(shape)).astype(dtype)


@pytest.mark.parametrize("curvature", [0.0, -1 / 50.0, 1 / 300.0])
@pytest.mark.parametrize("dtype, tol", [(np.complex128, 1e-13), (np.complex64, 2e-5)])
def test_zoom_operator_adjoint_satisfies_the_dot_product_identity(rng, curvature, dtype, tol):
    """<A x, y> = <x, A^H y> to rounding (Claerbout 2010 §5.1) for random x, y, on a
    non-square output window, with and without an input chirp."""
    op = ZoomOperator(Grid(48, 1e-3), Grid((20, 28), 2e-4), WAVELENGTH, 100.0, curvature, dtype)
    x, y = _random(rng, (48, 48), dtype), _random(rng, (20, 28), dtype)
    lhs = np.vdot(op.apply(x), y)  # vdot conjugates its first argument
    rhs = np.vdot(x, op.apply_adjoint(y))
    assert abs(lhs - rhs) <= tol * np.linalg.norm(op.apply(x)) * np.linalg.norm(y)


def test_zoom_operator_forward_is_zoom_fresnel_bit_for_bit():
    """zoom_fresnel is the operator applied once (same matrices, chirp and scale)."""
    field = gaussian(Grid(64, 2e-4), WAVELENGTH, w0=2e-3, focus=20.0)
    out_grid = Grid(32, 5e-5)
    ref = zoom_fresnel(field, 20.0, out_grid)
    got = ZoomOperator(field.grid, out_grid, WAVELENGTH, 20.0, field.curvature)(field)
    assert np.array_equal(got.data, ref.data)
    assert got.grid == ref.grid and got.curvature == ref.curvature == 1 / 20.0


def test_zoom_operator_adjoint_of_a_field_lands_on_the_input_grid_and_reference():
    field = gaussian(Grid(64, 2e-4), WAVELENGTH, w0=2e-3, focus=20.0)
    op = ZoomOperator(field.grid, Grid(32, 5e-5), WAVELENGTH, 20.0, field.curvature)
    back = op.adjoint(op(field))
    assert back.grid == field.grid and back.curvature == field.curvature and back.wavelength == WAVELENGTH


def test_zoom_operator_refuses_a_field_of_another_sampling():
    op = ZoomOperator(Grid(32, 1e-3), Grid(16, 1e-4), WAVELENGTH, 50.0)
    with pytest.raises(ParameterError, match="does not match"):
        op(Field(np.ones((32, 32)), Grid(32, 2e-3), WAVELENGTH))
    with pytest.raises(ParameterError, match="wavelength"):
        ZoomOperator(Grid(32, 1e-3), Grid(16, 1e-4), "1064 nm", 50.0)


def test_execute_keep_planes_returns_every_step_equal_to_piecewise_runs():
    """keep_planes holds the field after each step; the screen planes equal the plans
    ended at each screen (what lightsail.uplink used to rebuild from the steps)."""
    field = gaussian(Grid(128, 1e-3), WAVELENGTH, w0=8e-3)
    plan = plan_propagation(n=128, dx=1e-3, z=300.0, wavelength=WAVELENGTH, screen_z=[100.0, 300.0],
                            source_bandwidth=2e2)
    flat = [np.zeros(g.shape) for g in plan.screen_grids]
    prop = execute(plan, field, flat, keep_planes=True)
    assert len(prop.planes) == len(plan.steps) and prop.planes[-1] is prop.field
    first = plan_propagation(n=128, dx=1e-3, z=100.0, wavelength=WAVELENGTH, screen_z=[100.0], source_bandwidth=2e2)
    at_100 = execute(first, field, [np.zeros(first.screen_grids[0].shape)]).field
    np.testing.assert_array_equal(prop.screen_planes()[0].data, at_100.data)
    with pytest.raises(ParameterError, match="keep_planes"):
        execute(plan, field, flat).screen_planes()
