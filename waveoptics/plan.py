"""Sampling as data: ``plan_propagation`` chooses the propagator(s), partial steps,
scale factors and grid sizes from the sampling constraints, ``execute`` runs a plan.

The planner works on the *flat-equivalent* problem of the Fresnel scaling theorem
(see :mod:`waveoptics.propagators`): a source with reference curvature c propagated
over z is a flat source propagated over z_e = z/M on a grid rescaled by M = 1 + cz.
Candidates (each with its constraints, cost and memory):

``angular-spectrum``
    Band-limited angular spectrum on the source pitch, rescaled by M. Needs the
    transfer function sampled, λ|z_e| <= L dx (Matsushima & Shimobaba 2009; Schmidt
    2010 eq. 7.32 for the Fresnel TF), and a window L = N dx that holds the source,
    the (flat-equivalent) observation window and the spread λ|z_e|/(2 dx) without
    wrap-around (Schmidt 2010 eq. 7.28 / constraint 2 of §9.1 with δ1 = δ2).
    Followed by a band-limited ``resample`` onto the observation window when the
    window needs a finer pitch than |M| dx.
``zoom-fresnel``
    Fresnel integral by matrix Fourier transform onto the observation window. Needs
    the residual chirp c + 1/z Nyquist-sampled over the source support (Schmidt 2010
    §7.2); the output pitch is at most λ|z|/(q D1) (q = ``oversample``), the Nyquist
    pitch of the band-limited far field.
``fresnel-ir``
    Single-FFT Fresnel, the same chirp constraint, output pitch λ|z|/(N dx).

With phase screens the plan is a split-step (Schmidt 2010 ch. 9): partial
angular-spectrum steps between screen planes, no longer than Δz_max = dx² N / λ
(constraint 4 of §9.1; intermediate vacuum planes are inserted where screens are
farther apart), a super-Gaussian absorbing boundary after each, then the best vacuum
step to z. When no candidate fits, :class:`SamplingError` names each violated
constraint and the N or pitch that would satisfy it.
"""

import math
from dataclasses import asdict, dataclass, field as dc_field, replace

import numpy as np

from ._units import positive, to_bytes, to_si
from . import _fft
from .errors import ParameterError, SamplingError
from .field import Field
from .grid import Grid
from .propagators import (_support_radius, angular_spectrum, chirp_sampling_ratio, fresnel_ir,
                          magnification, zoom_fresnel)

__all__ = ["Step", "Plan", "Propagation", "plan_propagation", "plan_for_field", "source_bandwidth", "execute",
           "absorbing_boundary"]

_GIB = 1024**3


@dataclass(frozen=True)
class Step:
    """One operation of a plan.

    Attributes
    ----------
    kind : ``"angular-spectrum"``, ``"zoom-fresnel"``, ``"fresnel-ir"`` or ``"resample"``.
    z : partial distance [m] (0 for ``resample``).
    n_in : input grid side.
    n_fft : transform size (padded side for FFT steps, output side for zoom/resample).
    dx_in, dx_out : input and output pitch [m].
    magnification : grid scale factor M = 1 + cz of the step (1 for flat fields).
    n_out : output grid side.
    screen : index of the phase screen applied after the step, or None.
    absorb : apply the super-Gaussian absorbing boundary after the step.
    reason : which constraint selected this method.
    band_limit : angular-spectrum steps: apply the Matsushima–Shimobaba band limit
        (isolated sources; off for periodic fields, whose wrap-around is physical).
    edge_error : relative amplitude error of the source's waves that reach the window,
        from the pixel averaging of a hard-edged source: 1 − sinc(f dx) at the highest
        source frequency f reaching the window (the area-weighted samples are the
        aperture convolved with the pixel box; Schmidt 2010 §3). 0 for a source
        band-limited on the grid.
    """

    kind: str
    z: float
    n_in: int
    n_fft: int
    dx_in: float
    dx_out: float
    magnification: float
    n_out: int
    screen: int | None = None
    absorb: bool = False
    reason: str = ""
    band_limit: bool = True
    edge_error: float = 0.0

    @property
    def pad(self) -> int:
        return self.n_fft // self.n_in if self.kind == "angular-spectrum" else 1


