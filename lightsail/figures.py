"""Figures of the application: the launch's Fig.-3 panels, η(z) with the sail-plane
irradiance, the return-light photon budget and the return irradiance at the projector.

matplotlib is imported inside each function (``matplotlib.figure.Figure``, no pyplot
state); every file is written atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["launch_figure", "plot_launch", "save_figure", "plot_efficiency", "plot_return_light",
           "plot_projector_irradiance"]

_PANELS = (("a", "acceleration a [m/s²]", 1.0), ("v", "velocity v [10⁶ m/s]", 1e-6),
           ("r", "distance r [10⁹ m]", 1e-9), ("P_b", "coupled power P_b [GW]", 1e-9),
           ("F_s", "force on sail F_s [N]", 1.0), ("beta", "β = v/c", 1.0))


def save_figure(fig, path, dpi: int = 110) -> Path:
    """Save a matplotlib Figure atomically to ``path`` (PNG by suffix)."""
    from lightsail.output import atomic_path

    with atomic_path(path) as p:
        fig.savefig(p, dpi=dpi)
    return Path(path)


def launch_figure(runs, *, title: str | None = None):
    """Seed Fig. 3-style panels (a, v, r, P_b, F_s, β against t [s]) of
    :class:`lightsail.launch.LaunchRun` s overlaid, the first run's α-switch time dotted."""
    from matplotlib.figure import Figure

    from lightsail.launch import alpha_switch_crossing

    fig = Figure(figsize=(11, 7.5), layout="constrained")
    axes = fig.subplots(2, 3, sharex=True).ravel()
    styles = ("-", "--", ":", "-.")
    for i, run in enumerate(runs):
        tr = run.trajectory
        for ax, (col, label, scale) in zip(axes, _PANELS):
            ax.plot(tr.t, getattr(tr, col) * scale, styles[i % 4], lw=1.6, label=run.label)
    t_sw = alpha_switch_crossing(runs[0])[1]
    for ax, (_, label, _) in zip(axes, _PANELS):
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if t_sw is not None:
            ax.axvline(t_sw, color="0.5", lw=0.8, ls=":")
    for ax in axes[3:]:
        ax.set_xlabel("time t [s]")
    axes[0].legend(fontsize=8, title="η source" + (" (dotted line: α switch)" if t_sw else ""), title_fontsize=8)
    fig.suptitle(title or f"Launch: {runs[0].trajectory.scenario.name}")
    return fig


def plot_launch(runs, path, *, title: str | None = None) -> Path:
    """:func:`launch_figure` saved to ``path``."""
    return save_figure(launch_figure(runs, title=title), path)


def plot_efficiency(kw: dict, records: list, path) -> Path:
    """η against z (Parkin's closed form and wave optics) and the sail-plane irradiance
    at up to four of the requested distances; ``kw`` are the efficiency options (SI)."""
    from matplotlib.figure import Figure

    from lightsail.output import atomic_path
    from waveoptics.closed_form import parkin_efficiency
    from waveoptics.efficiency import sail_irradiance, transfer_efficiency, transfer_efficiency_2d

    zs = np.array([r["distance_m"] for r in records])
    lo, hi = zs.min() / 3, zs.max() * 3
    grid = np.geomspace(lo, hi, 60)
    geom = {k: kw[k] for k in ("wavelength", "sail_diameter", "aperture_diameter")}
    fig = Figure(figsize=(11, 4.5), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    ax.semilogx(grid, parkin_efficiency(grid, *geom.values()), "k-", label="Parkin closed form (as printed)")
    if kw.get("method") == "2d":
        grid = np.geomspace(lo, hi, 13)
    ax.semilogx(grid, [transfer_efficiency(z, **kw).eta for z in grid], "C0-",
                label="wave optics (" + ("2-D engine" if kw.get("method") == "2d" else "Hankel") + ")")
    ax.semilogx(zs, [r["eta"] for r in records], "C0o", label="requested distances")
    ax.set_xlabel("distance z [m]")
    ax.set_ylabel("eta (power on sail / power leaving aperture)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    for z in zs[:4]:
        if kw.get("method") == "2d":
            _, out = transfer_efficiency_2d(z, return_field=True, **kw)
            mid = out.grid.shape[0] // 2
            x = out.grid.x
            bx.semilogy(x[mid:], np.abs(out.data[mid, mid:]) ** 2, label=f"z = {z:.3g} m (x cut)")
            continue
        irr = sail_irradiance(z, extent=2.0, n_radii=801, with_encircled=False, **kw)
        bx.semilogy(irr.radius, irr.irradiance, label=f"z = {z:.3g} m")
    bx.axvline(kw["sail_diameter"] / 2, color="0.4", ls=":", label="sail rim")
    bx.set_xlabel("radius at the sail plane [m]")
    bx.set_ylabel("irradiance per watt leaving the aperture [W/m² per W]")
    bx.grid(alpha=0.3, which="both")
    bx.legend(fontsize=8)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    return Path(path)


def plot_return_light(table, summary: dict, path) -> Path:
    """Photon rates (return, per sub-aperture, backgrounds) and Δλ against time."""
    from matplotlib.figure import Figure

    from lightsail.output import atomic_path

    t = np.asarray(table["t"], dtype=float)
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2)
    for key, label, style in (("return_photon_rate_s", "return, whole aperture", "-"),
                              ("subaperture_photon_rate_s", f"per {summary['subaperture_m'] * 100:g} cm sub-aperture",
                               "--"),
                              ("leak_background_rate_s", "drive-light leak", ":"),
                              ("thermal_background_rate_s", "sail thermal (band)", "-.")):
        y = np.asarray(table[key], dtype=float)
        if np.any(y > 0):
            ax1.plot(t, np.where(y > 0, y, np.nan), style, label=label)
    ax1.set_yscale("log")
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
    with atomic_path(path) as p:
        fig.savefig(p, dpi=110)
    return Path(path)


def plot_projector_irradiance(first, last, aperture_diameter: float, path) -> Path:
    """Return irradiance at the projector plane (the seed's 'analysis plane') for two
    wave-optics nodes, with the aperture outline."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle

    from lightsail.output import atomic_path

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
    with atomic_path(path) as p:
        fig.savefig(p, dpi=100)
    return Path(path)
