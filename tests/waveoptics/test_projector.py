"""Projector: the description as data gives the same eta as the old keywords; the one
focused-projector builder holds the glass inside its grid."""

import math

import pytest

from waveoptics.efficiency import transfer_efficiency
from waveoptics.projector import Projector, glass_radius, sail_window, source_grid


def test_projector_keywords_reproduce_the_keyword_call():
    p = Projector(4000.0, beam="gaussian", truncation=0.89, aperture="annular", inner_diameter=1000.0)
    kw = dict(wavelength=1.06e-6, sail_diameter=2.0)
    a = transfer_efficiency(4e9, **kw, **p.efficiency_kwargs())
    b = transfer_efficiency(4e9, **kw, aperture_diameter=4000.0, beam="gaussian", truncation=0.89,
                            aperture="annular", inner_diameter=1000.0)
    assert a == b


@pytest.mark.parametrize("n", [64, 65, 1024])
def test_source_grid_holds_the_glass_with_its_margin(n):
    reach = glass_radius(4000.0, 200.0)
    assert reach == pytest.approx(2000.0 + 200.0 / math.sqrt(3), rel=1e-15)
    g = source_grid(reach, n)
    assert min(g.extent) / 2 >= reach * 1.01 * (1 - 1e-12) - g.dx  # centred grid: short side (n-1)//2 + 1/2
    window, window_dx = sail_window(2.0, 256)
    assert window == pytest.approx(2.0 * (1 + 4 / 256)) and window_dx == pytest.approx(window / 256)