@dataclass(frozen=True)
class Plan:
    """A printable, JSON-able propagation plan (see :func:`plan_propagation`)."""

    steps: tuple
    wavelength: float
    z: float
    n: int
    dx: float
    source_diameter: float
    curvature: float
    window: float
    memory_bytes: int
    memory_budget: int
    constraints: tuple = ()
    screen_z: tuple = ()
    dtype: str = "complex128"
    source_bandwidth: float = math.inf
    periodic: bool = False

    @property
    def output_grid(self) -> Grid:
        """The sampling of the field :func:`execute` returns."""
        last = self.steps[-1]
        return Grid(last.n_out, last.dx_out)

    @property
    def edge_error(self) -> float:
        """Largest relative amplitude error of the hard-edged source's waves that reach
        the window (see :class:`Step`); 0 for a band-limited source."""
        return max(s.edge_error for s in self.steps)

    @property
    def screen_grids(self) -> tuple:
        """Grid of each screen plane, in screen order (screens must be sampled on them)."""
        return tuple(Grid(s.n_out, s.dx_out) for s in self.steps if s.screen is not None)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["steps"] = [asdict(s) for s in self.steps]
        d["constraints"] = [dict(c) for c in self.constraints]
        d["output_dx"] = self.output_grid.dx
        d["output_n"] = self.output_grid.n
        d["edge_error"] = self.edge_error
        d["source_bandwidth"] = None if math.isinf(self.source_bandwidth) else self.source_bandwidth  # strict JSON
        return d

    def table(self) -> str:
        """The plan as a fixed-width text table."""
        head = (f"propagation plan: z = {self.z:.6g} m, wavelength = {self.wavelength:.6g} m, "
                f"source N = {self.n}, dx = {self.dx:.6g} m, support = {self.source_diameter:.6g} m, "
                f"curvature = {self.curvature:.6g} 1/m, window = {self.window:.6g} m")
        rows = [f"{'#':>2} {'method':<17}{'z [m]':>12}{'N in':>7}{'N fft':>7}{'N out':>7}"
                f"{'dx in [m]':>12}{'dx out [m]':>12}{'M':>10}  reason"]
        for i, s in enumerate(self.steps):
            extra = (" +screen %d" % s.screen if s.screen is not None else "") + (" +absorb" if s.absorb else "")
            rows.append(f"{i:>2} {s.kind:<17}{s.z:>12.5g}{s.n_in:>7}{s.n_fft:>7}{s.n_out:>7}"
                        f"{s.dx_in:>12.4g}{s.dx_out:>12.4g}{s.magnification:>10.4g}  {s.reason}{extra}")
        cons = [f"   {_constraint_text(c)}"
                f"{' (' + c['note'] + ')' if c.get('note') else ''}" for c in self.constraints]
        mem = (f"peak memory {_bytes_text(self.memory_bytes)} of budget "
               f"{_bytes_text(self.memory_budget)}; dtype {self.dtype}")
        band = ("source not band-limited on the grid (hard edges)" if self.source_bandwidth > 0.5 / self.dx
                else f"source band limit {self.source_bandwidth:.4g} 1/m") + (", periodic" if self.periodic else "")
        edge = (f"{band}; edge-wave amplitude error from pixel averaging 1 − sinc(f dx) at the highest "
                f"frequency reaching the window: {self.edge_error:.3g}")
        return "\n".join([head, *rows, "constraints:", *cons, edge, mem])

    __str__ = table


def _number_text(x: float) -> str:
    """A constraint value for the table: "unbounded" for inf or a 1e300 stand-in."""
    return f"{x:.6g}" if math.isfinite(x) and abs(x) < 1e300 else "unbounded"


def _bytes_text(n: float) -> str:
    """Bytes as MiB or GiB (binary units)."""
    if not math.isfinite(n) or n >= 1e300:
        return "unbounded"
    return f"{n / 2**30:.3g} GiB" if n >= 2**30 else f"{n / 2**20:.3g} MiB"


def _constraint_text(c: dict) -> str:
    """One constraint of :meth:`Plan.table`: memory in MiB/GiB, and a method refused before
    its memory was estimated (value 0) marked "--" and said to be so, not "ok 0 bytes"."""
    status = "ok " if c["satisfied"] else "NO "
    if c["name"].endswith("peak memory [bytes]"):
        name = c["name"].removesuffix(" [bytes]")
        if c["value"] == 0:
            return f"--  {name}: not estimated (the method is refused by a constraint above)"
        return f"{status} {name}: {_bytes_text(c['value'])} vs budget {_bytes_text(c['limit'])}"
    return f"{status} {c['name']}: {_number_text(c['value'])} vs limit {_number_text(c['limit'])}"


@dataclass(frozen=True)
class Propagation:
    """Result of :func:`execute`: the output field and the energy accounting.

    ``lost_fraction`` = 1 − power_out/power_in = ``absorbed_fraction`` (taken by the
    absorbing boundaries) + ``outside_fraction`` (outside the output window or
    removed by band limits). ``planes``: with ``execute(..., keep_planes=True)`` the
    field after every step (its screen and absorber applied), in step order; else ().
    """

    field: Field
    plan: Plan
    power_in: float
    power_out: float
    absorbed_fraction: float
    per_step_power: tuple = dc_field(default=())
    planes: tuple = dc_field(default=(), repr=False)

    def screen_planes(self) -> tuple:
        """The kept fields at the screen planes, in screen order (needs ``keep_planes``)."""
        if not self.planes:
            raise ParameterError("screen_planes needs execute(..., keep_planes=True)")
        return tuple(f for f, s in zip(self.planes, self.plan.steps) if s.screen is not None)

    @property
    def lost_fraction(self) -> float:
        return 1.0 - self.power_out / self.power_in if self.power_in > 0 else 0.0

    @property
    def outside_fraction(self) -> float:
        return self.lost_fraction - self.absorbed_fraction


# ---------------------------------------------------------------------------- planner
@dataclass(frozen=True)
class _Problem:
    n: int
    dx: float
    d1: float
    z: float
    wavelength: float
    curvature: float
    window: float
    window_dx: float | None
    oversample: float
    itemsize: int
    budget: int
    pad_max: int
    n_min: int
    bandwidth: float = math.inf
    periodic: bool = False

    @property
    def f_max(self) -> float:
        """Highest spatial frequency [1/m] the sampled source carries per axis: its
        measured band limit, at most the grid's Nyquist frequency 1/(2 dx)."""
        return min(self.bandwidth, 0.5 / self.dx)


# Rough throughputs for the cost model (seconds); only their ratios matter for the choice:
# dense complex matrix products run near BLAS peak, FFTs and element-wise passes are
# memory-bound (measured on a 2-core x86_64 box: zgemm ~40 GFlop/s, FFTW ~3 GFlop/s).
_MATMUL_FLOPS, _FFT_FLOPS, _PASS_S, _EXP_S = 20e9, 3e9, 2e-9, 20e-9


