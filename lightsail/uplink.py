"""Atmosphere + wave optics: split-step uplink through a layered Cn² profile, and the
atmospheric factor η_a of a segmented projector from the segment-level model.

Composition lives here (``waveoptics`` and ``atmosphere`` never import each other).

Split-step uplink
    The profile (e.g. :func:`atmosphere.cn2.hv57`, reduced with
    :func:`atmosphere.cn2.equivalent_layers`) becomes thin screens at the slant
    distances z_i = h_i sec ζ. Each layer's Fried parameter is
    r0_i = (0.42337 k² sec ζ cn2_dh_i)^(−3/5) (:func:`atmosphere.cn2.r0_from_cn2`).
    Screens are stored as optical path difference [m] (wavelength independent) drawn
    with :func:`atmosphere.screens.opd_screens` on the grid the planner gives each
    screen plane (``Plan.screen_grids``) and turned into phase 2π OPD/λ for the
    wavelength propagated. The plan (:func:`waveoptics.plan.plan_for_field`) runs
    partial angular-spectrum steps with absorbing boundaries through the screen
    planes; the top of the atmosphere is one more screen plane (zero phase), so the
    field above the atmosphere lies on the split-step grid. A vacuum run of the same
    plan (zero screens) is the reference for the scintillation index and the
    Strehl-like peak ratios.

Segment-level η_a
    For an aperture far larger than r0, :func:`atmosphere.segments.segment_errors`
    draws per-segment piston/tip/tilt (alias-folded lattice statistics) and what a
    per-segment AO leaves; :meth:`waveoptics.apertures.SegmentedAperture.phase` turns
    the residuals into a phase map of the sampled aperture, which is focused on the
    sail (zoom-Fresnel plan). η_a = <η_atm / η_vacuum> × exp(−Δ3 (d/r0)^(5/3)), the
    last factor being the intra-segment residual from theory
    (:func:`atmosphere.segments.intrasegment_strehl`).

References
----------
Schmidt, J. D., *Numerical Simulation of Optical Wave Propagation* (SPIE 2010), ch. 9
(split-step propagation, thin screens, scintillation).
Andrews, L. C. & Phillips, R. L., *Laser Beam Propagation through Random Media*, 2nd ed.
(SPIE 2005), ch. 8-9 (Rytov method, thin phase screen), ch. 12 (uplink).
Troy, M. & Chanan, G., Appl. Opt. 42, 3745 (2003) (segment piston statistics and the
Strehl of a segmented aperture).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field as dc_field

import astropy.units as u
import numpy as np

from lightsail.errors import InputError
from lightsail.units import positive_si, to_si

__all__ = [
    "UplinkLayer",
    "UplinkResult",
    "layer_distances",
    "layer_fried_parameters",
    "uplink_plan",
    "draw_opd_screens",
    "phase_screens_at",
    "propagate_uplink",
    "scintillation_index",
    "thin_screen_scintillation",
    "uplink",
    "piston_strehl_expectation",
    "correlated_piston_expectation",
    "piston_structure_matrix",
    "FocusedSegments",
    "focused_segments",
    "AtmosphericEta",
    "atmospheric_eta_a",
]


# ------------------------------------------------------------------- split-step uplink
@dataclass(frozen=True)
class UplinkLayer:
    """Diagnostics of one turbulent layer of an uplink run.

    Attributes
    ----------
    height : float
        Layer height above the site [m].
    z : float
        Slant distance from the projector, h sec ζ [m].
    cn2_dh : float
        ∫Cn² dh of the layer [m^(1/3)].
    r0 : float
        Fried parameter of this layer alone at the propagated wavelength [m].
    opd_rms : float
        rms optical path difference of the screen [m] (whole screen).
    phase_rms : float
        rms phase of the screen at the propagated wavelength [rad].
    lost_fraction : float
        Fraction of the input power lost (absorbing boundaries) up to this plane.
    marechal : float
        exp(−σ²) of the screen's phase over the vacuum beam core (piston removed):
        the Strehl-like factor this layer alone would impose in the far field.
    """

    height: float
    z: float
    cn2_dh: float
    r0: float
    opd_rms: float
    phase_rms: float
    lost_fraction: float
    marechal: float

    def as_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in self.__dataclass_fields__}


@dataclass(frozen=True, eq=False)
class UplinkResult:
    """Result of :func:`uplink`.

    Attributes
    ----------
    field : waveoptics.Field
        Field at the top of the atmosphere (on the split-step grid).
    propagation, vacuum : waveoptics.Propagation
        The turbulent and the vacuum run of the same plan (energy accounting:
        ``absorbed_fraction``, ``lost_fraction``).
    vacuum_planes : tuple of ndarray
        Vacuum intensity [W/m²] at every screen plane (layers, then the top).
    scintillation_index : float
        σ_I² = <r²>/<r>² − 1 over the core, r = I / I_vacuum.
    core : ndarray of bool
        The core pixels (vacuum intensity >= ``core_level`` × its peak, inside half the
        grid width).
    peak_ratio : float
        Peak intensity over the core / vacuum peak at the top of the atmosphere.
    layers : tuple of UplinkLayer
    opd : tuple of ndarray
        OPD screens [m], one per layer, on ``plan.screen_grids`` (reuse them at another
        wavelength with :func:`propagate_uplink`).
    plan : waveoptics.Plan
    sail_field, sail_vacuum : waveoptics.Field or None
        Field at the sail and its vacuum reference (when ``z_sail`` was given).
    sail_peak_ratio : float
        Peak intensity at the sail / vacuum peak (NaN without ``z_sail``).
    parameters : dict
    """

    field: object
    propagation: object
    vacuum: object
    vacuum_planes: tuple
    scintillation_index: float
    core: np.ndarray
    peak_ratio: float
    layers: tuple
    opd: tuple
    plan: object
    sail_field: object = None
    sail_vacuum: object = None
    sail_peak_ratio: float = math.nan
    parameters: dict = dc_field(default_factory=dict)


def layer_distances(profile, zenith=0.0) -> np.ndarray:
    """Slant distances z_i = h_i sec ζ [m] of the profile's layers.

    References
    ----------
    Plane-parallel atmosphere: Andrews & Phillips (2005) §12.2 (slant path).
    """
    zen = _zen(zenith)
    if not 0.0 <= zen < math.pi / 2:
        raise InputError(f"zenith must be in [0, 90) deg, got {math.degrees(zen):.6g} deg")
    return np.asarray(profile.heights, dtype=float) / math.cos(zen)


def layer_fried_parameters(profile, wavelength, zenith=0.0) -> np.ndarray:
    """Fried parameter of each layer alone, (0.42337 k² sec ζ cn2_dh_i)^(−3/5) [m].

    References
    ----------
    Fried (1966); :func:`atmosphere.cn2.r0_from_cn2`.
    """
    from atmosphere.cn2 import r0_from_cn2

    lam = positive_si(wavelength, u.m, "wavelength")
    return np.array([r0_from_cn2(c, lam, _zen(zenith)) for c in profile.cn2_dh])


def uplink_plan(field, z_layers, top, **plan_kw):
    """Split-step plan from the projector through screens at ``z_layers`` [m] (> 0) to
    ``top`` [m], with the top as the last (zero-phase) screen plane.

    Returns the :class:`waveoptics.Plan`; its screen planes are the layers in order of
    distance, then the top.
    """
    from waveoptics.plan import plan_for_field

    top = positive_si(top, u.m, "top")
    z_layers = np.sort(np.asarray(z_layers, dtype=float))
    if np.any(z_layers <= 0) or np.any(z_layers >= top):
        raise InputError(f"layer distances must lie in (0, top = {top:.6g} m), got {z_layers.tolist()}; "
                         "raise top or drop the layers above it, and put a ground layer (h = 0) at a "
                         "small height such as 1 m")
    return plan_for_field(field, top, screen_z=[*z_layers.tolist(), top], **plan_kw)


def draw_opd_screens(plan, r0s, rng: np.random.Generator, *, wavelength, L0=math.inf,
                     method="sampled", resolve_r0=True) -> tuple:
    """One OPD screen [m] per layer on the plan's screen grids (the last plane, the
    top, gets none).

    Parameters
    ----------
    plan : waveoptics.Plan
        From :func:`uplink_plan`.
    r0s : sequence of float
        Fried parameter of each layer [m] at ``wavelength``.
    rng : numpy.random.Generator
    wavelength : float
        Wavelength [m] at which ``r0s`` hold.
    L0, method, resolve_r0 :
        As in :func:`atmosphere.screens.phase_screens`.

    References
    ----------
    :func:`atmosphere.screens.opd_screens` (randomized low-order "sampled" method).
    """
    from atmosphere.screens import opd_screens

    grids = plan.screen_grids[:-1]
    if len(grids) != len(r0s):
        raise InputError(f"r0s: the plan has {len(grids)} layer planes, got {len(r0s)} Fried parameters")
    return tuple(opd_screens(g.n, g.dx, r0, rng, wavelength=wavelength, L0=L0, method=method,
                             resolve_r0=resolve_r0)[0] for g, r0 in zip(grids, r0s))


def phase_screens_at(opd, wavelength) -> tuple:
    """Phase screens [rad] = 2π OPD / λ at ``wavelength`` [m] (one per OPD screen)."""
    from atmosphere.screens import opd_to_phase

    return tuple(opd_to_phase(o, wavelength) for o in opd)


def propagate_uplink(plan, field, opd):
    """Run the split-step ``plan`` on ``field`` with OPD screens ``opd`` [m] (one per
    layer; a zero-phase screen is added at the top). Returns a waveoptics Propagation."""
    from waveoptics.plan import execute

    top = np.zeros(plan.screen_grids[-1].shape)
    return execute(plan, field, [*phase_screens_at(opd, field.wavelength), top])


def scintillation_index(intensity, core, reference=None) -> float:
    """σ_I² = <r²>/<r>² − 1 over the ``core`` pixels, r = I / I_ref (r = I without a
    reference). Spatial average as an estimate of the ensemble average (homogeneous
    turbulence, core much wider than the Fresnel zone).

    References
    ----------
    Andrews & Phillips (2005) eq. (8.1) (scintillation index).
    """
    i = np.asarray(intensity, dtype=float)[core]
    r = i if reference is None else i / np.asarray(reference, dtype=float)[core]
    return float(np.mean(r * r) / np.mean(r) ** 2 - 1.0)


def thin_screen_scintillation(weights, fx, fy, wavelength, L) -> float:
    """First-order (Rytov) scintillation index of a plane wave a distance L [m] past a
    thin phase screen whose Fourier components have weights W [rad²] at frequencies
    (fx, fy) [1/m]:  σ_I² = 4 Σ W sin²(π λ L f²)  (→ 4 ∫Φ_φ(f) sin²(π λ L f²) d²f).

    Derivation: behind the screen U = exp(iφ) ≈ 1 + iφ; the Fresnel transfer function
    exp(−iπλLf²) turns each component iφ̂ into iφ̂ exp(−iπλLf²), whose real part, the
    log-amplitude χ, has spectrum Φ_φ sin²(πλLf²); σ_I² = 4σ_χ².

    References
    ----------
    Schmidt (2010) §9.4; Andrews & Phillips (2005) §8.3 (thin phase screen); Lee & Harp,
    Proc. IEEE 57, 375 (1969).
    """
    f2 = np.asarray(fx) ** 2 + np.asarray(fy) ** 2
    return float(4.0 * np.sum(np.asarray(weights) * np.sin(math.pi * wavelength * L * f2) ** 2))


def _core(vacuum_intensity, grid, core_level: float) -> np.ndarray:
    inside = grid.r2() <= (0.25 * min(grid.extent)) ** 2
    return inside & (vacuum_intensity >= core_level * vacuum_intensity[inside].max())


def _vacuum_planes(plan, field) -> tuple:
    """Vacuum intensity at every screen plane (the plan run once with zero-phase screens,
    keeping its planes: :func:`waveoptics.plan.execute` ``keep_planes``)."""
    from waveoptics.plan import execute

    flat = [np.zeros(g.shape) for g in plan.screen_grids]
    prop = execute(plan, field, flat, keep_planes=True)
    return tuple(f.intensity for f in prop.screen_planes())


def _layers(profile, zs, r0s, opd, plan, prop, planes, wavelength, core_level) -> tuple:
    """Per-layer diagnostics (see :class:`UplinkLayer`)."""
    screen_steps = [i for i, s in enumerate(plan.steps) if s.screen is not None]
    rows = []
    for j, o in enumerate(opd):
        ph = 2.0 * math.pi * o / wavelength
        core = _core(planes[j], plan.screen_grids[j], core_level)
        rows.append(UplinkLayer(float(profile.heights[j]), float(zs[j]), float(profile.cn2_dh[j]),
                                float(r0s[j]), float(np.std(o)), float(np.std(ph)),
                                float(1.0 - prop.per_step_power[screen_steps[j]] / prop.power_in),
                                math.exp(-float(np.var(ph[core])))))
    return tuple(rows)


def _to_sail(top_field, z_sail, top, window, n_out):
    from waveoptics.plan import execute, plan_for_field

    z = positive_si(z_sail, u.m, "z_sail") - top
    if z <= 0:
        raise InputError(f"z_sail must exceed the top of the atmosphere ({top:.6g} m)")
    kw = {} if window is None else dict(window=window, window_dx=positive_si(window, u.m, "sail_window") / n_out)
    return execute(plan_for_field(top_field, z, **kw), top_field).field


def _zen(zenith) -> float:
    return to_si(zenith, u.rad, "zenith")


def uplink(field, profile, *, rng: np.random.Generator, zenith=0.0, top="20 km", layers=None,
           L0=math.inf, method="sampled", opd=None, z_sail=None, sail_window=None, sail_n=128,
           core_level=0.5, resolve_r0=True, reference=None, **plan_kw) -> UplinkResult:
    """Split-step propagation of ``field`` up through the layers of ``profile``.

    Parameters
    ----------
    field : waveoptics.Field
        Beam at the projector (sub-)aperture; may carry a focus curvature.
    profile : atmosphere.cn2.Profile
        Thin layers sorted by height (reduce continuous profiles with
        :func:`atmosphere.cn2.equivalent_layers` first), all below ``top``.
    rng : numpy.random.Generator
        Source of the screens.
    zenith : float, str or Quantity
        Zenith angle (slant distances h sec ζ, layer r0 with sec ζ).
    top : float, str or Quantity
        Slant distance of the top of the atmosphere [m].
    layers : int, optional
        Reduce ``profile`` first to this many equivalent layers
        (:func:`atmosphere.cn2.equivalent_layers`: r0, θ0, τ0 kept).
    L0 : float
        Outer scale [m] of every layer.
    method : str
        Screen method (:data:`atmosphere.screens.METHODS`).
    opd : tuple of ndarray, optional
        Reuse stored OPD screens [m] (e.g. from a run at another wavelength).
    z_sail : float, str or Quantity, optional
        Propagate on to the sail at this distance [m] (vacuum planner).
    sail_window : float, optional
        Side of the sail-plane window [m]; ``sail_n`` samples across it.
    core_level : float
        Core = vacuum intensity >= core_level × peak (inside half the grid width).
    resolve_r0 : bool
        Refuse screen pixels coarser than r0_i/2.
    reference : UplinkResult, optional
        An earlier result for the same field and geometry: its vacuum run is reused
        (saves half the work over many realisations).
    **plan_kw
        Passed to :func:`waveoptics.plan.plan_for_field`.

    Returns
    -------
    UplinkResult

    References
    ----------
    Schmidt (2010) ch. 9; Andrews & Phillips (2005) ch. 12.
    """
    from atmosphere.cn2 import Profile, equivalent_layers

    if not isinstance(profile, Profile):
        raise TypeError(f"profile must be an atmosphere.cn2.Profile, got {type(profile).__name__}")
    if layers is not None:
        profile = equivalent_layers(profile, layers)
    top_m = positive_si(top, u.m, "top")
    zs = layer_distances(profile, zenith)
    if np.any(np.diff(zs) <= 0):
        raise InputError("profile layers must be sorted by height and distinct (e.g. from equivalent_layers)")
    r0s = layer_fried_parameters(profile, field.wavelength, zenith)
    plan = uplink_plan(field, zs, top_m, **plan_kw)
    if opd is None:
        opd = draw_opd_screens(plan, r0s, rng, wavelength=field.wavelength, L0=L0, method=method,
                               resolve_r0=resolve_r0)
    prop = propagate_uplink(plan, field, opd)
    if reference is None:
        vac = propagate_uplink(plan, field, [np.zeros(g.shape) for g in plan.screen_grids[:-1]])
        planes = _vacuum_planes(plan, field)
    else:
        vac, planes = reference.vacuum, reference.vacuum_planes
    i_vac, i_turb = vac.field.intensity, prop.field.intensity
    core = _core(i_vac, prop.field.grid, core_level)
    out = dict(field=prop.field, propagation=prop, vacuum=vac, vacuum_planes=planes,
               scintillation_index=scintillation_index(i_turb, core, i_vac), core=core,
               peak_ratio=float(i_turb[core].max() / i_vac[core].max()),
               layers=_layers(profile, zs, r0s, opd, plan, prop, planes, field.wavelength, core_level),
               opd=tuple(opd), plan=plan,
               parameters=dict(zenith_rad=_zen(zenith), top_m=top_m, L0_m=float(L0), method=method,
                               wavelength_m=field.wavelength, profile=profile.name, core_level=core_level))
    if z_sail is not None:
        sail = _to_sail(prop.field, z_sail, top_m, sail_window, sail_n)
        sail_vac = _to_sail(vac.field, z_sail, top_m, sail_window, sail_n)
        out.update(sail_field=sail, sail_vacuum=sail_vac,
                   sail_peak_ratio=float(sail.intensity.max() / sail_vac.intensity.max()))
    return UplinkResult(**out)


# ------------------------------------------------------------------- segment-level η_a
def piston_strehl_expectation(variance: float, amplitudes) -> float:
    """Mean on-axis Strehl of a segmented aperture with independent Gaussian segment
    pistons of phase variance σ² [rad²]:

        <S> = e^(−σ²) + (1 − e^(−σ²)) Σ a_j² / (Σ a_j)²,

    a_j = the on-axis field of segment j (∝ its area); equal segments give
    e^(−σ²) + (1 − e^(−σ²))/K. From <e^{i(φ_j − φ_l)}> = e^(−σ²) for j ≠ l, 1 for j = l.

    References
    ----------
    Troy & Chanan, Appl. Opt. 42, 3745 (2003), eq. (10); Roddier & Roddier (coherent
    fraction of a piston-errored array).
    """
    a = np.asarray(amplitudes, dtype=float)
    c = math.exp(-float(variance))
    return float(c + (1.0 - c) * np.sum(a * a) / np.sum(a) ** 2)


@dataclass(frozen=True)
class AtmosphericEta:
    """η_a of a segmented projector from the segment-level atmosphere model.

    Attributes
    ----------
    eta_a : float
        lattice_ratio × intra_strehl.
    eta_a_error : float
        Standard error of eta_a over the draws.
    lattice_ratio, lattice_ratio_error : float
        Mean of η_atm/η_vacuum over the draws and its standard error (the per-segment
        piston/tip/tilt residuals propagated to the sail).
    intra_strehl : float
        exp(−Δ3 (d/r0)^(5/3)) for the residual inside each segment (theory, d the
        equal-area diameter).
    eta_vacuum : float
        Power in the sail / power after the aperture without atmosphere.
    eta_draws : tuple of float
        η_atm of each draw.
    segment_variance : float
        Mean aperture-averaged residual phase variance of the per-segment terms [rad²].
    marechal_ratio : float
        exp(−segment_variance): the coherent-fraction estimate of lattice_ratio.
    n_segments : int
    parameters : dict
        Inputs (SI), the plan table and the seeds' description.
    """

    eta_a: float
    eta_a_error: float
    lattice_ratio: float
    lattice_ratio_error: float
    intra_strehl: float
    eta_vacuum: float
    eta_draws: tuple
    segment_variance: float
    marechal_ratio: float
    n_segments: int
    parameters: dict

    def as_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["eta_draws"] = list(self.eta_draws)
        return d


@dataclass(frozen=True, eq=False)
class FocusedSegments:
    """A sampled hexagonal-segmented aperture focused at the sail, with the zoom-Fresnel
    plan onto the sail window (build with :func:`focused_segments`).

    Attributes
    ----------
    aperture : waveoptics.SegmentedAperture
    plan : waveoptics.Plan
    mask : ndarray
        Area-weighted sail disk on ``plan.output_grid``.
    wavelength, z : float
        Wavelength [m] and sail distance [m].
    """

    aperture: object
    plan: object
    mask: np.ndarray
    wavelength: float
    z: float

    def source(self, piston=None, tip=None, tilt=None, weights=None):
        """Source Field (1 W after the aperture) with per-segment piston OPD [m] and
        tip/tilt [rad]; ``weights`` (K,) scales each segment's amplitude (default 1)."""
        from waveoptics import from_aperture

        phase = self.aperture.phase(self.wavelength, piston, tip, tilt)
        src = from_aperture(self.aperture.grid, self.wavelength, self.aperture, phase=phase, focus=self.z)
        if weights is None:
            return src
        ids = self.aperture.segment_ids
        w = np.where(ids >= 0, np.asarray(weights, dtype=float)[np.maximum(ids, 0)], 0.0)
        return src.replace(data=src.data * w)

    def sail_field(self, piston=None, tip=None, tilt=None, weights=None):
        """Field on the sail window (see :meth:`source`)."""
        from waveoptics.plan import execute

        return execute(self.plan, self.source(piston, tip, tilt, weights)).field

    def efficiency(self, piston=None, tip=None, tilt=None) -> tuple:
        """(η = power in the sail / power after the aperture, on-axis intensity [W/m²])."""
        out = self.sail_field(piston, tip, tilt)
        i = out.intensity
        c = out.grid.shape[0] // 2
        return float(np.sum(i * self.mask)) * out.grid.dx**2, float(i[c, c])

    def segment_fields(self) -> np.ndarray:
        """Sail-plane field of each segment alone, shape (K, n_out, n_out) [√(W/m²)]."""
        K = self.aperture.n_segments
        return np.stack([self.sail_field(weights=np.eye(K)[j]).data for j in range(K)])


