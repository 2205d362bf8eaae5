"""One concept per module, old import paths kept: every public name of the split
modules (segments -> segment_geometry/statistics/draws/ao; screens -> screens,
extrusion, shifts) is still importable from its old module, as the same object."""

import importlib

import pytest

import atmosphere
from atmosphere import screens, segments

_HOMES = {
    "segments": ("segment_geometry", "segment_statistics", "segment_draws", "segment_ao"),
    "screens": ("extrusion", "shifts"),
}


@pytest.mark.parametrize("old", sorted(_HOMES))
def test_every_public_name_stays_importable_from_its_old_module(old):
    module = importlib.import_module(f"atmosphere.{old}")
    for name in module.__all__:
        namespace = {}
        exec(f"from atmosphere.{old} import {name}", namespace)
        assert namespace[name] is getattr(module, name), name


def test_each_moved_name_lives_in_exactly_one_module():
    for old, homes in _HOMES.items():
        for home in homes:
            for name in importlib.import_module(f"atmosphere.{home}").__all__:
                assert getattr(importlib.import_module(f"atmosphere.{old}"), name) is getattr(
                    importlib.import_module(f"atmosphere.{home}"), name), (old, home, name)


def test_package_names_are_the_moved_objects():
    from atmosphere import extrusion, shifts

    assert atmosphere.frozen_flow is extrusion.frozen_flow is screens.frozen_flow
    assert atmosphere.fourier_shift is shifts.fourier_shift is screens.fourier_shift
    assert segments.corrected_eta_a is importlib.import_module("atmosphere.segment_ao").corrected_eta_a


def test_unknown_name_of_the_old_module_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_screen"):
        screens.no_such_screen  # noqa: B018
