"""Beam-riding stability: stiffness about equilibrium, linear modes and a verdict, the
axisymmetric stiffness as 1-D radial integrals (the independent reference), closed
forms for a Gaussian beam, and a transverse simulation with seeded pointing jitter.

Coordinates q = (x, y, θx, θy) (:class:`kinematics.radiation.Pose`), generalized
forces Q = (F_x, F_y, τ_x, τ_y). The stiffness is K = −∂Q/∂q (4×4; K_ii > 0 restores).
Radiation forces are not conservative, so K need not be symmetric and the linear
motion M q̈ = −K q (M = diag(m, m, I_xx, I_yy)) can be unstable through complex
eigenvalues (flutter) as well as through a negative one. Velocity-dependent
(Doppler, v_⊥/c) damping is neglected: it is O(v_⊥/c) and, without it, the best a
rigid sail can do is undamped oscillation ("stable" below means bounded in the linear
model, with no restoring of energy).

Axisymmetric reference (derived here, ray optics, first order in q; a sail of slope
s = h'(ρ), c = 1/√(1+s²), d = h − z_cm, beam profile I(ρ) with derivative I',
g = 2R_s c + κ, a_z, R_s, κ as in :mod:`kinematics.radiation`, lever arm about the CM):

    ∂F_x/∂x  = −(π/c₀) ∫ I' g s c ρ dρ
    ∂F_x/∂θy =  (π/c₀) ∫ [−d I' g s c + 2 I g c − 2 R_s I c² s² − I g s² c] ρ dρ
    ∂τ_y/∂x  = −(π/c₀) ∫ [d I' g s c + ρ I' (a_z + g c)] ρ dρ
    ∂τ_y/∂θy =  (π/c₀) ∫ [d(−d I' g s c + 2 I g c − 2 R_s I c² s² − I g s² c) + ρ I g s c
                − ρ d I' (a_z + g c) − ρ I (4 R_s c + κ) s c − ρ I (a_z + g c) s
                − 2 d I (a_z + g c)] ρ dρ

(the terms: the irradiance at the displaced element, the rotated normal, cos Θ in the
specular factor and in dA_p, and the rotated lever arm). The (y, θx) block follows by
symmetry: K_yy = K_xx, K_y,θx = −K_x,θy, K_θx,y = −K_θy,x, K_θxθx = K_θyθy.
Gaussian beam I = (2P/πw²) e^{−2ρ²/w²}, specular (κ = 0), CM-independent lateral terms:

* paraxial spherical cap (s = −ρ/R_c): k_xx = (2RP/(c₀R_c)) [1 − (1 + u) e^{−u}], u = 2a²/w²,
  to relative O(a²/R_c²) (the c³ factor);
* cone (s = ±cot α for the apex toward / away from the projector, exact):
  k_xx = (2πR/c₀) sin²α s [a I(a) − I₀ w √(π/8) erf(√2 a/w)], negative (unstable) for the
  apex toward the projector.

References
----------
Manchester & Loeb, ApJL 837, L20 (2017) (a conical sail on a Gaussian beam is unstable;
a spherical shell can ride it); Srivastava, Chu & Swartzlander, Opt. Lett. 44, 3082
(2019); Goldstein, *Classical Mechanics* §6.2 (small oscillations).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.constants import c as C
from scipy.integrate import quad
from scipy.special import erf

from .radiation import IrradianceMap, Pose, _coefficients, radiation_loads
from .sail import MassProperties, Sail, check_finite

__all__ = ["Modes", "stiffness_matrix", "map_stiffness", "linear_modes", "axisymmetric_stiffness",
           "gaussian_sphere_lateral_stiffness", "gaussian_cone_lateral_stiffness", "ou_process",
           "TransverseRun", "simulate_transverse", "linear_loads"]


def stiffness_matrix(loads, steps) -> np.ndarray:
    """K = −∂Q/∂q at q = 0 by central differences of ``loads(q) -> Q`` (4-vectors).

    Parameters
    ----------
    loads : callable
        Generalized force (F_x, F_y, τ_x, τ_y) at pose q = (x, y, θx, θy).
    steps : sequence of 4 float
        Difference steps (h_x, h_y, h_θx, h_θy) [m, m, rad, rad]; the error is
        O(h² Q''') plus the map's interpolation noise / h.
    """
    steps = np.asarray(steps, dtype=float)
    k = np.empty((4, 4))
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = steps[j]
        k[:, j] = -(np.asarray(loads(dq)) - np.asarray(loads(-dq))) / (2 * steps[j])
    return k


def map_stiffness(sail: Sail, irradiance: IrradianceMap, *, beta: float = 0.0, step: float | None = None,
                  mesh=None) -> np.ndarray:
    """4×4 stiffness of ``sail`` centred in ``irradiance`` (steps: 2 pixels laterally,
    2 pixels over the sail radius in tilt, so each difference spans the bilinear kinks)."""
    from .radiation import default_mesh

    mesh = default_mesh(sail, irradiance) if mesh is None else mesh
    h = 2 * irradiance.dx if step is None else float(step)
    fn = lambda q: radiation_loads(sail, irradiance, Pose(*q), beta=beta, mesh=mesh).generalized()  # noqa: E731
    return stiffness_matrix(fn, (h, h, h / sail.radius, h / sail.radius))


@dataclass(frozen=True)
class Modes:
    """Linear rigid-body modes about equilibrium.

    Attributes
    ----------
    eigenvalues : numpy.ndarray of complex
        Eigenvalues s of the first-order system d/dt (q, q̇) [1/s].
    verdict : str
        ``"unstable"`` (some Re s > 0), ``"marginal"`` (some |s| ≈ 0: a neutral
        direction) or ``"stable"`` (all oscillatory, bounded).
    growth_time : float or None
        1 / max Re s [s] when unstable.
    """

    eigenvalues: np.ndarray
    verdict: str
    growth_time: float | None


def linear_modes(stiffness, mass: MassProperties, rtol: float = 1e-6) -> Modes:
    """Eigenvalues of M q̈ = −K q and the verdict (module notes).

    ``rtol``: |s| or Re s below rtol × max|s| counts as zero (K from finite differences
    carries ~1e-6 relative noise)."""
    k = np.asarray(stiffness, dtype=float)
    n = k.shape[0]
    inv_m = 1.0 / np.array([mass.mass, mass.mass, mass.inertia[0], mass.inertia[1]])[:n]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-(inv_m[:, None] * k), np.zeros((n, n))]])
    s = np.linalg.eigvals(a)
    scale = float(np.max(np.abs(s))) if s.size else 0.0
    if scale == 0:
        return Modes(s, "marginal", None)
    growth = float(np.max(s.real))
    if growth > rtol * scale:
        return Modes(s, "unstable", 1.0 / growth)
    if np.any(np.abs(s) <= rtol * scale) or np.any(np.abs(s) ** 2 <= rtol * scale**2):
        return Modes(s, "marginal", None)
    return Modes(s, "stable", None)


def _radial_terms(sail: Sail, profile, dprofile, z_cm: float):
    """The four integrands of the module notes at radius ρ (vectorised)."""
    a_z, r_s, kappa = _coefficients(sail)

    def terms(rho):
        s, h = sail.slope(rho), sail.sag(rho)
        c, d = 1.0 / math.sqrt(1 + s * s), h - z_cm
        i, di = profile(rho), dprofile(rho)
        g = 2 * r_s * c + kappa
        b = -d * di * g * s * c + 2 * i * g * c - 2 * r_s * i * c * c * s * s - i * g * s * s * c
        fx_x = -di * g * s * c
        ty_x = -(d * di * g * s * c + rho * di * (a_z + g * c))
        ty_t = (d * b + rho * i * g * s * c - rho * d * di * (a_z + g * c) - rho * i * (4 * r_s * c + kappa) * s * c
                - rho * i * (a_z + g * c) * s - 2 * d * i * (a_z + g * c))
        return np.array([fx_x, b, ty_x, ty_t]) * rho
    return terms


def axisymmetric_stiffness(sail: Sail, profile, dprofile, *, beta: float = 0.0) -> np.ndarray:
    """The 4×4 stiffness of an axisymmetric sail centred in an axisymmetric beam, from
    the 1-D radial integrals of the module notes (adaptive Gauss–Kronrod, rtol 1e-12).

    Parameters
    ----------
    sail : Sail
    profile, dprofile : callable
        Lab irradiance I(ρ) [W/m²] and dI/dρ [W/m³] (scalar ρ [m]).
    beta : float
        v/c: the profile is scaled to the sail frame by (1 − β)/(1 + β).
    """
    z_cm = sail.mass_properties().z_cm
    terms = _radial_terms(sail, profile, dprofile, z_cm)
    doppler = (1 - beta) / (1 + beta)
    vals = np.array([quad(lambda r, k=k: terms(r)[k], 0.0, sail.radius, epsabs=0, epsrel=1e-12, limit=200)[0]
                     for k in range(4)]) * math.pi / C * doppler
    fx_x, fx_t, ty_x, ty_t = vals
    k = np.zeros((4, 4))
    k[0, 0] = k[1, 1] = -fx_x
    k[0, 3], k[1, 2] = -fx_t, fx_t
    k[3, 0], k[2, 1] = -ty_x, ty_x
    k[2, 2] = k[3, 3] = -ty_t
    return k


def gaussian_sphere_lateral_stiffness(power: float, w: float, sail: Sail) -> float:
    """Paraxial k_xx [N/m] of a specular spherical cap centred in a Gaussian beam of
    power P [W] and 1/e² radius w [m]: (2RP/(c R_c)) [1 − (1 + u) e^{−u}], u = 2a²/w²
    (module notes; relative error O(a²/R_c²))."""
    u = 2 * sail.radius**2 / w**2
    return 2 * sail.reflectivity * power / (C * sail.radius_of_curvature) * (1 - (1 + u) * math.exp(-u))


def gaussian_cone_lateral_stiffness(power: float, w: float, sail: Sail) -> float:
    """Exact k_xx [N/m] of a specular cone centred in a Gaussian beam (module notes):
    k = (π/c) 2R c_n² s ∫₀ᵃ I' ρ dρ with s = ±cot α, c_n = sin α, and
    ∫₀ᵃ I' ρ dρ = a I(a) − I₀ w √(π/8) erf(√2 a/w)."""
    a, s = sail.radius, float(sail.slope(0.0))
    i0 = 2 * power / (math.pi * w * w)
    integral = a * i0 * math.exp(-2 * a * a / (w * w)) - i0 * w * math.sqrt(math.pi / 8) * erf(math.sqrt(2) * a / w)
    cn = 1.0 / math.sqrt(1 + s * s)
    return math.pi / C * 2 * sail.reflectivity * cn * cn * s * integral


def ou_process(times, correlation_time: float, rng: np.random.Generator, size: int = 2) -> np.ndarray:
    """Unit-variance Ornstein–Uhlenbeck samples at ``times`` [s], shape (len(times), size),
    started from the stationary law (exact discretisation x_{n+1} = ρ x_n + √(1−ρ²) ξ,
    ρ = e^{−Δt/τ}; Gillespie, Phys. Rev. E 54, 2084 (1996))."""
    tau = check_finite(correlation_time, "correlation_time", low=0.0, low_open=True)
    t = np.asarray(times, dtype=float)
    out = np.empty((t.size, size))
    out[0] = rng.standard_normal(size)
    rho = np.exp(-np.diff(t) / tau)
    xi = rng.standard_normal((max(t.size - 1, 0), size))
    for n in range(t.size - 1):
        out[n + 1] = rho[n] * out[n] + math.sqrt(1 - rho[n] ** 2) * xi[n]
    return out


def linear_loads(stiffness, scale=None):
    """loads(t, q) = −scale(t) K q: the linearised generalized force, the stiffness
    scaled by the power at the sail along the launch (``scale`` default 1)."""
    k = np.asarray(stiffness, dtype=float)
    return lambda t, q: -(1.0 if scale is None else scale(t)) * (k @ q)


@dataclass(frozen=True, eq=False)
class TransverseRun:
    """A transverse simulation.

    Attributes
    ----------
    t : numpy.ndarray
        Times [s].
    q, qdot : numpy.ndarray, shape (n, 4)
        Pose (x, y, θx, θy) [m, m, rad, rad] of the sail and its rate, lab axes.
    beam_center : numpy.ndarray, shape (n, 2)
        Beam axis at the sail (pointing jitter) [m].
    t_leave : float or None
        First time the beam axis lies outside the sail rim, |q_xy − beam| > D_s/2 [s].
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    beam_center: np.ndarray
    t_leave: float | None


def simulate_transverse(loads, mass: MassProperties, radius: float, times, *, q0=(0, 0, 0, 0),
                        qdot0=(0, 0, 0, 0), beam_center=None) -> TransverseRun:
    """Integrate M q̈ = Q(t, q − q_beam) with classical RK4 on the given uniform ``times``.

    Parameters
    ----------
    loads : callable
        Q(t, q_rel) -> (F_x, F_y, τ_x, τ_y) with q_rel the pose relative to the beam
        axis (e.g. :func:`linear_loads`, or radiation_loads on a map).
    mass : MassProperties
    radius : float
        Sail rim radius [m] (leaving criterion).
    times : array
        Uniform output/step times [s]; the step must resolve the fastest mode (RK4 is
        stable for ω Δt < 2.8; use ω Δt <= 0.3 for 1e-4 phase accuracy per period).
    beam_center : array (n, 2), optional
        Beam axis position at the sail at each time [m] (linear between samples).
    """
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9, atol=0):
        raise ValueError("times must be a uniform 1-D array of at least 2 times [s]")
    bc = np.zeros((t.size, 2)) if beam_center is None else np.asarray(beam_center, dtype=float)
    inv_m = 1.0 / np.array([mass.mass, mass.mass, mass.inertia[0], mass.inertia[1]])
    dt = t[1] - t[0]

    def rhs(tk, y, b):
        rel = y[:4] - np.array([b[0], b[1], 0.0, 0.0])
        return np.concatenate([y[4:], inv_m * np.asarray(loads(tk, rel))])

    y = np.empty((t.size, 8))
    y[0] = np.concatenate([np.asarray(q0, float), np.asarray(qdot0, float)])
    for n in range(t.size - 1):
        b0, b1 = bc[n], bc[n + 1]
        bh = 0.5 * (b0 + b1)
        k1 = rhs(t[n], y[n], b0)
        k2 = rhs(t[n] + dt / 2, y[n] + dt / 2 * k1, bh)
        k3 = rhs(t[n] + dt / 2, y[n] + dt / 2 * k2, bh)
        k4 = rhs(t[n] + dt, y[n] + dt * k3, b1)
        y[n + 1] = y[n] + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    off = np.hypot(y[:, 0] - bc[:, 0], y[:, 1] - bc[:, 1])
    out = np.nonzero(off > radius)[0]
    return TransverseRun(t, y[:, :4], y[:, 4:], bc, float(t[out[0]]) if out.size else None)