def _fft_seconds(n: int) -> float:
    return 5.0 * n * n * math.log2(max(n * n, 2)) / _FFT_FLOPS


def _mft_seconds(n_in: int, n_out: int) -> float:
    return 8.0 * (n_in**2 * n_out + n_in * n_out**2) / _MATMUL_FLOPS


def _even_ceil(x: float) -> int:
    n = int(math.ceil(x - 1e-9))
    return n + (n % 2)


def _constraint(name, value, limit, note="", need_dx=None, need_n=None, need_window_dx=None) -> dict:
    """One checked constraint; ``need_dx`` / ``need_n`` / ``need_window_dx``: the source
    pitch [m], grid side or output pitch [m] at which it would hold (used to suggest a
    sampling when nothing fits)."""
    ok = bool(value <= limit * (1 + 1e-12))
    c = {"name": name, "value": float(value), "limit": float(limit), "satisfied": ok, "note": note}
    for key, need in (("need_dx", need_dx), ("need_n", need_n), ("need_window_dx", need_window_dx)):
        if not ok and need is not None:
            c[key] = float(need) if key != "need_n" else int(need)
    return c


def _far_candidate(p: _Problem, kind: str):
    """zoom-fresnel or fresnel-ir: chirp and alias constraints, output pitch, cost."""
    if p.periodic:
        return [_constraint(f"{kind}: isolated source (1 = periodic field)", 1.0, 0.0,
                            "far-field methods assume a field that is zero outside its support")], [], math.inf, 0
    c_res = p.curvature + 1.0 / p.z
    ratio = chirp_sampling_ratio(c_res, p.wavelength, p.d1 / 2, p.dx)
    cons = [_constraint(f"{kind}: residual chirp phase step per pixel / π", ratio, 1.0,
                        f"need dx <= {p.dx / max(ratio, 1e-300):.4g} m" if ratio > 1 else "",
                        need_dx=p.dx / max(ratio, 1e-300))]
    dx_nyq = p.wavelength * abs(p.z) / (p.oversample * p.d1)
    dx2 = min(dx_nyq, p.window / p.n_min) if p.window_dx is None else p.window_dx
    ratio = dx2 * p.d1 / (p.wavelength * abs(p.z))
    cons.append(_constraint(f"{kind}: output pitch / far-field Nyquist pitch λz/D1", ratio, 1.0,
                            f"need window_dx <= {dx2 / ratio:.4g} m" if ratio > 1 + 1e-12 else "",
                            need_window_dx=dx2 / ratio * (1 - 1e-9)))
    n2 = max(_even_ceil(p.window / dx2), 2)
    dx2 = p.window / n2 if p.window_dx is None else dx2  # the output window is exactly the request
    cons.append(_alias_constraint(p, kind, abs(c_res), n2 * dx2))
    eps = _edge_error(p, abs(c_res) * (p.d1 / 2) / p.wavelength + (n2 * dx2 / 2) / (p.wavelength * abs(p.z)))
    if kind == "zoom-fresnel":
        cost = _mft_seconds(p.n, n2) + (p.n**2 * _EXP_S if c_res != 0 else 0.0)
        mem = p.itemsize * (2 * p.n**2 + 2 * p.n * n2 + n2**2)
        step = Step(kind, p.z, p.n, n2, p.dx, dx2, 1.0, n2, reason="far field: chirp sampled, MFT onto window",
                    edge_error=eps)
        return cons, [step], cost, mem
    n_fft = _even_ceil(max(p.n, p.wavelength * abs(p.z) / (p.dx * dx2)))
    pad = int(math.ceil(n_fft / p.n))
    n_fft = pad * p.n
    dx_ir = p.wavelength * abs(p.z) / (n_fft * p.dx)
    extra = _resample_steps(p, n_fft, dx_ir)
    cost = _fft_seconds(n_fft) + n_fft**2 * (_EXP_S + 4 * _PASS_S) + _resample_seconds(extra)
    mem = p.itemsize * (p.n**2 + 2 * n_fft**2)
    step = Step(kind, p.z, p.n, n_fft, p.dx, dx_ir, 1.0, n_fft, reason="far field: chirp sampled, one FFT",
                edge_error=eps)
    return cons, [step] + extra, cost, mem


def _alias_constraint(p: _Problem, kind: str, c_res: float, extent: float) -> dict:
    """The sampled Fresnel sum is periodic in the output with period λ|z|/dx: the
    integrand's highest frequency, f_src + |c + 1/z| r_max/λ + (W/2)/(λ|z|), must stay
    below 1/dx − f_src, i.e. below 1/(2 dx) for a source not band-limited on the grid
    (Poisson summation of the matrix-Fourier sum; Schmidt 2010 §6.2 and §7.2)."""
    chirp_f = c_res * (p.d1 / 2) / p.wavelength
    kernel_f = (extent / 2) / (p.wavelength * abs(p.z))
    value = p.dx * (p.f_max + chirp_f + kernel_f)
    if _hard_edged(p):
        dx_ok = 0.5 / (chirp_f + kernel_f)
    else:
        dx_ok = 1.0 / (p.bandwidth + chirp_f + kernel_f)
    return _constraint(f"{kind}: output window inside the alias-free period λz/dx "
                       "(dx · highest integrand frequency)", value, 1.0,
                       f"window {extent:.4g} m vs period {p.wavelength * abs(p.z) / p.dx:.4g} m"
                       + (f"; need dx <= {dx_ok:.4g} m" if value > 1 + 1e-12 else ""), need_dx=dx_ok)


