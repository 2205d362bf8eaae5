"""Figures of the application: the launch's Fig.-3 panels, η(z) with the sail-plane
irradiance, the return-light photon budget and the return irradiance at the projector.

matplotlib is imported inside each function (``matplotlib.figure.Figure``, no pyplot
state); every file is written atomically.
"""

from __future__ import annotations

import weakref
from pathlib import Path

import numpy as np

__all__ = ["launch_figure", "LaunchFigureWorker", "plot_launch", "save_figure", "plot_efficiency", "plot_return_light",
           "plot_projector_irradiance", "plot_field", "eta_colour", "ETA_COLOURS", "DPI", "length_text"]

DPI = 150
"""Resolution of every figure the application writes [dots per inch]."""

ETA_COLOURS = {"numerical": "C0", "closed-form": "k", "closed-form-corrected": "C1", "slepian": "C3",
               "constant": "C2", "throttled": "C4"}
"""One colour per η source in every figure (launch panels, η(z), studies, the report)."""


def eta_colour(label: str) -> str:
    """The colour of an η source from its run label ("numerical (uniform, hexagonal)" ->
    the numerical colour); an unknown source gets a grey."""
    key = str(label).split(" ", 1)[0].split(":", 1)[0].lower()
    return ETA_COLOURS.get(key, "0.45")


def length_text(value: float) -> str:
    """A length for a title: 4000 -> "4 km", 2 -> "2 m", 1.06e-6 -> "1060 nm"."""
    for scale, unit in ((1e3, "km"), (1.0, "m"), (1e-2, "cm"), (1e-3, "mm")):
        if abs(value) >= scale:
            return f"{value / scale:.4g} {unit}"
    return f"{value * 1e9:.4g} nm"

_PANELS = (("a", "acceleration a [m/s²]", 1.0), ("v", "velocity v [10⁶ m/s]", 1e-6),
           ("r", "distance r [10⁹ m]", 1e-9), ("P_b", "coupled power P_b [GW]", 1e-9),
           ("F_s", "force on sail F_s [N]", 1.0), ("beta", "β = v/c", 1.0))


PNG_COMPRESS_LEVEL = 1
"""zlib level of every PNG written (0-9): level 1 saves a six-panel launch figure in
0.23 s against 0.31 s at PIL's default 6, for a file 9 % larger (214 -> 233 kB)."""


def save_figure(fig, path, dpi: int = DPI) -> Path:
    """Save a matplotlib Figure atomically to ``path`` (PNG by suffix, at
    :data:`PNG_COMPRESS_LEVEL`)."""
    from lightsail.output import atomic_path

    png = Path(path).suffix.lower() == ".png"
    with atomic_path(path) as p:
        fig.savefig(p, dpi=dpi, **({"format": "png", "pil_kwargs": {"compress_level": PNG_COMPRESS_LEVEL}} if png else {}))
    return Path(path)


_LAUNCH_LAYOUT = (("left", 0.08), ("right", 0.99), ("bottom", 0.065), ("top", 0.955), ("wspace", 0.24),
                  ("hspace", 0.05))
"""Fixed margins of the launch panels (figure fractions; the positions constrained layout
chose for the Table 3 launch, with room for six-digit tick labels): a layout engine
measured every text twice per save (0.4-0.8 s of a 1 s figure)."""


def launch_figure(runs, *, title: str | None = None):
    """Seed Fig. 3-style panels (a, v, r, P_b, F_s, β against t [s]) of
    :class:`lightsail.launch.LaunchRun` s overlaid, the first run's α-switch time dotted.

    Drawn fast for the CLI (issue 16): fixed margins instead of a layout engine
    (:data:`_LAUNCH_LAYOUT`); the same curves, labels, legend and title. The curves are
    not decimated here: Agg's path simplification already draws a 60,000-sample curve
    at the cost of a 600-sample one (measured: 0.50-0.64 s either way)."""
    from lightsail.launch import alpha_switch_crossing

    series = [{col: np.asarray(getattr(r.trajectory, col), dtype=float) for col in _SERIES} for r in runs]
    return _launch_panels(series, [r.label for r in runs], alpha_switch_crossing(runs[0])[1],
                          title or f"Launch: {runs[0].trajectory.scenario.name}")


