"""Beam transfer efficiency eta(z): the fraction of the power leaving the projector
aperture that lands on a flat circular sail, by wave optics.

The circularly symmetric path (uniform or truncated-Gaussian illumination of a
circular or annular aperture, any focus) uses the 1-D Hankel quadrature of
:mod:`waveoptics.hankel` (Fresnel approximation, Lommel-kernel encircled power) and
returns an error estimate with every eta. Parkin's closed form is in
:mod:`waveoptics.closed_form`, Slepian's bound in :mod:`waveoptics.prolate`.

Focus options: ``"sail"`` (focused on the sail, residual chirp 0), ``"none"``
(collimated), a distance [m] (fixed focus), or ``"schedule"``: the seed's §3.2
defocus-to-fill schedule, see :func:`focus_schedule`.
"""

from __future__ import annotations

import bisect
import math
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field as dc_field

import numpy as np
from scipy.interpolate import CubicSpline

from ._units import positive, si_array, to_si
from .closed_form import parkin_alpha, parkin_efficiency
from .errors import ParameterError, SamplingError
from .plan import _bytes as plan_bytes
from .hankel import (RadialBeam, encircled_energy_curve, encircled_power, fresnel_intensity,
                     radial_beam, residual_chirp)

__all__ = [
    "METHOD_HANKEL",
    "EfficiencyResult",
    "EfficiencyTable",
    "SailIrradiance",
    "aperture_transmission",
    "focus_schedule",
    "transfer_efficiency",
    "transfer_efficiency_2d",
    "efficiency_table",
    "sail_irradiance",
    "sail_irradiance_from_field",
]

METHOD_HANKEL = "hankel-1d (Fresnel, Filon-Legendre in r^2, Lommel-kernel encircled power)"
METHOD_2D = "2-d (waveoptics.plan: planned propagation of the sampled aperture, area-weighted sail disk)"
_TWO_D_KEYS = ("segment_size", "gap", "obscuration", "piston", "tip", "tilt", "n", "n_out", "memory_budget")
_AIRY_DIAMETER = 2 * 3.8317059702075125 / np.pi  # Airy-disk angular diameter [lambda/D] (2 j_{1,1}/pi)


def aperture_transmission(beam: str = "uniform", truncation=None, inner_fraction: float = 0.0) -> float:
    """Fraction of the laser's power that passes the aperture [dimensionless].

    Gaussian of 1/e^2 radius w = truncation * a through an annulus eps a <= r <= a:
    exp(-2 eps^2/t^2) - exp(-2/t^2) (1 - exp(-2 a^2/w^2) for a full disk). A uniform
    (flat-top) laser filling the outer diameter: 1 - eps^2.

    References
    ----------
    Siegman, *Lasers* (1986), §17.1 (power through a circular aperture).
    """
    eps2 = float(inner_fraction) ** 2
    if beam == "uniform":
        return 1.0 - eps2
    t2 = _check_truncation(truncation) ** 2
    return math.exp(-2 * eps2 / t2) - math.exp(-2 / t2)


def _check_truncation(truncation) -> float:
    if truncation is None or not (math.isfinite(float(truncation)) and float(truncation) > 0):
        raise ParameterError(f"truncation (w/a) must be > 0 for a Gaussian beam (e.g. 0.89), "
                             f"got {truncation!r}")
    return float(truncation)


def focus_schedule(z, *, wavelength, sail_diameter, aperture_diameter, fill: float = 0.9) -> float:
    """Residual chirp beta(z) [rad] of the seed's defocus-to-fill schedule (seed §3.2).

    The beam is focused behind the sail so that its geometric rim ray lands at radius
    rho_g = fill * rho_s * (1 - 1/x^2)^3 on the sail, x = (D_s/z)/(2.44 lambda/D_b)
    being the sail's angular diameter over the Airy-disk diameter. When the sail no
    longer resolves the diffraction limit (x <= 1) the focus term is zero (focused on
    the sail). The seed gives no formula; the ramp (1 - 1/x^2)^3 is our choice: it is
    C^2 at x = 1 (so eta(z) stays smooth enough to tabulate in log z) and within 1 %
    of the geometric fill for x > 4.2. In terms of the rim phase,
    beta = k a rho_g / (2 z) = (V/2) fill (1 - 1/x^2)^3 with V = k a rho_s / z.
    Limits: beta -> fill V/2 for x -> inf (geometric fill), beta = 0 for x <= 1.

    Parameters
    ----------
    z : float or Quantity
        Distance [m].
    wavelength, sail_diameter, aperture_diameter : float or Quantity
        [m].
    fill : float
        Fraction of the sail radius the geometric beam fills (0 < fill <= 1).

    References
    ----------
    Seed paper §3.2 ("initially somewhat defocused to fill the sail, with the focus
    term reduced to zero as the angular subtense of the nanocraft shrinks below the
    diffraction limit"); Born & Wolf §8.5.2 (Airy disk 2.44 lambda/D).
    """
    z = positive(z, "m", "z")
    lam = positive(wavelength, "m", "wavelength")
    ds = positive(sail_diameter, "m", "sail_diameter")
    db = positive(aperture_diameter, "m", "aperture_diameter")
    if not 0 < fill <= 1:
        raise ParameterError(f"fill must be in (0, 1], got {fill!r}")
    x = (ds / z) / (_AIRY_DIAMETER * lam / db)
    v = 2 * np.pi / lam * (db / 2) * (ds / 2) / z
    return 0.5 * v * fill * max(0.0, 1.0 - 1.0 / (x * x)) ** 3