def _near_candidate(p: _Problem):
    """Angular spectrum on the source pitch (rescaled by M), then resample to the window."""
    m = magnification(p.curvature, p.z)
    if abs(m) < 1e-9:
        return [_constraint("angular-spectrum: z at the source's focus (1 = yes)", 1.0, 0.0,
                            f"|M| = |1 + cz| = {abs(m):.3g}: a transfer-function step cannot reach a focus")], \
            [], math.inf, 0
    if p.periodic:
        return _periodic_candidate(p, m)
    z_e, win_e = p.z / m, p.window / abs(m)
    spread = 2 * p.wavelength * abs(z_e) * p.f_max  # lateral reach of the highest carried frequency
    f_need = min(p.f_max, (p.d1 + win_e) / (2 * p.wavelength * abs(z_e)))
    n_need = max(p.n, (p.d1 / 2 + win_e / 2) / p.dx + spread / (2 * p.dx), spread / p.dx,
                 _band_limit_width(z_e, f_need, p.wavelength) / p.dx)
    pad = max(1, int(math.ceil(n_need / p.n - 1e-9)))
    n_fft = pad * p.n
    cons = [_reach_constraint(p, z_e, win_e),
            _constraint("angular-spectrum: transfer-function sampling 2λ|z_e| f_max/(L dx)",
                        spread / (n_fft * p.dx), 1.0, f"z_e = {z_e:.4g} m"),
            _constraint("angular-spectrum: highest frequency reaching the window / band limit "
                        "(Matsushima & Shimobaba 2009 eq. 13)", f_need / _band_limit(z_e, n_fft * p.dx, p.wavelength),
                        1.0),
            _constraint("angular-spectrum: padding needed for no wrap-around (Schmidt eq. 7.28)",
                        pad, p.pad_max, f"need N_fft >= {n_need:.0f}" +
                        (f"; or N >= {math.ceil(n_need / p.pad_max)} at this dx" if pad > p.pad_max else ""),
                        need_n=_even_ceil(n_need / p.pad_max))]
    keep = min(n_fft, max(p.n, _even_ceil(win_e / p.dx)))
    mem = p.itemsize * (p.n**2 + 2 * n_fft**2)
    step = Step("angular-spectrum", p.z, p.n, n_fft, p.dx, abs(m) * p.dx, m, keep,
                reason="near field: transfer function sampled" + (", grid rescaled by M" if m != 1 else ""),
                edge_error=_edge_error(p, f_need))
    extra = _resample_steps(p, keep, abs(m) * p.dx)
    cost = 2 * _fft_seconds(n_fft) + 4 * n_fft**2 * _PASS_S + _resample_seconds(extra)
    return cons, [step] + extra, cost, mem


def _reach_constraint(p: _Problem, z_e: float, win_e: float) -> dict:
    """Schmidt 2010 §9.1 constraint 1 in the flat-equivalent problem: the grid must carry
    the angles from the source's rim to the far side of the window, dx <= λ|z_e|/(D1 +
    D2/|M|) — unless the source is band-limited below the grid's Nyquist frequency (a
    resolved Gaussian), when the frequencies it carries are all it has."""
    f_reach = (p.d1 + win_e) / (2 * p.wavelength * abs(z_e))
    value = 2 * p.dx * (f_reach if _hard_edged(p) else min(p.bandwidth, f_reach))
    dx_ok = p.wavelength * abs(z_e) / (p.d1 + win_e)
    return _constraint("angular-spectrum: angles from the source rim to the window edge carried "
                       "(Schmidt §9.1 constraint 1: dx (D1 + D2/|M|) / (λ|z_e|))", value, 1.0,
                       f"need dx <= {dx_ok:.4g} m" if value > 1 + 1e-12 else "", need_dx=dx_ok)


def _edge_error(p: _Problem, f: float) -> float:
    """1 − sinc(f dx): amplitude error of a hard-edged source's frequency f [1/m] after the
    pixel averaging of the area-weighted samples (0 for a band-limited source)."""
    if not _hard_edged(p):
        return 0.0
    return float(1.0 - np.sinc(min(f, 0.5 / p.dx) * p.dx))


def _hard_edged(p: _Problem) -> bool:
    """The source has content beyond the grid's Nyquist frequency (not band-limited on it)."""
    return p.bandwidth > 0.5 / p.dx * (1 + 1e-12)


def _band_limit(z_e: float, width: float, wavelength: float) -> float:
    """Matsushima–Shimobaba band limit 1/(λ √((2 z/L)² + 1)) [1/m] for a window L."""
    return 1.0 / (wavelength * math.hypot(2 * z_e / width, 1.0))


def _band_limit_width(z_e: float, f_need: float, wavelength: float) -> float:
    """Smallest padded window L [m] whose band limit keeps ``f_need``."""
    q = 1.0 / (wavelength * f_need) ** 2 - 1.0 if f_need > 0 else math.inf
    return 2 * abs(z_e) / math.sqrt(q) * (1 + 1e-9) if q > 0 else math.inf


def _periodic_candidate(p: _Problem, m: float):
    """A periodic field (grating, lattice): one unpadded step, no band limit (the
    wrap-around is the field's own periodicity; only evanescent orders are removed)."""
    cons = [_constraint("angular-spectrum (periodic): |curvature| [1/m]", abs(p.curvature), 0.0,
                        "a periodic field is propagated without a reference sphere")]
    step = Step("angular-spectrum", p.z, p.n, p.n, p.dx, p.dx, 1.0, p.n, band_limit=False,
                reason="periodic field: unpadded, no band limit (wrap-around is physical)")
    extra = _resample_steps(p, p.n, p.dx)
    return cons, [step] + extra, 2 * _fft_seconds(p.n) + _resample_seconds(extra), p.itemsize * 3 * p.n**2