_SERIES = ("t",) + tuple(col for col, _, _ in _PANELS)
"""The trajectory columns the launch panels draw."""


def _launch_panels(series: list, labels: list, t_sw, title: str):
    """The launch panels from plain arrays: ``series[i][col]`` of run ``labels[i]``
    (:data:`_SERIES`), the α-switch time ``t_sw`` [s] or None (shared by
    :func:`launch_figure` and the :class:`LaunchFigureWorker` process)."""
    fig, axes = _launch_axes()
    _launch_curves(fig, axes, series, labels, t_sw, title)
    return fig


def _launch_axes():
    """The figure and its six axes with what does not depend on the data (labels,
    grids): the worker builds them while the launch still runs."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7.5))
    axes = fig.subplots(2, 3, sharex=True, gridspec_kw=dict(_LAUNCH_LAYOUT)).ravel()
    for ax, (_, label, _) in zip(axes, _PANELS):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[3:]:
        ax.set_xlabel("time t [s]")
    return fig, axes


def _launch_curves(fig, axes, series: list, labels: list, t_sw, title: str) -> None:
    """The runs' curves, the α-switch line, the legend and the title on :func:`_launch_axes`."""
    styles = ("-", "--", ":", "-.")
    for i, (cols, name) in enumerate(zip(series, labels)):
        for ax, (col, label, scale) in zip(axes, _PANELS):
            ax.plot(cols["t"], cols[col] * scale, styles[i % 4], lw=1.6, label=name, color=eta_colour(name))
    if t_sw is not None:
        for ax in axes:
            ax.axvline(t_sw, color="0.5", lw=0.8, ls=":")
    axes[0].legend(fontsize=8, title="η source" + (" (dotted line: α switch)" if t_sw else ""), title_fontsize=8)
    fig.suptitle(title)


def _draw_from(stream) -> None:
    """The worker's job: import matplotlib and build the axes, then read the launch's
    arrays from the binary ``stream`` (a JSON head line, then an ``.npz``; nothing: no
    figure wanted) and save the figure atomically to the head's path."""
    import io
    import json

    import matplotlib.backends.backend_agg  # noqa: F401 - the slow imports, while the parent computes

    fig, axes = _launch_axes()
    head = stream.readline()
    if not head:
        return
    spec = json.loads(head)
    data = np.load(io.BytesIO(stream.read()))
    series = [{c: data[f"{i}:{c}"] for c in spec["columns"]} for i in range(len(spec["labels"]))]
    _launch_curves(fig, axes, series, spec["labels"], spec["t_sw"], spec["title"])
    save_figure(fig, spec["path"])


_WORKER = """
import os, sys
from lightsail.figures import _draw_from
_draw_from(sys.stdin.buffer)
os._exit(0)   # saved (atomically): skip the interpreter's teardown, which the parent would wait for
"""


class _Forked:
    """A forked child drawing the figure (:func:`_draw_from` on a pipe), with the part of
    the ``subprocess.Popen`` interface :class:`LaunchFigureWorker` uses. The pipe's
    write end is closed once, by the thread writing to it (so a partial write can never
    go on into a reused descriptor), or by :meth:`kill` when nothing was sent."""

    live = weakref.WeakSet()
    """The workers of this process whose pipes may still be open (a new child closes
    their write ends)."""

    def __init__(self):
        import os
        import threading

        read, write = os.pipe()
        self.pid = os.fork()
        if self.pid == 0:  # the child: never returns
            _child(read, write)
        os.close(read)
        self._write, self._lock, self._sending, self.returncode = write, threading.Lock(), False, None
        _Forked.live.add(self)

    def send(self, data: bytes) -> None:
        """Write ``data`` and end the child's input (BrokenPipeError once it is closed)."""
        import os

        with self._lock:
            fd, self._sending = self._write, self._write is not None
        if fd is None:
            raise BrokenPipeError("the figure worker was closed")
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view):]
        finally:
            self._close_input()

    def _close_input(self) -> None:
        import os

        with self._lock:
            fd, self._write = self._write, None
        if fd is not None:
            os.close(fd)

    def poll(self):
        import os

        if self.returncode is None:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None):
        import time

        end = None if timeout is None else time.monotonic() + timeout
        delay = 0.001
        while self.poll() is None:
            if end is not None and time.monotonic() > end:
                raise TimeoutError(f"figure worker {self.pid} still drawing after {timeout} s")
            time.sleep(delay)
            delay = min(2 * delay, 0.005)
        return self.returncode

    def kill(self) -> None:
        """SIGKILL the child (a blocked write then fails at once: the writer closes the
        pipe), and close the pipe when nothing is being sent."""
        import os
        import signal

        if self.poll() is None:
            os.kill(self.pid, signal.SIGKILL)
        with self._lock:
            fd = None if self._sending else self._write
            if fd is not None:
                self._write = None
        if fd is not None:
            os.close(fd)