@dataclass(frozen=True)
class EfficiencyResult:
    """eta at one distance.

    Attributes
    ----------
    z : float
        Distance [m].
    alpha : float
        Parkin's alpha at z (seed eq. 2) [dimensionless].
    eta : float
        Power on the sail / power leaving the aperture [dimensionless].
    eta_error : float
        Quadrature error estimate (N vs 2N nodes) [dimensionless].
    eta_closed_form : float
        Parkin's closed form as printed (seed eqs. 1-6) [dimensionless].
    aperture_transmission : float
        Fraction of laser power passing the aperture [dimensionless].
    spillover : float
        1 - eta [dimensionless].
    residual_chirp : float
        Quadratic phase at the rim relative to focus on the sail [rad].
    method : str
        Numerical path.
    n_nodes : int
        Quadrature nodes used.
    """

    z: float
    alpha: float
    eta: float
    eta_error: float
    eta_closed_form: float
    aperture_transmission: float
    spillover: float
    residual_chirp: float
    method: str
    n_nodes: int
    plan: dict | None = None

    def as_dict(self) -> dict:
        """JSON-ready record (keys as in the CLI output)."""
        return {"distance_m": self.z, "alpha": self.alpha, "eta_closed_form": self.eta_closed_form,
                "eta": self.eta, "eta_error": self.eta_error,
                "aperture_transmission": self.aperture_transmission, "spillover": self.spillover,
                "residual_chirp_rad": self.residual_chirp, "method": self.method,
                "n_nodes": self.n_nodes, "plan": self.plan}


@dataclass(frozen=True)
class _Setup:
    wavelength: float
    sail_diameter: float
    aperture_diameter: float
    beam: str
    truncation: float | None
    focus: object  # "sail", "none", "schedule" or a distance [m]
    inner_diameter: float
    fill: float
    aperture: str = "circular"
    method: str = "hankel"
    two_d: tuple = ()  # sorted (key, value) options of the 2-D path

    def radial(self, z: float) -> RadialBeam:
        """The RadialBeam for distance z (the focus may depend on z)."""
        trunc = self.truncation if self.beam == "gaussian" else None
        focus, defocus = None, 0.0
        if self.focus == "sail":
            focus = z
        elif self.focus == "schedule":
            focus = z
            defocus = focus_schedule(z, wavelength=self.wavelength, sail_diameter=self.sail_diameter,
                                     aperture_diameter=self.aperture_diameter, fill=self.fill) / (2 * np.pi)
        elif self.focus != "none":
            focus = float(self.focus)
        return radial_beam(self.wavelength, self.aperture_diameter, truncation=trunc,
                           inner_diameter=self.inner_diameter, focus=focus, defocus_waves=defocus)

    def parameters(self) -> dict:
        out = {"wavelength_m": self.wavelength, "sail_diameter_m": self.sail_diameter,
               "aperture_diameter_m": self.aperture_diameter, "beam": self.beam,
               "truncation": self.truncation, "focus": self.focus, "aperture": self.aperture,
               "inner_diameter_m": self.inner_diameter, "fill": self.fill, "method": self.method}
        out.update({k: v for k, v in self.two_d if k not in ("piston", "tip", "tilt")})
        out.update({k: "per-segment array" for k, v in self.two_d if k in ("piston", "tip", "tilt")})
        return out

    def residual_chirp(self, z: float) -> float:
        """Rim quadratic phase relative to focus on the sail [rad] (as RadialBeam)."""
        return residual_chirp(self.radial(z), z)


def _parse_focus(focus):
    """"sail", "none" (also None), "schedule", or a focus distance [m]."""
    if focus is None:
        return "none"
    if isinstance(focus, str) and focus in ("sail", "none", "schedule"):
        return focus
    return positive(focus, "m", "focus")


def _parse_method(aperture: str, method: str, two_d: dict) -> str:
    if method not in ("auto", "hankel", "2d"):
        raise ParameterError(f"method must be 'auto', 'hankel' or '2d', got {method!r}")
    if aperture != "hexagonal":
        return "hankel" if method == "auto" else method
    if "segment_size" not in two_d:
        raise ParameterError("aperture='hexagonal' needs segment_size (flat-to-flat, e.g. 100.0 [m])")
    if method == "hankel":
        raise ParameterError("method='hankel' needs a circularly symmetric aperture, not 'hexagonal'")
    return "2d"