def _resample_seconds(steps) -> float:
    return sum(_fft_seconds(s.n_in) + _mft_seconds(s.n_in, s.n_out) for s in steps if s.dx_in != s.dx_out)


def _resample_steps(p: _Problem, n_grid: int, dx_grid: float) -> list:
    """A band-limited resample onto the window when the grid is too coarse or too big."""
    dx2 = p.window_dx if p.window_dx is not None else min(dx_grid, p.window / p.n_min)
    n2 = max(_even_ceil(p.window / dx2), 2)
    if math.isclose(dx2, dx_grid, rel_tol=1e-12) and n2 >= n_grid:
        return []
    if math.isclose(dx2, dx_grid, rel_tol=1e-12):
        return [Step("resample", 0.0, n_grid, n2, dx_grid, dx2, 1.0, n2, reason="crop to window")]
    return [Step("resample", 0.0, n_grid, n2, dx_grid, dx2, 1.0, n2, reason="band-limited resample onto window")]


def plan_propagation(*, n: int, dx, z, wavelength, source_diameter=None, window=None, window_dx=None,
                     curvature=0.0, screen_z=(), memory_budget=4 * 2**30, dtype="complex128",
                     oversample: float = 2.0, pad_max: int = 4, n_min: int = 64, source_bandwidth=None,
                     periodic: bool = False) -> Plan:
    """Choose how to propagate a source sampled on an ``n``×``n`` grid of pitch ``dx``.

    Parameters
    ----------
    n : int
        Source grid side.
    dx : float or Quantity
        Source pitch [m].
    z : float or Quantity
        Distance [m] (> 0).
    wavelength : float or Quantity
        Wavelength [m].
    source_diameter : float or Quantity, optional
        Diameter of the source's support [m] (default: the grid width).
    window : float or Quantity, optional
        Side of the square observation window needed at z [m]. Default: the window
        that holds the propagated beam, |M| D1 + 2λz f_max (the source's footprint,
        rescaled, plus the reach of its highest frequency f_max); for a source that is
        not band-limited on the grid (hard edges) f_max is taken as min(1/(2dx),
        32/D1), the main diffraction lobes, and the light the edges scatter further
        out is reported as lost by :func:`execute`. Periodic fields: the grid width.
    window_dx : float or Quantity, optional
        Output pitch [m] (default: chosen from the constraints).
    curvature : float or Quantity
        Reference curvature of the source [1/m] (``Field.curvature``; −1/f focused).
    screen_z : sequence of float
        Distances [m] of phase-screen planes (0 < z_i <= z), applied in order.
    memory_budget : str, int or Quantity
        Largest peak memory allowed ("4 GiB", bytes as int).
    dtype : str
        ``"complex128"`` or ``"complex64"``.
    oversample : float
        Output samples per far-field Nyquist pitch λz/D1.
    pad_max : int
        Largest zero-padding factor accepted for an angular-spectrum step.
    n_min : int
        Fewest samples across the observation window.
    source_bandwidth : float, optional
        Highest spatial frequency of the source per axis [1/m] (power beyond it below
        1e-12 of the total). Default (None): not band-limited (hard edges), so every
        frequency up to the grid's Nyquist 1/(2dx) — and beyond it, in the true
        source — may reach the window. :func:`plan_for_field` measures it.
    periodic : bool
        The source is one period of a periodic field (a grating, a lattice): one
        unpadded angular-spectrum step without band limit (its wrap-around is the
        physics), no far-field methods.

    Returns
    -------
    Plan

    Raises
    ------
    SamplingError
        If no method satisfies its constraints within the budget; the message names
        each violated constraint and the N or pitch that would satisfy it.

    References
    ----------
    Schmidt, *Numerical Simulation of Optical Wave Propagation* (SPIE 2010), §7.2–7.3,
    §8.3 and §9.1 (constraints 1–4); Matsushima & Shimobaba, Opt. Express 17 (2009).
    """
    p = _problem(n, dx, z, wavelength, source_diameter, window, window_dx, curvature,
                 memory_budget, dtype, oversample, pad_max, n_min, source_bandwidth, periodic)
    screen_z = tuple(sorted(to_si(s, "m", "screen_z") for s in screen_z))
    if any(s <= 0 or s > p.z for s in screen_z):
        raise ParameterError(f"screen_z must lie in (0, z = {p.z:.6g} m], got {screen_z}")
    if screen_z:
        return _split_step_plan(p, screen_z, dtype)
    steps, cons, mem = _best_vacuum(p)
    return _make_plan(p, steps, cons, mem, dtype, ())