def _child(read: int, write: int):
    """Body of the forked worker: default signal actions, the inherited write ends of
    the workers' pipes closed (``write`` and those of other live workers), output to
    /dev/null, draw, and ``os._exit`` (no atexit handlers or buffers of the parent run
    twice)."""
    import os
    import signal

    code = 1
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_DFL)
        for fd in [write] + [w._write for w in list(_Forked.live) if w._write is not None]:
            os.close(fd)  # the write ends of this pipe and of any other live worker's: their EOF must not wait on us
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        with os.fdopen(read, "rb") as stream:
            _draw_from(stream)
        code = 0
    finally:
        os._exit(code)


def _can_fork() -> bool:
    """Fork the worker (no second interpreter start, numpy already imported) only on
    Linux and from a process with one thread: a fork copies locks other threads hold."""
    import os
    import sys
    import threading

    return hasattr(os, "fork") and sys.platform.startswith("linux") and threading.active_count() == 1


class LaunchFigureWorker:
    """A second process that imports matplotlib and builds the axes now, while the
    caller builds and integrates the launch, then draws and saves the launch figure
    sent to it (:meth:`draw`): on two cores the ~0.5 s matplotlib import leaves the
    critical path of ``lightsail launch`` (issue 16). On Linux, from a single-threaded
    process, it is a fork of the caller (~0.15 s of CPU less than a new interpreter
    that imports numpy again); elsewhere a new ``python`` process (``fork=False``
    forces that). Use as a context manager; :meth:`close` (or leaving the ``with``)
    ends the process whatever state it is in. A worker that fails to draw makes
    :meth:`draw` return False (the caller then draws in-process)."""

    __slots__ = ("_proc", "_sender", "_path", "_failed")

    def __init__(self, fork: bool | None = None):
        import os
        import subprocess
        import sys

        self._sender = self._path = None
        self._failed = False
        if _can_fork() if fork is None else fork:
            self._proc = _Forked()
            return
        root = str(Path(__file__).resolve().parents[1])
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")])))
        self._proc = subprocess.Popen([sys.executable, "-c", _WORKER], stdin=subprocess.PIPE,  # output unread:
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)  # never a full pipe

    def draw(self, runs, title, path) -> bool:
        """Send ``runs`` (LaunchRun s) to the worker, which saves their panels to ``path``
        atomically; True when it did (within 120 s)."""
        self.send(runs, title, path)
        return self.wait()

    def send(self, runs, title, path) -> None:
        """Start sending ``runs`` to the worker (a thread writes them) and return at once:
        the caller writes its other files while the figure is drawn; :meth:`wait` ends it."""
        import io
        import json
        import threading

        from lightsail.launch import alpha_switch_crossing

        fig_title = title or f"Launch: {runs[0].trajectory.scenario.name}"
        arrays = {f"{i}:{c}": np.asarray(getattr(r.trajectory, c), dtype=float)
                  for i, r in enumerate(runs) for c in _SERIES}
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        head = {"labels": [r.label for r in runs], "columns": list(_SERIES), "path": str(path), "title": fig_title,
                "t_sw": alpha_switch_crossing(runs[0])[1]}
        data = json.dumps(head).encode() + b"\n" + buf.getvalue()
        self._path, self._failed = Path(path), False
        self._sender = threading.Thread(target=self._write, args=(data,), daemon=True)
        self._sender.start()

    def _write(self, data: bytes) -> None:
        try:
            if isinstance(self._proc, _Forked):
                self._proc.send(data)
            else:
                self._proc.stdin.write(data)
                self._proc.stdin.close()
        except (OSError, ValueError):
            self._failed = True

    def wait(self, timeout: float = 120.0) -> bool:
        """Wait for the figure sent by :meth:`send`; True when the worker saved it (within
        ``timeout`` s), else the worker is ended and False (the caller draws in-process)."""
        import subprocess

        if self._sender is None:
            return False
        self._sender.join(timeout)
        try:
            if self._failed or self._sender.is_alive():
                raise TimeoutError
            self._proc.wait(timeout)
        except (subprocess.TimeoutExpired, TimeoutError):
            self.close()
            return False
        return self._proc.returncode == 0 and self._path.is_file()

    def close(self) -> None:
        """End the worker (killed if still running) and reap it."""
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        for stream in (getattr(self._proc, "stdin", None), getattr(self._proc, "stderr", None)):
            if stream is not None and not stream.closed:
                stream.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def plot_launch(runs, path, *, title: str | None = None) -> Path:
    """:func:`launch_figure` saved to ``path``."""
    return save_figure(launch_figure(runs, title=title), path)


