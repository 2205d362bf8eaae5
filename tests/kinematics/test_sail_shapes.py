"""Sail shapes and mass properties (kinematics.sail): closed forms against the mesh
quadrature, thin-disk moments, and refusal of non-physical input."""

import math
import re

import numpy as np
import pytest

from kinematics.sail import Sail

SHAPES = [Sail("flat", 2.0, 0.999, 0.001, 1e-3),
          Sail("spherical", 2.0, 0.9, 0.05, 1e-3, radius_of_curvature=3.0),
          Sail("spherical", 2.0, 0.9, 0.05, 1e-3, radius_of_curvature=-1.5),
          Sail("conical", 2.0, 1.0, 0.0, 1e-3, cone_half_angle=math.radians(70), cone_apex="toward"),
          Sail("conical", 2.0, 1.0, 0.0, 1e-3, cone_half_angle=math.radians(60), cone_apex="away",
               payload_mass=2e-3, payload_offset=-0.7)]


def _mesh_properties(sail, n=400):
    """Mass properties by the midpoint mesh (independent of the closed forms)."""
    m = sail.mesh(n)
    sigma = sail.mass / m.area.sum()
    x, y, z = m.points.T
    total = sail.mass + sail.payload_mass
    z_cm = (sigma * np.sum(m.area * z) + sail.payload_mass * sail.payload_offset) / total
    i_xx = sigma * np.sum(m.area * (y**2 + (z - z_cm) ** 2)) + sail.payload_mass * (sail.payload_offset - z_cm) ** 2
    i_zz = sigma * np.sum(m.area * (x**2 + y**2))
    return m.area.sum(), z_cm, i_xx, i_zz


@pytest.mark.parametrize("sail", SHAPES, ids=lambda s: f"{s.shape}-{s.radius_of_curvature:.3g}-{s.cone_apex}")
def test_mass_properties_match_mesh_quadrature(sail):
    """Midpoint rule in ρ with n = 400: error O((a/n)² h''), < 1e-5 relative here."""
    mp = sail.mass_properties()
    area, z_cm, i_xx, i_zz = _mesh_properties(sail)
    assert mp.area == pytest.approx(area, rel=1e-5)
    assert mp.z_cm == pytest.approx(z_cm, rel=1e-5, abs=1e-9)
    assert mp.inertia[0] == pytest.approx(i_xx, rel=1e-5)
    assert mp.inertia[2] == pytest.approx(i_zz, rel=1e-5)


def test_flat_disk_moments_are_thin_disk_closed_form():
    """Thin disk: I_xx = m a²/4, I_zz = m a²/2 (Goldstein, Classical Mechanics, §5.3)."""
    mp = Sail("flat", 2.0, 1.0, 0.0, 2e-3).mass_properties()
    assert mp.inertia == pytest.approx((2e-3 / 4, 2e-3 / 4, 2e-3 / 2), rel=1e-15)
    assert mp.area == pytest.approx(math.pi)


def test_sag_sign_conventions():
    """Concave toward the projector (R_c > 0) and an apex away: rim upstream (h < 0)."""
    assert Sail("spherical", 2.0, 1, 0, 1e-3, radius_of_curvature=5.0).sag(1.0) < 0
    assert Sail("spherical", 2.0, 1, 0, 1e-3, radius_of_curvature=-5.0).sag(1.0) > 0
    assert Sail("conical", 2.0, 1, 0, 1e-3, cone_half_angle=1.2, cone_apex="away").sag(1.0) < 0
    assert Sail("conical", 2.0, 1, 0, 1e-3, cone_half_angle=1.2, cone_apex="toward").sag(1.0) > 0
    rc = 5.0  # sag against the direct formula Rc - sqrt(Rc^2 - a^2)
    assert -Sail("spherical", 2.0, 1, 0, 1e-3, radius_of_curvature=rc).sag(1.0) == pytest.approx(
        rc - math.sqrt(rc * rc - 1.0), rel=1e-14)


@pytest.mark.parametrize("kwargs, words", [
    (dict(reflectivity=0.9, absorptivity=0.2), "reflectivity + absorptivity must be <= 1"),
    (dict(mass=-1e-3), "mass must be finite with 0.0 < mass"),
    (dict(mass=math.nan), "mass must be finite"),
    (dict(diameter=0.0), "diameter"),
    (dict(reflectivity=1.2, absorptivity=0.0), "reflectivity"),
    (dict(payload_mass=-1.0), "payload_mass"),
    (dict(emissivity_back=0.0), "emissivity_back"),
])
def test_non_physical_input_is_refused_with_the_parameter_named(kwargs, words):
    base = dict(shape="flat", diameter=2.0, reflectivity=0.9, absorptivity=0.05, mass=1e-3)
    with pytest.raises(ValueError, match=re.escape(words)):
        Sail(**{**base, **kwargs})


def test_shape_parameters_are_checked():
    with pytest.raises(ValueError, match="radius_of_curvature"):
        Sail("spherical", 2.0, 1, 0, 1e-3, radius_of_curvature=0.9)
    with pytest.raises(ValueError, match="cone_half_angle"):
        Sail("conical", 2.0, 1, 0, 1e-3, cone_half_angle=2.0)
    with pytest.raises(ValueError, match="shape"):
        Sail("saddle", 2.0, 1, 0, 1e-3)