def _problem(n, dx, z, wavelength, d1, window, window_dx, curvature, budget, dtype, q, pad_max, n_min,
             bandwidth=None, periodic=False):
    if int(n) != n or n < 2:
        raise ParameterError(f"n must be an integer >= 2, got {n!r}")
    dx = positive(dx, "m", "dx")
    z = positive(z, "m", "z")
    wavelength = positive(wavelength, "m", "wavelength")
    d1 = n * dx if d1 is None else positive(d1, "m", "source_diameter")
    if d1 > n * dx * math.sqrt(2) * (1 + 1e-9):
        raise ParameterError(f"source_diameter {d1:.6g} m exceeds the grid diagonal {n * dx * math.sqrt(2):.6g} m")
    bandwidth = math.inf if bandwidth is None or bandwidth == math.inf else positive(
        bandwidth, "1/m", "source_bandwidth")
    curvature = to_si(curvature, "1/m", "curvature")
    window = (_default_window(n, dx, d1, z, wavelength, curvature, bandwidth, periodic) if window is None
              else positive(window, "m", "window"))
    window_dx = None if window_dx is None else positive(window_dx, "m", "window_dx")
    if np.dtype(dtype) not in (np.complex64, np.complex128):
        raise ParameterError(f"dtype must be complex64 or complex128, got {dtype!r}")
    return _Problem(int(n), dx, d1, z, wavelength, curvature, window, window_dx, float(q),
                    np.dtype(dtype).itemsize, _bytes(budget), int(pad_max), int(n_min), bandwidth, bool(periodic))


def _default_window(n, dx, d1, z, wavelength, curvature, bandwidth, periodic) -> float:
    """The window that holds the propagated beam: |M| D1 + 2λz f (see plan_propagation)."""
    if periodic:
        return n * dx
    f = bandwidth if bandwidth <= 0.5 / dx * (1 + 1e-12) else min(0.5 / dx, 32.0 / d1)
    return abs(magnification(curvature, z)) * d1 + 2 * wavelength * z * f


def _bytes(budget) -> int:
    """The memory budget in bytes (int, Quantity, or text such as "4 GiB": _units.to_bytes)."""
    return to_bytes(budget)


def _candidates(p: _Problem):
    """(name, constraints incl. memory, steps, cost, memory) of every vacuum method."""
    out = []
    for name, (cons, steps, cost, mem) in (("angular-spectrum", _near_candidate(p)),
                                           ("zoom-fresnel", _far_candidate(p, "zoom-fresnel")),
                                           ("fresnel-ir", _far_candidate(p, "fresnel-ir"))):
        mem = max(mem, _resample_bytes(steps, p.itemsize))
        out.append((name, cons + [_constraint(f"{name}: peak memory [bytes]", mem, p.budget)], steps, cost, mem))
    return out


def _resample_bytes(steps, itemsize: int) -> int:
    """Peak memory of the plan's resample steps: the input field, and in
    :meth:`Field.resample` its complex128 spectrum and shifted copy (2 N_in²), the two
    interpolation matrices with their temporaries (3 N_in N_out) and the output with its
    cast (2 N_out²); tracemalloc measured 0.7-0.9 of this for N_in/N_out from 1/4 to 16."""
    return max((itemsize * s.n_in**2 + 16 * (2 * s.n_in**2 + 3 * s.n_in * s.n_out + 2 * s.n_out**2)
                for s in steps if s.kind == "resample"), default=0)


def _best_vacuum(p: _Problem):
    """Cheapest vacuum candidate that satisfies its constraints and the budget."""
    all_cons, feasible, needs = [], [], []
    for name, cons, steps, cost, mem in _candidates(p):
        all_cons += cons
        bad = [c for c in cons if not c["satisfied"]]
        if not bad and steps:
            feasible.append((cost, steps, mem))
        else:
            needs.append(f"{name}: " + "; ".join(f"{c['name'].split(': ', 1)[-1]} = {c['value']:.4g} > "
                                                 f"{c['limit']:.4g}" + (f" ({c['note']})" if c["note"] else "")
                                                 for c in bad))
    if not feasible:
        raise _refusal("no propagation method fits: " + " | ".join(needs), _suggest(p))
    cost, steps, mem = min(feasible, key=lambda t: t[0])
    return steps, all_cons, mem


def _refusal(message: str, suggestion) -> SamplingError:
    """SamplingError whose ``suggestion`` ({"n", "dx", "method"} or None) is a source
    sampling with the same grid extent that the planner accepts."""
    if suggestion is not None:
        over = (f" needing {suggestion['memory_bytes'] / 2**30:.3g} GiB: raise memory_budget to that"
                if suggestion["over_budget"] else "")
        message += (f" -- suggestion{over}: N = {suggestion['n']}, dx = {suggestion['dx']:.6g} m (source grid "
                    f"{suggestion['n'] * suggestion['dx']:.6g} m wide)"
                    + (f", window_dx = {suggestion['window_dx']:.6g} m" if suggestion.get("window_dx") else "")
                    + f" fits with {suggestion['method']}")
    err = SamplingError(message)
    err.suggestion = suggestion
    return err


def _suggest(p: _Problem):
    """The cheapest finer sampling (same source extent; finer output pitch where the
    request fixed it) that some method accepts: {"n", "dx", "window_dx", "method",
    "memory_bytes", "over_budget"}. When every such sampling exceeds the memory budget,
    the cheapest one is returned with ``over_budget`` True (raise ``memory_budget`` to
    that many bytes to have it accepted)."""
    found = []
    for name in ("angular-spectrum", "zoom-fresnel", "fresnel-ir"):
        q = p
        for _ in range(4):
            _, cons, steps, cost, mem = next(c for c in _candidates(q) if c[0] == name)
            bad = [c for c in cons if not c["satisfied"] and "peak memory" not in c["name"]]
            if not bad and steps:
                if q is not p or mem > p.budget:
                    changed = q.window_dx if q.window_dx != p.window_dx else None
                    found.append((mem > p.budget, cost, {"n": q.n, "dx": q.dx, "window_dx": changed, "method": name,
                                                         "memory_bytes": int(mem), "over_budget": mem > p.budget}))
                break
            if any(not {"need_dx", "need_n", "need_window_dx"} & set(c) for c in bad):
                break
            q = _refined(q, bad)
    return min(found, key=lambda t: t[:2])[2] if found else None