def _setup(wavelength, sail_diameter, aperture_diameter, beam, truncation, focus, aperture,
           aperture_kw) -> _Setup:
    """Validate every public input once; ``aperture_kw`` is consumed (a private copy)."""
    if aperture not in ("circular", "annular", "hexagonal"):
        raise ParameterError(f"aperture must be 'circular', 'annular' or 'hexagonal', got {aperture!r}")
    if beam not in ("uniform", "gaussian"):
        raise ParameterError(f"beam must be 'uniform' or 'gaussian', got {beam!r}")
    trunc = _check_truncation(truncation) if beam == "gaussian" else None
    if aperture == "annular" and "inner_diameter" not in aperture_kw:
        raise ParameterError("aperture='annular' needs inner_diameter (e.g. 1000.0 [m])")
    inner = to_si(aperture_kw.pop("inner_diameter"), "m", "inner_diameter") if aperture == "annular" else 0.0
    fill = float(aperture_kw.pop("fill", 0.9))
    method = aperture_kw.pop("method", "auto")
    two_d = {k: aperture_kw.pop(k) for k in _TWO_D_KEYS if k in aperture_kw}
    method = _parse_method(aperture, method, two_d)
    if aperture_kw:
        raise ParameterError(f"unknown aperture options {sorted(aperture_kw)} for aperture={aperture!r}")
    return _Setup(positive(wavelength, "m", "wavelength"), positive(sail_diameter, "m", "sail_diameter"),
                  positive(aperture_diameter, "m", "aperture_diameter"), beam, trunc, _parse_focus(focus),
                  inner, fill, aperture, method, tuple(sorted(two_d.items())))


def _evaluate(setup: _Setup, z: float, sources: tuple | None = None) -> EfficiencyResult:
    if setup.method == "2d":
        return _evaluate_2d(setup, z, sources)[0]
    rb = setup.radial(z)
    res = encircled_power(rb, z, setup.sail_diameter / 2)
    alpha = float(parkin_alpha(z, setup.wavelength, setup.sail_diameter, setup.aperture_diameter))
    closed = float(parkin_efficiency(z, setup.wavelength, setup.sail_diameter, setup.aperture_diameter))
    trans = aperture_transmission(setup.beam, setup.truncation, rb.inner_fraction)
    return EfficiencyResult(z, alpha, res.fraction, res.error, closed, trans, 1.0 - res.fraction,
                            residual_chirp(rb, z), METHOD_HANKEL, res.n_nodes)


def transfer_efficiency(z, *, wavelength, sail_diameter, aperture_diameter, beam="uniform",
                        truncation=None, focus="sail", aperture="circular", **aperture_kw) -> EfficiencyResult:
    """Numerical beam transfer efficiency at one distance.

    Parameters
    ----------
    z : float or Quantity
        Projector-to-sail distance [m].
    wavelength : float or Quantity
        Drive wavelength [m].
    sail_diameter : float or Quantity
        Flat circular sail diameter D_s [m].
    aperture_diameter : float or Quantity
        Projector (outer) diameter D_b [m].
    beam : {"uniform", "gaussian"}
        Illumination of the aperture.
    truncation : float
        Gaussian 1/e^2 radius over aperture radius, w/a (beam="gaussian").
    focus : "sail", "none", "schedule" or distance
        Focus setting (module docstring).
    aperture : {"circular", "annular", "hexagonal"}
        Aperture shape; "annular" needs ``inner_diameter`` [m]; "hexagonal" needs
        ``segment_size`` [m] and takes ``gap``, ``obscuration``, ``piston``, ``tip``,
        ``tilt``, ``n``, ``n_out`` (see :func:`transfer_efficiency_2d`).
    **aperture_kw
        Also ``fill`` (the schedule's fill fraction, default 0.9) and ``method``:
        "auto" (1-D Hankel for circular/annular, 2-D engine for hexagonal), "hankel"
        or "2d".

    Returns
    -------
    EfficiencyResult

    References
    ----------
    Born & Wolf §8.5.2 (encircled energy); Goodman, *Introduction to Fourier Optics*,
    eq. (4-17); seed paper eqs. (1)-(6) for the closed form reported alongside.
    """
    setup = _setup(wavelength, sail_diameter, aperture_diameter, beam, truncation, focus,
                   aperture, dict(aperture_kw))
    return _evaluate(setup, positive(z, "m", "z"))


# ------------------------------------------------------------------ 2-D path
def _transmission_2d(setup: _Setup, grid):
    """Area-weighted aperture map (glass coverage) and complex transmission on ``grid``
    (per-segment errors summed by coverage in shared pixels:
    :meth:`SegmentedAperture.complex_transmission`)."""
    from .apertures import annular, circular, hexagonal_segmented

    opts, db = dict(setup.two_d), setup.aperture_diameter
    if setup.aperture == "annular":
        t = annular(grid, db, setup.inner_diameter)
        return t, t
    if setup.aperture == "circular":
        t = circular(grid, db)
        return t, t
    seg = hexagonal_segmented(grid, diameter=db, segment_size=opts["segment_size"],
                              gap=opts.get("gap", 0.0), obscuration=opts.get("obscuration", 0.0))
    if not any(k in opts for k in ("piston", "tip", "tilt")):
        return seg.transmission, seg.transmission
    return seg.transmission, seg.complex_transmission(setup.wavelength, opts.get("piston"), opts.get("tip"),
                                                      opts.get("tilt"))


@dataclass(frozen=True, eq=False)
class _Source2D:
    """Sampled aperture field without focus (1 W nominal after the aperture) and the
    aperture transmission; independent of z, so a table builds it once."""

    data: np.ndarray
    grid: object
    transmission: float