def efficiency_title(kw: dict) -> str:
    """What an η figure shows: D_b, D_s, λ, the aperture, beam and focus."""
    ap = kw.get("aperture", "circular")
    if ap == "hexagonal":
        ap = f"hexagonal ({length_text(kw['segment_size'])} segments, gap {length_text(kw.get('gap', 0.0))})" \
            if kw.get("gap") else f"hexagonal ({length_text(kw['segment_size'])} segments)"
    elif ap == "annular":
        ap = f"annular (inner {length_text(kw['inner_diameter'])})"
    beam = kw.get("beam", "uniform") + (f" w/a = {kw['truncation']:g}" if kw.get("truncation") else "")
    focus = kw.get("focus", "sail")
    focus = f"{focus:.4g} m" if isinstance(focus, float) else focus
    return (f"D_b = {length_text(kw['aperture_diameter'])}, D_s = {length_text(kw['sail_diameter'])}, "
            f"λ = {kw['wavelength'] * 1e9:.4g} nm, {ap} aperture, {beam} beam, focus {focus}")


def _eta_curve_2d(kw: dict, lo: float, hi: float, progress):
    """η(z) of the 2-D engine for the figure, at distances refined in log z until the
    monotone cubic through them is within 2e-3 of η at every interval midpoint
    (:func:`waveoptics.tabulate.refine_log_z`): (nodes [m], η at nodes, curve)."""
    from scipy.interpolate import PchipInterpolator

    from waveoptics.efficiency import transfer_efficiency
    from waveoptics.tabulate import refine_log_z

    ref = refine_log_z(lambda z: transfer_efficiency(z, **kw).eta, lo, hi, n_nodes=9, value=lambda e: e,
                       fit=PchipInterpolator, tolerance=2e-3, max_nodes=41, progress=progress)
    z = np.array(ref.nodes)
    return z, np.array([ref.results[x] for x in ref.nodes]), ref.interpolant