def _refined(q: _Problem, bad) -> _Problem:
    """``q`` with the pitch, side and output pitch that the violated constraints ask for."""
    dx = min([c["need_dx"] for c in bad if "need_dx" in c], default=q.dx / (1 - 1e-9)) * (1 - 1e-9)
    n = max([c.get("need_n", 0) for c in bad] + [_even_ceil(q.n * q.dx / dx)])
    window_dx = min([c["need_window_dx"] for c in bad if "need_window_dx" in c], default=q.window_dx)
    if q.window_dx is None:
        window_dx = None
    return replace(q, n=n, dx=dx if any("need_dx" in c for c in bad) else q.dx, window_dx=window_dx)


def _make_plan(p: _Problem, steps, cons, mem, dtype, screen_z) -> Plan:
    return Plan(tuple(steps), p.wavelength, p.z, p.n, p.dx, p.d1, p.curvature, p.window, int(mem), p.budget,
                tuple(cons), tuple(screen_z), np.dtype(dtype).name, p.bandwidth, p.periodic)


def _split_step_plan(p: _Problem, screen_z, dtype) -> Plan:
    """Partial angular-spectrum steps through the screen planes, then the best vacuum step."""
    steps, cons, z_prev, c, dx = [], [], 0.0, p.curvature, p.dx
    for i, zs in enumerate(screen_z):
        for z_part in _partial_lengths(zs - z_prev, dx, p, c):
            m = magnification(c, z_part)
            if abs(m) < 1e-9:
                raise SamplingError(f"a screen plane lies at the source's focus (z = {z_prev + z_part:.6g} m); "
                                    "move the screen or the focus")
            steps.append(Step("angular-spectrum", z_part, p.n, p.n, dx, abs(m) * dx, m, p.n, absorb=True,
                              reason="split step (Schmidt §9.1)"))
            c, dx = c / m, abs(m) * dx
        steps[-1] = _with_screen(steps[-1], i)
        z_prev = zs
    mem = p.itemsize * 3 * p.n**2
    if p.z - z_prev > 0:
        # the field after a screen is defined on the grid (screens sampled on it): band-limited at
        # its Nyquist frequency by construction, its support the whole (absorber-limited) grid
        rest = _Problem(p.n, dx, p.n * dx, p.z - z_prev, p.wavelength, c, p.window, p.window_dx, p.oversample,
                        p.itemsize, p.budget, p.pad_max, p.n_min, 0.5 / dx)
        more, cons, mem2 = _best_vacuum(rest)
        steps += more
        mem = max(mem, mem2)
    cons = [_constraint("split step: partial length / Δz_max = N dx² / λ", 1.0, 1.0,
                        "each partial step satisfies Schmidt §9.1 constraint 4")] + list(cons)
    return _make_plan(p, steps, cons, mem, dtype, screen_z)


def _with_screen(step: Step, index: int) -> Step:
    return Step(**{**asdict(step), "screen": index})


def _partial_lengths(length: float, dx: float, p: _Problem, c: float) -> list:
    """Split ``length`` into equal partial steps no longer than Δz_max = N dx² / λ
    (flat-equivalent, Schmidt 2010 §9.1 constraint 4)."""
    dz_max = p.n * dx**2 / p.wavelength
    count = max(1, int(math.ceil(length / dz_max - 1e-12)))
    return [length / count] * count


def plan_for_field(field: Field, z, *, window=None, source_bandwidth="measure", **kwargs) -> Plan:
    """:func:`plan_propagation` for ``field`` (its grid, wavelength, curvature, dtype,
    measured support — the smallest centred disk holding every sample above 1e-12 of
    the peak intensity — and measured band limit, :func:`source_bandwidth`; pass
    ``source_bandwidth=None`` to declare the source not band-limited without measuring)."""
    if field.grid.shape[0] != field.grid.shape[1]:
        raise ParameterError(f"the planner needs a square grid, got {field.grid.shape}")
    d1 = min(2 * _support_radius(field), field.grid.n * field.grid.dx * math.sqrt(2))
    if isinstance(source_bandwidth, str) and source_bandwidth == "measure":
        source_bandwidth = None if kwargs.get("periodic") else _measured_bandwidth(field)
    kwargs.setdefault("dtype", field.data.dtype.name)
    return plan_propagation(n=field.grid.n, dx=field.grid.dx, z=z, wavelength=field.wavelength,
                            source_diameter=d1, window=window, curvature=field.curvature,
                            source_bandwidth=source_bandwidth, **kwargs)


def source_bandwidth(field: Field, tolerance: float = 1e-12) -> float:
    """Highest spatial frequency per axis [1/m] of the sampled ``field`` (its data, the
    reference sphere excluded): the smallest f with the power at |f_x| > f, and at
    |f_y| > f, each below ``tolerance`` of the total. ``inf`` when that f lies above
    3/4 of the Nyquist frequency 1/(2 dx): the samples then do not show the source
    band-limited (a hard edge, or a beam under ~4 pixels across), and the true source
    is taken to extend beyond the grid's band."""
    spec = np.abs(_fft.get_backend("scipy").fft2(np.array(field.data, dtype=complex))) ** 2  # no planning cost
    total = spec.sum()
    if total == 0:
        return math.inf
    f_band = 0.0
    for marginal, n in ((spec.sum(axis=0), spec.shape[1]), (spec.sum(axis=1), spec.shape[0])):
        order = np.argsort(np.abs(np.fft.fftfreq(n)))
        tail = total - np.cumsum(marginal[order])  # power beyond each |f|, ascending
        freqs = np.abs(np.fft.fftfreq(n, field.grid.dx))[order]
        inside = np.nonzero(tail <= tolerance * total)[0]
        f_band = max(f_band, freqs[inside[0]] if inside.size else math.inf)
    return math.inf if f_band > 0.375 / field.grid.dx else float(f_band + 1.0 / (n * field.grid.dx))