def _require_resolved_2d(setup: _Setup, grid) -> None:
    """The aperture, its segments and a Gaussian beam must be resolved at n and n/2."""
    from .apertures import require_resolved

    require_resolved(grid, setup.aperture_diameter, "aperture_diameter", "aperture")
    if setup.aperture == "hexagonal":
        require_resolved(grid, dict(setup.two_d)["segment_size"], "segment_size", "segment")
    if setup.beam == "gaussian":
        require_resolved(grid, setup.truncation * setup.aperture_diameter / 2, "truncation", "Gaussian beam",
                         min_pixels=2, symbol="w")


def _source_2d(setup: _Setup, n: int) -> _Source2D:
    """The z-independent part of the 2-D source on an n x n grid (complex64)."""
    a = setup.aperture_diameter / 2
    grid = _grid_2d(setup, n)
    _require_resolved_2d(setup, grid)
    trans, t_complex = _transmission_2d(setup, grid)
    if setup.beam == "gaussian":
        w = setup.truncation * a
        amp, laser = np.exp(-grid.r2() / w**2), np.pi * w * w / 2
    else:
        amp, laser = 1.0, np.pi * a * a
    nominal = float(np.sum(amp**2 * trans)) * grid.dx**2  # exact-coverage power (sources notes)
    data = (amp * t_complex / math.sqrt(nominal)).astype(np.complex64)
    return _Source2D(data, grid, nominal / laser)


def _focus_2d(setup: _Setup, z: float) -> tuple:
    """(reference curvature [1/m], residual chirp beta [rad]) of the source at distance z."""
    a = setup.aperture_diameter / 2
    beta = setup.residual_chirp(z)
    return 2 * beta / (2 * np.pi / setup.wavelength * a * a) - 1 / z, beta  # beta = k a^2 (1/z + c)/2


def _focused(setup: _Setup, src: _Source2D, z: float):
    """Field with the focus of distance z (residual chirp beta as the reference sphere)."""
    from .field import Field

    curvature, beta = _focus_2d(setup, z)
    return Field._trusted(src.data, src.grid, setup.wavelength, curvature), beta


