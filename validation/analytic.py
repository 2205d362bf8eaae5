"""Closed-form reference fields (Gaussian beam, Fresnel integrals) shared by the
propagation validation case and the tests."""

import math

import numpy as np
from scipy import special



def plane_phase(z: float, wavelength: float) -> complex:
    """exp(ikz) from z mod λ (exact for z/λ ~ 1e16, where k·z in floating point is not)."""
    return complex(np.exp(2j * np.pi * math.fmod(z, wavelength) / wavelength))


def gaussian_beam(grid, z, wavelength, w0, curvature=0.0):
    """Paraxial Gaussian beam by the complex beam parameter (Siegman, *Lasers*, §17.1).

    Source at z = 0: exp(ik c r²/2 − r²/w0²), i.e. 1/q0 = c + 2i/(k w0²); at z,
    U = (q0/q) e^{ikz} exp(ik r²/(2q)), q = q0 + z. The factor q0/q carries the
    amplitude w0/w(z) and the Gouy phase; Re(1/q) = 1/R(z).
    """
    k = 2 * np.pi / wavelength
    q0 = 1.0 / (curvature + 2j / (k * w0**2))
    q = q0 + z
    return (q0 / q) * plane_phase(z, wavelength) * np.exp(1j * k * grid.r2() / (2 * q))


def gaussian_w_R_gouy(z, wavelength, w0):
    """w(z), R(z), Gouy phase ψ(z) = atan(z/z_R) of a beam with waist w0 at z = 0."""
    zr = math.pi * w0**2 / wavelength
    return w0 * math.hypot(1, z / zr), z + zr**2 / z, math.atan(z / zr)


def rectangle_fresnel(grid, z, wavelength, half_width):
    """Fresnel field of a square aperture |x|, |y| < half_width, unit amplitude
    (Goodman, *Introduction to Fourier Optics*, §4.5.1, eq. 4-31 with Fresnel integrals)."""
    s = math.sqrt(2 / (wavelength * z))

    def one_axis(x):
        s2, c2 = special.fresnel(s * (half_width - x))
        s1, c1 = special.fresnel(s * (-half_width - x))
        return ((c2 - c1) + 1j * (s2 - s1)) / (1 + 1j)

    return plane_phase(z, wavelength) * one_axis(grid.x)[None, :] * one_axis(grid.y)[:, None]


def relative_l2(data, reference):
    return float(np.linalg.norm(data - reference) / np.linalg.norm(reference))


def against_reference_sphere(reference, field):
    """Express an analytic physical field against ``field``'s reference sphere."""
    return reference * np.exp(-0.5j * field.k * field.curvature * field.grid.r2())


def square_aperture_error(n: int, z: float, wavelength: float = 1e-6):
    """(method, relative L2 error) of the planner's field of a square aperture vs
    :func:`rectangle_fresnel` on an N×N grid of pitch 1 mm × 256/N holding a box of
    2(N//8) + 1 pixels whose edges lie on pixel boundaries (so the sampled box is exact)."""
    from waveoptics import Field, Grid
    from waveoptics.plan import execute, plan_for_field

    dx = 1e-3 * 256 / n
    g = Grid(n, dx)
    half = (n // 8 + 0.5) * dx
    t = ((np.abs(g.x)[None, :] < half) & (np.abs(g.y)[:, None] < half)).astype(complex)
    src = Field(t, g, wavelength)
    plan = plan_for_field(src, z, window=4 * half + 2 * wavelength * z / half)
    out = execute(plan, src).field
    ref = against_reference_sphere(rectangle_fresnel(out.grid, z, wavelength, half), out)
    return plan.steps[0].kind, relative_l2(out.data, ref)


def segmented_eta_reference(centers, segment_size, piston, *, wavelength, z, sail_diameter):
    """η of a focused hexagonal-segmented aperture with per-segment piston, independent of
    the 2-D engine: Fraunhofer field U(ρ) = (A/λz) Ŝ(ρ/λz) Σ_j exp(i k p_j − 2πi c_j·ρ/λz)
    with the analytic hexagon transform Ŝ (Lee & Mittra 1983, atmosphere.segments), its
    power integrated over the sail disk by a 48 x 96 polar Gauss-Legendre rule."""
    from numpy.polynomial.legendre import leggauss

    from atmosphere.segments import segment_transform
    from waveoptics.apertures import hexagon_area

    x, w = leggauss(48)
    r, wr = (x + 1) * sail_diameter / 4, w * sail_diameter / 4
    th = np.arange(96) * 2 * np.pi / 96
    fx = np.outer(r, np.cos(th)) / (wavelength * z)
    fy = np.outer(r, np.sin(th)) / (wavelength * z)
    area = hexagon_area(segment_size)
    phasor = np.exp(2j * np.pi * (piston[:, None, None] / wavelength - centers[:, 0, None, None] * fx
                                  - centers[:, 1, None, None] * fy)).sum(axis=0)
    irradiance = np.abs(area / (wavelength * z) * segment_transform(fx, fy, segment_size) * phasor) ** 2
    return float(np.sum(irradiance * (r * wr)[:, None]) * 2 * np.pi / 96) / (len(centers) * area)