_measured_bandwidth = source_bandwidth  # plan_for_field's keyword of the same name shadows the function


# ---------------------------------------------------------------------------- execute
def absorbing_boundary(grid: Grid, order: int = 16, fraction: float = 0.47) -> np.ndarray:
    """Super-Gaussian absorber exp(−(r/(fraction·N·dx))^order) (Schmidt 2010 §9.2)."""
    width = fraction * min(grid.extent)
    return np.exp(-((grid.r2() / width**2) ** (order / 2)))


def execute(plan: Plan, field: Field, screens=None, *, backend=None, progress=None,
            keep_planes: bool = False) -> Propagation:
    """Run ``plan`` on ``field``.

    Parameters
    ----------
    plan : Plan
        From :func:`plan_propagation` for this field's sampling.
    field : Field
        Source field; its grid, wavelength and curvature must match the plan.
    screens : sequence of ndarray, optional
        Phase [rad] of each screen (one per ``plan.screen_z``), each sampled on the
        matching ``plan.screen_grids`` grid.
    backend : FFT backend name or instance, optional.
    progress : callable(done, total), optional.
    keep_planes : bool
        Keep the field after every step in ``Propagation.planes`` (e.g. the vacuum
        field at each screen plane of a split-step plan, without rebuilding sub-plans).

    Returns
    -------
    Propagation
    """
    _check_matches(plan, field)
    screens = _check_screens(plan, screens)
    p_in = field.power
    absorbed, powers, planes = 0.0, [], []
    for i, step in enumerate(plan.steps):
        field = _run_step(step, field, backend)
        if step.screen is not None:
            field = Field._trusted(field.data * np.exp(1j * screens[step.screen]).astype(field.data.dtype),
                                   field.grid, field.wavelength, field.curvature)
        if step.absorb:
            before = field.power
            field = Field._trusted((field.data * absorbing_boundary(field.grid)).astype(field.data.dtype),
                                   field.grid, field.wavelength, field.curvature)
            absorbed += (before - field.power) / p_in if p_in > 0 else 0.0
        powers.append(field.power)
        if keep_planes:
            planes.append(field)
        if progress is not None:
            progress(i + 1, len(plan.steps))
    return Propagation(field, plan, p_in, field.power, absorbed, tuple(powers), tuple(planes))


def _run_step(step: Step, field: Field, backend) -> Field:
    if step.kind == "angular-spectrum":
        return angular_spectrum(field, step.z, pad=step.pad, band_limit=step.band_limit, n_out=step.n_out,
                                backend=backend)
    if step.kind == "zoom-fresnel":
        return zoom_fresnel(field, step.z, Grid(step.n_out, step.dx_out))
    if step.kind == "fresnel-ir":
        return fresnel_ir(field, step.z, pad=step.n_fft // step.n_in, backend=backend)
    if step.kind == "resample":
        if math.isclose(step.dx_out, field.grid.dx, rel_tol=1e-12):
            return field.crop((step.n_out, step.n_out)) if step.n_out <= field.grid.n else field.pad(
                (step.n_out, step.n_out))
        return field.resample(Grid(step.n_out, step.dx_out))
    raise ParameterError(f"unknown step kind {step.kind!r}")


def _check_matches(plan: Plan, field: Field) -> None:
    if not isinstance(field, Field):
        raise ParameterError(f"field must be a waveoptics.Field, got {type(field).__name__}")
    problems = []
    if field.grid.shape != (plan.n, plan.n):
        problems.append(f"shape {field.grid.shape} != plan N {plan.n}")
    if not math.isclose(field.grid.dx, plan.dx, rel_tol=1e-12):
        problems.append(f"dx {field.grid.dx:.6g} != plan dx {plan.dx:.6g} m")
    if not math.isclose(field.wavelength, plan.wavelength, rel_tol=1e-12):
        problems.append(f"wavelength {field.wavelength:.6g} != plan {plan.wavelength:.6g} m")
    if not math.isclose(field.curvature, plan.curvature, rel_tol=1e-12, abs_tol=1e-300):
        problems.append(f"curvature {field.curvature:.6g} != plan {plan.curvature:.6g} 1/m")
    if problems:
        raise ParameterError("field does not match the plan: " + "; ".join(problems))


def _check_screens(plan: Plan, screens) -> list:
    screens = list(screens) if screens is not None else []
    grids = plan.screen_grids
    if len(screens) != len(grids):
        raise ParameterError(f"screens: the plan has {len(grids)} screen planes, got {len(screens)} screens")
    out = []
    for i, (s, g) in enumerate(zip(screens, grids)):
        s = np.asarray(s, dtype=float)
        if s.shape != g.shape:
            raise ParameterError(f"screens[{i}] has shape {s.shape}, the plan's plane {i} grid is {g}")
        if not np.isfinite(s).all():
            raise ParameterError(f"screens[{i}] contains NaN or inf")
        out.append(s)
    return out