def _grid_2d(setup: _Setup, n: int):
    """The n x n source grid: segments reach a + f/√3, and the centred grid holds
    ((n - 1)//2 + 1/2) dx on its short side."""
    from .grid import Grid

    return Grid((n, n), 1.01 * _glass_radius(setup) / ((n - 1) // 2 + 0.5))


def _glass_radius(setup: _Setup) -> float:
    seg = dict(setup.two_d).get("segment_size", 0.0) if setup.aperture == "hexagonal" else 0.0
    return setup.aperture_diameter / 2 + seg / math.sqrt(3)


def _sail_plan(setup: _Setup, grid, z: float, n_out: int):
    """The plan onto the sail window, from the geometry alone (support: the glass radius
    plus the corner of an edge pixel and the one-pixel margin of plan_for_field;
    not band-limited: a hard-edged aperture)."""
    from .plan import plan_propagation

    window = setup.sail_diameter * (1 + 4.0 / n_out)
    d1 = min(2 * (_glass_radius(setup) + (1 + math.sqrt(0.5)) * grid.dx), grid.n * grid.dx * math.sqrt(2))
    return plan_propagation(n=grid.n, dx=grid.dx, z=z, wavelength=setup.wavelength, source_diameter=d1,
                            window=window, window_dx=window / n_out, curvature=_focus_2d(setup, z)[0],
                            dtype="complex64", memory_budget=dict(setup.two_d).get("memory_budget", 4 * 2**30))


def _plans_2d(setup: _Setup, z: float, n: int, n_out: int) -> tuple:
    """Plans of the three propagations of one 2-D eta — (n, n_out), (n/2, n_out), (n,
    n_out/2) — or the refusal restated as the n / n_out that would be accepted."""
    if n < _N_MIN_2D:
        raise _too_coarse(setup, z, n, n_out)
    plans = []
    for m, k in ((n, n_out), (n // 2, n_out), (n, n_out // 2)):
        grid = _grid_2d(setup, m)
        try:
            plans.append(_sail_plan(setup, grid, z, k))
        except SamplingError as e:
            raise _restated(e, setup, grid, z, n, n_out, n // m) from e
    return tuple(plans)


_N_MIN_2D = 64  # measured: at n = 32 (16 px across the aperture at n/2) |Δ| under-bounds the error by 9 %


def _too_coarse(setup: _Setup, z: float, n: int, n_out: int) -> SamplingError:
    """Refusal of n < 64, naming the n (>= 64) that the planner accepts at z."""
    try:
        _plans_2d(setup, z, _N_MIN_2D, n_out)
        need, more = {"n": _N_MIN_2D}, ""
    except SamplingError as e:
        need, more = dict(e.suggestion or {"n": _N_MIN_2D}), f" ({e})"
    hint = ", ".join(f"{k} >= {v}" for k, v in need.items() if k != "memory_budget")
    err = SamplingError(f"2-D eta at z = {z:.6g} m with n = {n}: too coarse for the error estimate, which also "
                        f"samples the aperture at n/2 (at n = 32 it fell 9 % short of the error): use {hint}{more}")
    err.suggestion = need
    return err


def plan_transfer_efficiency_2d(z, *, wavelength, sail_diameter, aperture_diameter, beam="uniform",
                                truncation=None, focus="sail", aperture="circular", **aperture_kw) -> tuple:
    """The three propagation plans of :func:`transfer_efficiency_2d` at ``z`` (source at
    n and n/2 onto n_out samples, source at n onto n_out/2), without building a field.

    Raises the same :class:`SamplingError` as :func:`transfer_efficiency_2d` (its
    ``suggestion`` holds the ``n`` and ``n_out`` that would be accepted).

    Returns
    -------
    tuple of Plan
    """
    setup = _setup(wavelength, sail_diameter, aperture_diameter, beam, truncation, focus,
                   aperture, dict(aperture_kw, method="2d"))
    n, n_out = _sizes_2d(setup)
    return _plans_2d(setup, positive(z, "m", "z"), n, n_out)


def _memory_2d(setup: _Setup, z: float, need: dict) -> int:
    """Largest peak memory [bytes] of the three plans with the sizes in ``need`` (plans
    that are refused for another reason count 0; no restating, no recursion)."""
    from dataclasses import replace

    two_d = {**dict(setup.two_d), **need, "memory_budget": 2**62}
    trial = replace(setup, two_d=tuple(sorted(two_d.items())))
    n, n_out = _sizes_2d(trial)
    memory = 0
    for m, k in ((n, n_out), (n // 2, n_out), (n, n_out // 2)):
        try:
            memory = max(memory, _sail_plan(trial, _grid_2d(trial, m), z, k).memory_bytes)
        except SamplingError:
            pass
    return memory


def _sizes_2d(setup: _Setup) -> tuple:
    n, n_out = int(dict(setup.two_d).get("n", 1024)), int(dict(setup.two_d).get("n_out", 256))
    if n % 4 or n < 4:
        raise ParameterError(f"n must be a positive multiple of 4 (e.g. 1024), got {n}")
    if n_out < 16 or n_out % 4:
        raise ParameterError(f"n_out must be a multiple of 4 and >= 16 (e.g. 256), got {n_out}")
    return n, n_out


def _sail_power_2d(setup: _Setup, field, plan):
    """Power inside the sail disk (area-weighted on the output window) and the field."""
    from .apertures import circular
    from .plan import execute

    out = execute(plan, field).field
    mask = circular(out.grid, setup.sail_diameter)
    return float(np.sum(np.abs(out.data) ** 2 * mask)) * out.grid.dx**2, out


def _restated(e: SamplingError, setup: _Setup, grid, z: float, n: int, n_out: int, factor: int) -> SamplingError:
    """The planner's refusal as the n / n_out of the 2-D path that would be accepted."""
    sug = getattr(e, "suggestion", None)
    what = "" if factor == 1 else f" (the error estimate's second sampling, n/2 = {n // 2})"
    if sug is None:
        err = SamplingError(f"2-D eta at z = {z:.6g} m with n = {n}, n_out = {n_out}{what}: no sampling fits ({e})")
        err.suggestion = None
        return err
    # n/2 must meet what the refused grid needs, so n >= 2 x (the extent / the suggested pitch)
    need = {"n": n}
    if sug["dx"] < grid.dx * (1 - 1e-9):
        need["n"] = max(n, 4 * math.ceil(2 * math.ceil(grid.n * grid.dx / sug["dx"]) / 4))
    if sug.get("window_dx"):  # n_out/2 samples over the window D_s (1 + 4/(n_out/2)) at the suggested pitch
        half = math.ceil(setup.sail_diameter / sug["window_dx"]) + 5
        need["n_out"] = max(n_out, 4 * math.ceil(2 * half / 4))
    now = {"n": n, "n_out": n_out}
    hint = "use " + ", ".join(f"{k} >= {v}" for k, v in need.items() if v != now[k])
    memory = _memory_2d(setup, z, need)
    budget = dict(setup.two_d).get("memory_budget", 4 * 2**30)
    if memory > plan_bytes(budget):
        need["memory_budget"] = memory
        hint += (f" (peak {memory / 2**30:.3g} GiB, over the memory budget: pass memory_budget"
                 + (", or use method='hankel', exact for this circular aperture)" if setup.aperture != "hexagonal"
                    else ")"))
    err = SamplingError(f"2-D eta at z = {z:.6g} m with n = {n}, n_out = {n_out}{what}: {hint} ({e})")
    err.suggestion = need
    return err


def _prepare_2d(setup: _Setup) -> tuple:
    """Sources at n and n/2 (built once per table)."""
    n, _ = _sizes_2d(setup)
    return _source_2d(setup, n), _source_2d(setup, n // 2)


def _evaluate_2d(setup: _Setup, z: float, sources: tuple | None = None):
    """eta by the 2-D engine, Richardson-extrapolated in both samplings.

    Both the aperture's pixel sampling (n) and the area-weighted sail-disk sum on the
    output window (n_out) converge as O(dx²) (sources module notes; midpoint rule with
    exact edge coverage), so eta = eta(n, n_out) + Δ_n/3 + Δ_out/3 with Δ_n = eta(n) −
    eta(n/2) and Δ_out = eta(n_out) − eta(n_out/2). The reported error is |Δ_n| + |Δ_out|:
    it bounds the error of the unextrapolated value for any convergence order p >= 1
    (the error of eta(n) is |Δ|/(2^p − 1)), so it also holds on coarse grids where the
    convergence is not yet at its asymptotic second order. |Δ|/3, the asymptotic
    estimate, was 2.3x too small at n = 32 (1 km aperture, 31 pixels across, at 1e11 m;
    tests/waveoptics/test_trust_property.py).
    """
    n, n_out = _sizes_2d(setup)
    plan, plan_coarse, plan_half = _plans_2d(setup, z, n, n_out)  # refuse before any work
    fine_src, coarse_src = _prepare_2d(setup) if sources is None else sources
    trans = fine_src.transmission
    field, beta = _focused(setup, fine_src, z)
    fine, out = _sail_power_2d(setup, field, plan)
    coarse, out_coarse = _sail_power_2d(setup, _focused(setup, coarse_src, z)[0], plan_coarse)
    half_out, _ = _sail_power_2d(setup, field, plan_half)
    d_n, d_out = fine - coarse, fine - half_out
    irr_err = float(np.max(np.abs(np.abs(out.data) ** 2 - np.abs(out_coarse.data) ** 2)))
    eta = fine + d_n / 3.0 + d_out / 3.0
    err = abs(d_n) + abs(d_out)  # bounds the error for any convergence order >= 1 (see docstring)
    alpha = float(parkin_alpha(z, setup.wavelength, setup.sail_diameter, setup.aperture_diameter))
    closed = float(parkin_efficiency(z, setup.wavelength, setup.sail_diameter, setup.aperture_diameter))
    plan_d = dict(plan.as_dict(), source_n=n, window_n=n_out, eta_unextrapolated=fine,
                  irradiance_error_estimate=irr_err,
                  irradiance_error="max |I(n) - I(n/2)| on the window [W/m^2 per W]: bounds the error of "
                                   "the returned irradiance for any convergence order >= 1",
                  error_estimate="|eta(n) - eta(n/2)| + |eta(n_out) - eta(n_out/2)|: bounds the "
                                 "error of eta(n, n_out) for any convergence order >= 1")
    res = EfficiencyResult(z, alpha, eta, err, closed, trans, 1.0 - eta, beta,
                           METHOD_2D, n * n, plan_d)
    return res, out


def transfer_efficiency_2d(z, *, wavelength, sail_diameter, aperture_diameter, beam="uniform",
                           truncation=None, focus="sail", aperture="circular", return_field=False,
                           **aperture_kw):
    """Beam transfer efficiency by the 2-D engine (any aperture, segment errors).

    The aperture (``circular``, ``annular`` with ``inner_diameter``, ``hexagonal`` with
    ``segment_size``, ``gap``, ``obscuration`` and optional per-segment ``piston`` [m],
    ``tip``/``tilt`` [rad]) is sampled on an ``n`` x ``n`` grid (default 1024) with
    exact pixel coverage, propagated by :func:`waveoptics.plan.execute` on the plan
    from :func:`waveoptics.plan.plan_for_field` onto an ``n_out``-sample window (default
    256) over the sail, and the power in the area-weighted sail disk is divided by the
    nominal power after the aperture. The source is held in complex64 (halves the
    matrix-Fourier-transform cost; rounding ~1e-7 in eta, far below the sampling error).
    Both the aperture sampling and the sail-disk sum converge as O(dx²), so the result
    is Richardson-extrapolated in n (from n/2) and in n_out (from n_out/2), and the error
    estimate |eta(n) − eta(n/2)| + |eta(n_out) − eta(n_out/2)| bounds the error of the
    unextrapolated value for any convergence order >= 1 (the extrapolated one is better
    when convergence is clean). ``plan["irradiance_error_estimate"]`` is the same bound
    for the returned irradiance, max |I(n) − I(n/2)| over the window.

    Returns
    -------
    EfficiencyResult, or (EfficiencyResult, Field) with ``return_field=True``
        The result's ``plan`` holds the propagation plan.

    References
    ----------
    Goodman eq. (4-17); Soummer et al., Opt. Express 15, 15935 (2007) (MFT);
    Schmidt, *Numerical Simulation of Optical Wave Propagation* (2010), ch. 6-7.
    """
    setup = _setup(wavelength, sail_diameter, aperture_diameter, beam, truncation, focus,
                   aperture, dict(aperture_kw, method="2d"))
    res, out = _evaluate_2d(setup, positive(z, "m", "z"))
    return (res, out) if return_field else res


@dataclass(frozen=True)
class SailIrradiance:
    """Sail-plane irradiance of a circularly symmetric beam.

    Attributes
    ----------
    z : float
        Distance [m].
    radius : numpy.ndarray
        Radii from the beam axis [m].
    irradiance : numpy.ndarray
        |U|^2 at ``radius`` for 1 W leaving the aperture [W/m^2 per W].
    encircled : numpy.ndarray
        Fraction of aperture power inside each radius [dimensionless].
    peak : float
        Largest irradiance on the radius grid [W/m^2 per W].
    centroid : tuple of float
        Irradiance centroid (x, y) [m]; (0, 0) by symmetry on this path.
    """

    z: float
    radius: np.ndarray
    irradiance: np.ndarray
    encircled: np.ndarray
    peak: float
    centroid: tuple = (0.0, 0.0)


def sail_irradiance(z, *, wavelength, sail_diameter, aperture_diameter, beam="uniform",
                    truncation=None, focus="sail", aperture="circular", extent: float = 1.5,
                    n_radii: int = 301, with_encircled: bool = True, **aperture_kw) -> SailIrradiance:
    """Irradiance profile and encircled-energy curve out to ``extent`` sail radii.

    Parameters as :func:`transfer_efficiency`; ``extent`` [sail radii] and ``n_radii``
    set the radius grid; ``with_encircled=False`` skips the encircled-energy curve
    (NaN), which costs one kernel evaluation per radius.

    References
    ----------
    Goodman, *Introduction to Fourier Optics*, eq. (4-17); Born & Wolf §8.5.2.
    """
    setup = _setup(wavelength, sail_diameter, aperture_diameter, beam, truncation, focus,
                   aperture, dict(aperture_kw))
    z = positive(z, "m", "z")
    rb = setup.radial(z)
    radius = np.linspace(0.0, extent * setup.sail_diameter / 2, int(n_radii))
    irr = fresnel_intensity(rb, z, radius)
    enc = (np.concatenate([[0.0], encircled_energy_curve(rb, z, radius[1:])]) if with_encircled
           else np.full(radius.shape, np.nan))
    for a in (radius, irr, enc):
        a.setflags(write=False)
    return SailIrradiance(z, radius, irr, enc, float(irr.max()))


def sail_irradiance_from_field(field, sail_diameter, *, z: float = math.nan, n_radii: int = 64) -> SailIrradiance:
    """Peak, centroid, azimuthally averaged profile and encircled-energy curve of a
    sampled sail-plane Field (e.g. from ``transfer_efficiency_2d(..., return_field=True)``).

    Parameters
    ----------
    field : waveoptics.Field
        Sail-plane field [sqrt(W/m^2)] (per watt leaving the aperture for the 2-D path).
    sail_diameter : float or Quantity
        Sail diameter [m]; radii run to the sail rim.
    z : float, optional
        Distance [m], recorded in the result.
    n_radii : int
        Radii of the profile and of the encircled-energy curve.

    Returns
    -------
    SailIrradiance
        ``encircled`` is the power inside area-weighted disks centred on the axis;
        ``centroid`` is the irradiance-weighted mean (x, y) over the window [m].

    References
    ----------
    Born & Wolf §8.5.2 (encircled energy); pixel-coverage disks from
    :func:`waveoptics.apertures.circular`.
    """
    from .apertures import circular

    ds = positive(sail_diameter, "m", "sail_diameter")
    irr = np.abs(field.data) ** 2
    x, y = field.grid.coords()
    total = float(irr.sum())
    centroid = (float((irr * x).sum() / total), float((irr * y).sum() / total)) if total > 0 else (0.0, 0.0)
    radius = np.linspace(0.0, ds / 2, int(n_radii))
    enc = np.array([0.0] + [float((irr * circular(field.grid, 2 * r)).sum()) * field.grid.dx**2
                            for r in radius[1:]])
    rr = field.grid.radius()
    edges = np.concatenate([[0.0], 0.5 * (radius[1:] + radius[:-1]), [radius[-1]]])
    idx = np.digitize(rr.ravel(), edges) - 1
    ok = (idx >= 0) & (idx < radius.size)
    sums = np.bincount(idx[ok], weights=irr.ravel()[ok], minlength=radius.size)
    counts = np.bincount(idx[ok], minlength=radius.size)
    profile = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    for a in (radius, profile, enc):
        a.setflags(write=False)
    return SailIrradiance(float(z), radius, profile, enc, float(irr.max()), centroid)


@dataclass(frozen=True, eq=False)
class EfficiencyTable:
    """eta(z) on log-spaced nodes with a cubic spline in log z.

    Attributes
    ----------
    z : numpy.ndarray
        Node distances [m] (log-spaced).
    eta : numpy.ndarray
        Numerical eta at the nodes.
    eta_error : numpy.ndarray
        Quadrature error estimate at the nodes.
    aperture_transmission : float
        Fraction of laser power passing the aperture.
    interpolation_error : float
        Largest |spline - direct evaluation| at the interval midpoints (checked).
    method : str
        Numerical path.
    parameters : dict
        Inputs (SI) and the node count.

    Calling the table with a scalar distance [m] returns eta (pure-Python cubic
    evaluation: a few microseconds; raises ValueError outside [z[0], z[-1]]).
    """

    z: np.ndarray
    eta: np.ndarray
    eta_error: np.ndarray
    aperture_transmission: float
    interpolation_error: float
    method: str
    parameters: dict
    _knots: tuple = dc_field(repr=False, default=())
    _coef: tuple = dc_field(repr=False, default=())

    def __call__(self, z: float) -> float:
        if not isinstance(z, float) and np.ndim(z) > 0:
            return np.array([self(float(v)) for v in np.ravel(z)]).reshape(np.shape(z))
        x = math.log(z)
        knots = self._knots
        if not knots[0] - 1e-12 <= x <= knots[-1] + 1e-12:
            raise ValueError(f"z = {z!r} m is outside the table range "
                             f"[{self.z[0]:.6g}, {self.z[-1]:.6g}] m: build the table over a wider range")
        i = min(max(bisect.bisect_right(knots, x) - 1, 0), len(knots) - 2)
        c3, c2, c1, c0 = self._coef[i]
        t = x - knots[i]
        return ((c3 * t + c2) * t + c1) * t + c0


def _spline(z: np.ndarray, eta: np.ndarray) -> CubicSpline:
    return CubicSpline(np.log(z), eta, bc_type="not-a-knot")


def _evaluate_many(evaluate, zs, pool, progress, counter, cache: dict) -> None:
    """Evaluate eta at the distances not yet in ``cache`` (threads), reporting progress."""
    todo = [z for z in zs if z not in cache]
    counter[1] += len(todo)
    for zz, res in zip(todo, pool.map(evaluate, todo)):
        cache[zz] = res
        counter[0] += 1
        if progress is not None:
            progress(counter[0], counter[1])


def _refine(evaluate, nodes, pool, progress, tolerance, max_refinements, max_nodes):
    """Locally refined nodes: split every interval whose midpoint misses the spline by
    >= tolerance, until all midpoints of the final spline pass (or a limit is hit)."""
    cache, counter = {}, [0, 0]
    _evaluate_many(evaluate, nodes, pool, progress, counter, cache)
    for it in range(max_refinements + 1):
        mids = [math.sqrt(a * b) for a, b in zip(nodes[:-1], nodes[1:])]
        _evaluate_many(evaluate, mids, pool, progress, counter, cache)
        spline = _spline(np.array(nodes), np.array([cache[x].eta for x in nodes]))
        errs = np.abs(spline(np.log(mids)) - np.array([cache[m].eta for m in mids]))
        bad = [m for m, e in zip(mids, errs) if e >= tolerance]
        if not bad or it == max_refinements or len(nodes) + len(bad) > max_nodes:
            return nodes, cache, spline, float(errs.max())
        nodes = sorted(nodes + bad)


def efficiency_table(z, *, wavelength, sail_diameter, aperture_diameter, beam="uniform",
                     truncation=None, focus="sail", aperture="circular", progress=None,
                     n_nodes: int = 64, tolerance: float = 5e-7, max_refinements: int = 12,
                     max_nodes: int = 4096, workers: int = 2, **aperture_kw) -> EfficiencyTable:
    """Tabulate eta(z) on log-spaced distances, locally refined until a not-a-knot
    cubic spline in log z is within ``tolerance`` of direct evaluation at the
    midpoint of every interval.

    Parameters
    ----------
    z : array_like of float or Quantity
        Distances [m]; the table spans [min z, max z].
    wavelength, sail_diameter, aperture_diameter, beam, truncation, focus, aperture
        As :func:`transfer_efficiency`.
    progress : callable, optional
        ``progress(done, total)`` after each evaluation (total grows on refinement).
    n_nodes : int
        Initial log-spaced node count (>= 4).
    tolerance : float
        Required max |interpolant - direct| at midpoints [dimensionless]; the default
        5e-7 leaves a factor 2 for points between the checked midpoints (< 1e-6).
    max_refinements : int
        Rounds of splitting failing intervals at their (already evaluated) midpoints.
    max_nodes : int
        Upper limit on the node count.
    workers : int
        Threads evaluating distances concurrently.

    Returns
    -------
    EfficiencyTable

    References
    ----------
    de Boor, *A Practical Guide to Splines* (1978), ch. IV (not-a-knot cubic spline,
    O(h^4) error, which the midpoint check measures rather than assumes).
    """
    setup = _setup(wavelength, sail_diameter, aperture_diameter, beam, truncation, focus,
                   aperture, dict(aperture_kw))
    zz = np.atleast_1d(si_array(z, "m", "z"))
    if zz.size < 2 or not np.all(np.isfinite(zz)) or np.any(zz <= 0) or zz.min() == zz.max():
        raise ParameterError(f"z must hold at least two distinct distances > 0 [m], got {z!r}")
    if n_nodes < 4:
        raise ParameterError(f"n_nodes must be >= 4, got {n_nodes}")
    nodes = [float(x) for x in np.geomspace(zz.min(), zz.max(), int(n_nodes))]
    sources = _prepare_2d(setup) if setup.method == "2d" else None  # z-independent, built once
    evaluate = lambda x: _evaluate(setup, x, sources)  # noqa: E731
    with ThreadPoolExecutor(max_workers=max(1, int(workers))) as pool:
        nodes, cache, spline, err = _refine(evaluate, nodes, pool, progress, tolerance,
                                            max_refinements, max_nodes)
    if err >= tolerance:
        warnings.warn(f"efficiency_table: interpolation error {err:.2e} >= tolerance {tolerance:.1e} "
                      f"with {len(nodes)} nodes; raise max_refinements/max_nodes", stacklevel=2)
    return _table(setup, np.array(nodes), [cache[x] for x in nodes], spline, err)


def _table(setup: _Setup, nodes, results, spline, err) -> EfficiencyTable:
    eta = np.array([r.eta for r in results])
    eta_err = np.array([r.eta_error for r in results])
    for a in (nodes, eta, eta_err):
        a.setflags(write=False)
    coef = tuple(tuple(float(c) for c in spline.c[:, i]) for i in range(nodes.size - 1))
    params = dict(setup.parameters(), n_nodes=int(nodes.size))
    return EfficiencyTable(nodes, eta, eta_err, results[0].aperture_transmission, err,
                           results[0].method, params, tuple(float(x) for x in np.log(nodes)), coef)