def plot_efficiency(kw: dict, records: list, path, *, progress=None) -> Path:
    """η against z (Parkin's closed form and wave optics) and the sail-plane irradiance
    at up to four of the requested distances; ``kw`` are the efficiency options (SI);
    ``progress(done, total)`` after each 2-D evaluation (the total grows as the curve
    is refined)."""
    from matplotlib.figure import Figure

    from waveoptics.closed_form import parkin_efficiency
    from waveoptics.efficiency import sail_irradiance, transfer_efficiency, transfer_efficiency_2d

    zs = np.array([r["distance_m"] for r in records])
    lo, hi = zs.min() / 3, zs.max() * 3
    grid = np.geomspace(lo, hi, 200)
    geom = {k: kw[k] for k in ("wavelength", "sail_diameter", "aperture_diameter")}
    fig = Figure(figsize=(11, 4.8), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    ax.semilogx(grid, parkin_efficiency(grid, *geom.values()), "-", color=eta_colour("closed-form"),
                label="Parkin closed form (as printed)")
    colour = eta_colour("numerical")
    if kw.get("method") == "2d":
        z2, eta2, curve = _eta_curve_2d(kw, lo, hi, progress)
        ax.semilogx(grid, curve(np.log(grid)), "-", color=colour,
                    label=f"wave optics (2-D engine; cubic through {len(z2)} distances, within 2e-3)")
        ax.semilogx(z2, eta2, ".", color=colour, ms=4)
    else:
        ax.semilogx(grid, [transfer_efficiency(z, **kw).eta for z in grid], "-", color=colour,
                    label="wave optics (Hankel)")
    ax.semilogx(zs, [r["eta"] for r in records], "o", color=colour, mfc="none", label="requested distances")
    from matplotlib.ticker import NullFormatter

    ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels of a short log axis overlap
    ax.set_xlabel("distance z [m]")
    ax.set_ylabel("η (power on sail / power leaving aperture)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    for i, z in enumerate(zs[:4]):
        c = f"C{5 + i}"  # distances, not η sources: colours apart from ETA_COLOURS
        if kw.get("method") == "2d":
            _, out = transfer_efficiency_2d(z, return_field=True, **kw)
            mid = out.grid.shape[0] // 2
            x = out.grid.x
            bx.semilogy(x[mid:], np.abs(out.data[mid, mid:]) ** 2, color=c, label=f"z = {z:.3g} m (x cut)")
            continue
        irr = sail_irradiance(z, extent=2.0, n_radii=801, with_encircled=False, **kw)
        bx.semilogy(irr.radius, irr.irradiance, color=c, label=f"z = {z:.3g} m")
    bx.axvline(kw["sail_diameter"] / 2, color="0.4", ls=":", label="sail rim")
    bx.set_xlabel("radius at the sail plane [m]")
    bx.set_ylabel("irradiance per watt leaving the aperture [W/m² per W]")
    bx.grid(alpha=0.3, which="both")
    bx.legend(fontsize=8)
    fig.suptitle(f"Beam transfer efficiency: {efficiency_title(kw)}", fontsize=10)
    return save_figure(fig, path)


def plot_return_light(table, summary: dict, path) -> Path:
    """Photon rates (return, per sub-aperture, backgrounds) and Δλ against time."""
    from matplotlib.figure import Figure

    t = np.asarray(table["t"], dtype=float)
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    curves = [(key, label, style, np.asarray(table[key], dtype=float)) for key, label, style in (
        ("return_photon_rate_s", "return, whole aperture", "-"),
        ("subaperture_photon_rate_s", f"per {summary['subaperture_m'] * 100:g} cm sub-aperture", "--"),
        ("leak_background_rate_s", "drive-light leak", ":"),
        ("thermal_background_rate_s", "sail thermal (band)", "-."))]
    floor, top, below = _rate_range(curves)
    for key, label, style, y in curves:
        if np.nanmax(y, initial=0) >= floor:
            ax1.plot(t, np.where(y >= floor, y, np.nan), style, label=label)
    ax1.set_yscale("log")
    ax1.set_ylim(floor, top)
    if below:
        ax1.text(0.02, 0.02, "below the axis:\n" + "\n".join(below), transform=ax1.transAxes, fontsize=7,
                 va="bottom", ha="left", color="0.3")
    ax1.set_xlabel("reflection time t at the sail [s]")
    ax1.set_ylabel("photon rate at the projector [1/s]")
    ax1.legend(fontsize=8)
    ax1.grid(alpha=0.3, which="both")
    dl = np.asarray(table["delta_lambda_m"], dtype=float) * 1e9
    pos = t > 0  # log time axis: the separation is reached within the first seconds
    ax2.plot(t[pos], dl[pos], label="Δλ vs reflection time")
    ax2.plot(np.asarray(table["t_observed_s"], dtype=float), dl, "--", label="Δλ vs arrival time at projector")
    ax2.set_xscale("log")
    ax2.axhline(summary["separation_m"] * 1e9, color="0.4", lw=0.8, ls=":", label="separation")
    ax2.axvline(30.0, color="r", lw=0.8, ls=":", label="paper's 30 s")
    ax2.set_yscale("log")
    ax2.set_xlabel("time since launch start [s]")
    ax2.set_ylabel("Doppler shift Δλ = λ_r − λ0 [nm]")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3, which="both")
    fig.suptitle("Return light: Doppler-shifted sail reflection at the projector")
    return save_figure(fig, path)


RATE_DECADES = 8
"""Decades of photon rate shown below the largest rate in the return-light figure."""


def _rate_range(curves) -> tuple:
    """(floor, top, notes): the photon-rate axis spans RATE_DECADES below the largest
    rate (and reaches down to the smallest return-signal rate); curves or parts under
    the floor are not drawn and each is named with its largest value."""
    peak = max(float(np.nanmax(y, initial=0)) for *_, y in curves)
    signal = [y[y > 0] for key, *_, y in curves if key in ("return_photon_rate_s", "subaperture_photon_rate_s")]
    weakest = min((float(s.min()) for s in signal if s.size), default=peak)
    floor = min(peak * 10.0 ** -RATE_DECADES, weakest / 3) if peak > 0 else 1e-30
    notes = []
    for _, label, _, y in curves:
        high = float(np.nanmax(y, initial=0))
        if high < floor:
            notes.append(f"{label}: at most {high:.1e} /s" if high > 0 else f"{label}: 0")
        elif np.nanmin(y) < floor:
            notes.append(f"{label}: partly, down to {float(np.nanmin(y)):.1e} /s")
    return floor, peak * 3 if peak > 0 else 1.0, notes


def plot_projector_irradiance(first, last, aperture_diameter: float, path) -> Path:
    """Return irradiance at the projector plane (the seed's 'analysis plane') for two
    wave-optics nodes, with the aperture outline."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    fig = Figure(figsize=(10, 4.2), layout="constrained")
    for ax, node in zip(fig.subplots(1, 2), (first, last)):
        g = node.irradiance.grid
        ext = np.array([g.x[0], g.x[-1], g.y[0], g.y[-1]]) / 1e3
        im = ax.imshow(node.irradiance_map(), extent=ext, origin="lower", cmap="inferno")
        ax.add_patch(Circle((0, 0), aperture_diameter / 2e3, fill=False, color="c", lw=0.8))
        ax.set_title(f"z = {node.z:.3g} m, β = {node.beta:.3g}: collected {node.collected_fraction:.3g}", fontsize=9)
        ax.set_xlabel("x [km]")
        ax.set_ylabel("y [km]")
        fig.colorbar(im, ax=ax, label="irradiance per W reflected [W/m² per W]")
    return save_figure(fig, path)


def plot_field(field, path, *, title: str = "", log: bool = False, outline_diameter: float | None = None) -> Path:
    """Irradiance image of a propagated field (``lightsail propagate --plot``): linear or
    log10 (``log``, 12 decades below the peak), with the sail outline (a circle of
    ``outline_diameter`` [m] about the axis) when given."""
    from matplotlib.patches import Circle

    from waveoptics.plotting import _length_unit, irradiance_figure

    fig = irradiance_figure(field, title, log)
    if outline_diameter:
        scale, _ = _length_unit(max(field.grid.extent))
        ax = fig.axes[0]
        ax.add_patch(Circle((0, 0), outline_diameter / 2 / scale, fill=False, color="c", lw=1.0, ls="--"))
        ax.text(0.02, 0.98, f"dashed: sail outline, D = {length_text(outline_diameter)}", transform=ax.transAxes,
                color="c", fontsize=8, va="top")
    return save_figure(fig, path)