def focused_segments(*, aperture_diameter, segment_size, wavelength, z, sail_diameter, gap=0.0,
                     n: int = 512, n_out: int = 128, rings=None) -> FocusedSegments:
    """Segmented aperture (:func:`waveoptics.hexagonal_segmented`) on an ``n``² grid,
    focused at ``z`` [m], planned onto a window of ``n_out`` samples over the sail.

    References
    ----------
    Goodman eq. (4-17); Soummer et al., Opt. Express 15, 15935 (2007) (MFT zoom).
    """
    from waveoptics import from_aperture, hexagonal_segmented
    from waveoptics.apertures import circular
    from waveoptics.plan import plan_for_field
    from waveoptics.projector import glass_radius, sail_window, source_grid

    D, s = positive_si(aperture_diameter, u.m, "aperture_diameter"), positive_si(segment_size, u.m, "segment_size")
    lam, zz = positive_si(wavelength, u.m, "wavelength"), positive_si(z, u.m, "z")
    ds, g = positive_si(sail_diameter, u.m, "sail_diameter"), to_si(gap, u.m, "gap")
    grid = source_grid(glass_radius(D, s), n)  # waveoptics' one focused-projector builder
    seg = hexagonal_segmented(grid, diameter=D, segment_size=s, gap=g, rings=rings)
    window, window_dx = sail_window(ds, n_out)
    plan = plan_for_field(from_aperture(grid, lam, seg, focus=zz), zz, window=window, window_dx=window_dx)
    return FocusedSegments(seg, plan, circular(plan.output_grid, ds), lam, zz)


