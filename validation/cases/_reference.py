"""Independent references shared by the cases that pin the README's headline numbers.

Written apart from the code they check (and not a case: the name starts with ``_``):
Parkin's closed form transcribed from the seed as printed, the Airy encircled energy,
and the seed's equations of motion integrated in (z, β) by an implicit Radau method,
where the library integrates (z, rapidity) with DOP853.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["C", "ALPHA_SWITCH", "parkin_as_printed", "parkin_eta", "airy_eta", "seed_launch"]

C = 299792458.0  # m/s (SI definition)
ALPHA_SWITCH = 1.21748051194181  # seed eq. (6)


def parkin_as_printed(alpha: float) -> float:
    """Seed eqs. (3)-(6) as printed (b = e^{alpha^2}, no rearrangement):
    eta1 = ((alpha^4/2 + sqrt(alpha^8/4 - alpha^4 b + (b - 1)^2))/b)^2 above the switch,
    eta2 = (alpha^2/2 - alpha^6/32 + 7 alpha^10/4608)^2 below it."""
    x = alpha * alpha
    if alpha > ALPHA_SWITCH:
        b = math.exp(x)
        return ((x * x / 2 + math.sqrt(x**4 / 4 - x * x * b + (b - 1) ** 2)) / b) ** 2
    return (x / 2 - x**3 / 32 + 7 * x**5 / 4608) ** 2


def _alpha(z, wavelength, sail_diameter, aperture_diameter) -> float:
    """Seed eqs. (1)-(2): alpha^2 = 2 pi/tau, tau = 8 lambda z/(D_s D_b)."""
    return math.sqrt(math.pi * sail_diameter * aperture_diameter / (4 * wavelength * z))


def parkin_eta(z, wavelength, sail_diameter, aperture_diameter) -> float:
    """Parkin's eta_b(z) as printed (seed eqs. 1-6)."""
    return parkin_as_printed(_alpha(z, wavelength, sail_diameter, aperture_diameter))


def airy_eta(z, wavelength, sail_diameter, aperture_diameter) -> float:
    """Focused uniform disk: 1 - J0^2(v) - J1^2(v), v = pi D_s D_b/(2 lambda z) (Born & Wolf §8.5.2)."""
    from scipy.special import j0, j1

    v = math.pi * sail_diameter * aperture_diameter / (2 * wavelength * z)
    return float(1 - j0(v) ** 2 - j1(v) ** 2)


def seed_launch(s, eta_b, t_end: float, *, events=(), rtol: float = 1e-12):
    """The seed's eqs. 7-12 in (z, beta): dz/dt = beta c,
    dbeta/dt = eta_a eta_b(z) P_l (1 - beta)/(1 + beta) (A + 2R)/(gamma^3 m c^2),
    integrated by scipy's Radau from (r0, v0/c). ``events`` are functions (t, y) -> float,
    each terminal: the integration stops at the first and is continued from there, so a
    kink of eta_b at an event is stepped over exactly. Returns (t_end state, event times
    in the order they occurred as a list of (index, t))."""
    from scipy.integrate import solve_ivp

    k = s.eta_a * s.laser_power * (s.absorptivity + 2 * s.reflectivity) / (s.mass * C * C)

    def rhs(t, y):
        z, beta = y
        gamma3 = (1 - beta * beta) ** -1.5
        return [beta * C, k * eta_b(z) * (1 - beta) / (1 + beta) / gamma3]

    t, y, hits, pending = 0.0, np.array([s.r0, s.v0 / C]), [], list(range(len(events)))
    while True:
        evs = []
        for i in pending:
            f = (lambda i: lambda tt, yy: events[i](tt, yy))(i)
            f.terminal = True
            evs.append(f)
        sol = solve_ivp(rhs, (t, t_end), y, method="Radau", rtol=rtol, atol=[1e-3, 1e-18], events=evs or None)
        if sol.status == 1:
            j = next(j for j, te in enumerate(sol.t_events) if len(te))
            hits.append((pending[j], float(sol.t_events[j][0])))
            t, y = float(sol.t_events[j][0]), sol.y_events[j][0]
            pending = pending[:j] + pending[j + 1:]
            continue
        if sol.status != 0:
            raise RuntimeError(sol.message)
        return sol.y[:, -1], hits
