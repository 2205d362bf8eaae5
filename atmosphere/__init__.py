"""atmosphere: turbulence spectra, Cn² profiles, phase screens and AO residuals.

Screens are plain arrays (optical path difference [m] or phase [rad]); this package
does not import :mod:`waveoptics` or :mod:`kinematics`.

Modules: :mod:`~atmosphere.spectra` (phase PSDs, structure functions, covariances),
:mod:`~atmosphere.cn2` (profiles, r0, θ0, τ0, Greenwood, Rytov, equivalent layers),
:mod:`~atmosphere.screens` (FFT / subharmonic / sampled screens and their exact expected
structure functions), :mod:`~atmosphere.extrusion` (extruded screens, their exact
expectation, frozen flow), :mod:`~atmosphere.shifts` (Fourier shifts and rotations),
the segment model (:mod:`~atmosphere.segments`, re-exporting
:mod:`~atmosphere.segment_geometry`, :mod:`~atmosphere.segment_statistics`,
:mod:`~atmosphere.segment_draws`, :mod:`~atmosphere.segment_ao`), :mod:`~atmosphere.zernike`,
:mod:`~atmosphere.ao`,
:mod:`~atmosphere.plotting` (figures).
"""

from .cn2 import (Profile, coherence_time, equivalent_layers, fried_parameter, greenwood_frequency,
                  hufnagel_valley, hv57, isoplanatic_angle, layered, r0_from_cn2, rytov_variance)
from .extrusion import extruder, frozen_flow
from .screens import expected_structure_function, opd_screens, phase_screens, screen_model
from .shifts import fourier_shift
from .spectra import (PSD_COEFFICIENT, STRUCTURE_COEFFICIENT, covariance, phase_psd,
                      phase_variance, structure_function)

__all__ = [
    "PSD_COEFFICIENT", "STRUCTURE_COEFFICIENT", "phase_psd", "structure_function", "covariance",
    "phase_variance",
    "Profile", "hufnagel_valley", "hv57", "layered", "r0_from_cn2", "fried_parameter",
    "isoplanatic_angle", "coherence_time", "greenwood_frequency", "rytov_variance", "equivalent_layers",
    "phase_screens", "opd_screens", "screen_model", "expected_structure_function", "extruder",
    "frozen_flow", "fourier_shift",
]