def correlated_piston_expectation(segment_fields, phase_covariance_decay, mask, dx) -> float:
    """Exact mean power [W] in ``mask`` for jointly Gaussian segment pistons:

        <P> = Σ_jl exp(−D_jl/2) ∫ U_j U_l* mask d²x,

    ``phase_covariance_decay`` = the matrix D_jl = <(φ_j − φ_l)²> [rad²] (for independent
    pistons of variance σ²: 2σ² off the diagonal), ``segment_fields`` (K, ...) the
    sail-plane field of each segment alone. From <e^{i(φ_j − φ_l)}> = e^{−D_jl/2}.

    References
    ----------
    Troy & Chanan (2003) (piston-errored segmented apertures); Gaussian characteristic
    function.
    """
    U = np.asarray(segment_fields).reshape(len(segment_fields), -1)
    G = (U * np.asarray(mask).ravel()) @ U.conj().T * dx**2
    return float(np.real(np.sum(np.exp(-0.5 * np.asarray(phase_covariance_decay)) * G)))


def atmospheric_eta_a(*, aperture_diameter, segment_size, r0, wavelength, z, sail_diameter,
                      rng: np.random.Generator, draws: int = 8, L0=math.inf, gap=0.0,
                      correct=("piston", "tip", "tilt"), piston_noise=0.0, tilt_noise=0.0,
                      n: int = 512, n_out: int = 128, progress=None) -> AtmosphericEta:
    """η_a of a segmented projector focused on the sail, from per-segment residuals.

    Each draw: :func:`atmosphere.segments.segment_errors` (alias-folded lattice
    statistics, AO leaving ``correct``-ed terms at their measurement noise) → residual
    piston/tip/tilt → :meth:`SegmentedAperture.phase` → focused zoom-Fresnel plan onto
    the sail → η_atm. η_a = mean(η_atm/η_vacuum) × exp(−Δ3 (d/r0)^(5/3)).

    Parameters
    ----------
    aperture_diameter, segment_size, gap : float, str or Quantity
        Projector diameter, flat-to-flat segment width and gap [m].
    r0 : float, str or Quantity
        Fried parameter [m] at ``wavelength`` (slant path).
    wavelength, z, sail_diameter : float, str or Quantity
        Wavelength [m], distance to the sail [m], sail diameter [m].
    rng : numpy.random.Generator
    draws : int
        Number of turbulence draws (>= 2 for a standard error).
    L0 : float
        Outer scale [m].
    correct, piston_noise, tilt_noise :
        As in :func:`atmosphere.segments.segment_errors` (noise rms [m] and [rad]).
    n, n_out : int
        Aperture grid side (segments must span a few pixels) and sail-window samples.
    progress : callable(done, total), optional

    Returns
    -------
    AtmosphericEta

    References
    ----------
    Troy & Chanan (2003); Noll (1976) (Δ3); Goodman eq. (4-17) (focused Fresnel).
    """
    from atmosphere.segments import intrasegment_strehl, segment_errors_batch

    if int(draws) != draws or draws < 2:
        raise InputError(f"draws must be an integer >= 2 (for a standard error), got {draws!r}")
    D, s = positive_si(aperture_diameter, u.m, "aperture_diameter"), positive_si(segment_size, u.m, "segment_size")
    lam, zz = positive_si(wavelength, u.m, "wavelength"), positive_si(z, u.m, "z")
    r0_m, ds = positive_si(r0, u.m, "r0"), positive_si(sail_diameter, u.m, "sail_diameter")
    g = to_si(gap, u.m, "gap")
    setup = focused_segments(aperture_diameter=D, segment_size=s, wavelength=lam, z=zz, sail_diameter=ds,
                             gap=g, n=n, n_out=n_out)
    eta_vac, _ = setup.efficiency()
    etas, var = [], []
    batch = segment_errors_batch(setup.aperture.centers, s, r0_m, L0, rng, wavelength=lam, count=int(draws),
                                 correct=correct, piston_noise=piston_noise, tilt_noise=tilt_noise)
    for i, e in enumerate(batch):
        etas.append(setup.efficiency(e.residual_piston, e.residual_tip, e.residual_tilt)[0])
        var.append(e.segment_phase_variance)
        if progress is not None:
            progress(i + 1, int(draws))
    ratio = np.asarray(etas) / eta_vac
    mean, se = float(ratio.mean()), float(ratio.std(ddof=1) / math.sqrt(len(ratio)))
    intra = intrasegment_strehl(s, r0_m, 3)
    params = dict(aperture_diameter_m=D, segment_size_m=s, gap_m=g, r0_m=r0_m, L0_m=float(L0),
                  wavelength_m=lam, z_m=zz, sail_diameter_m=ds, draws=int(draws), correct=list(correct),
                  piston_noise_m=float(piston_noise), tilt_noise_rad=float(tilt_noise), n=int(n),
                  n_out=int(n_out), plan=setup.plan.table())
    return AtmosphericEta(mean * intra, se * intra, mean, se, intra, eta_vac, tuple(etas),
                          float(np.mean(var)), math.exp(-float(np.mean(var))),
                          setup.aperture.n_segments, params)


def piston_structure_matrix(centers, segment_size, r0, L0=math.inf) -> np.ndarray:
    """D_jl = <(φ_j − φ_l)²> [rad²] of the turbulent segment pistons (phase at the
    wavelength of ``r0``) for every pair of ``centers`` (K, 2) [m], from
    :func:`atmosphere.segments.piston_structure_function` evaluated once per distinct
    separation (D is even in the separation vector)."""
    from atmosphere.segments import piston_structure_function

    c = np.asarray(centers, dtype=float)
    d = (c[:, None, :] - c[None, :, :]).reshape(-1, 2)
    flip = (d[:, 0] < -1e-9 * segment_size) | ((np.abs(d[:, 0]) <= 1e-9 * segment_size) & (d[:, 1] < 0))
    d[flip] *= -1.0
    key = np.round(d / (1e-6 * float(segment_size))).astype(np.int64)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    vec = uniq * (1e-6 * float(segment_size))
    nz = np.any(uniq != 0, axis=1)
    vals = np.zeros(len(uniq))
    vals[nz] = piston_structure_function(vec[nz], segment_size, r0, L0)
    return vals[inverse.ravel()].reshape(len(c), len(c))
