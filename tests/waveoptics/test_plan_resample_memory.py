"""The planner counts the memory of its resample steps (issue 15 item 3: a plan saying
4.8 MiB used 902 MB): the estimate bounds the measured peak of executing the plan."""

import tracemalloc

import numpy as np

from waveoptics import Grid, sources
from waveoptics.plan import execute, plan_for_field


def _peak_of_execute(plan, field) -> int:
    tracemalloc.start()
    try:
        execute(plan, field)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_plan_memory_bounds_the_measured_peak_of_a_plan_with_a_fine_resample():
    src = sources.gaussian(Grid(128, 1e-4), 1e-6, w0=2e-3)
    plan = plan_for_field(src, 0.5, window=0.02, window_dx=2e-5)
    resample = [s for s in plan.steps if s.kind == "resample"]
    assert resample and resample[0].n_out >= 4 * resample[0].n_in // 2  # output much larger than the input
    peak = _peak_of_execute(plan, src)
    assert peak <= plan.memory_bytes, (peak, plan.memory_bytes)
    # the resample dominates: without it the plan would have said a fraction of the peak
    n_out = resample[0].n_out
    assert plan.memory_bytes >= 16 * 2 * n_out**2
    assert peak >= 0.3 * plan.memory_bytes  # an upper bound, not a wild one


def test_resample_refused_over_a_budget_the_step_alone_would_fit():
    from waveoptics.errors import SamplingError

    src = sources.gaussian(Grid(128, 1e-4), 1e-6, w0=2e-3)
    plan = plan_for_field(src, 0.5, window=0.02, window_dx=2e-5)
    small = int(plan.memory_bytes * 0.5)
    try:
        plan_for_field(src, 0.5, window=0.02, window_dx=2e-5, memory_budget=small)
    except SamplingError as e:
        assert "memory" in str(e)
    else:
        raise AssertionError("a budget below the resample's peak was accepted")
    assert np.isfinite(plan.memory_bytes)
