"""Figures of the sail in the beam: force and torque against lateral offset and tilt.

matplotlib is imported inside the function (``matplotlib.figure.Figure``, no pyplot),
so importing :mod:`lightsail` never loads it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["load_sweep_figure", "plot_load_sweep"]


def load_sweep_figure(sweep: dict, *, title: str | None = None):
    """Four panels: F_x, F_z against offset x [m]; τ_y against offset; F_x and τ_y
    against tilt θy [rad] (``sweep`` from :func:`lightsail.sail.load_sweep`)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 7), layout="constrained")
    ax = fig.subplots(2, 2)
    x, t = sweep["offset_m"] * 100, sweep["tilt_rad"] * 1e3
    ax[0, 0].plot(x, sweep["force_offset_N"][:, 0], label="F_x")
    ax[0, 0].set(xlabel="lateral offset x [cm]", ylabel="lateral force F_x [N]", title="force vs offset")
    ax2 = ax[0, 0].twinx()
    ax2.plot(x, sweep["force_offset_N"][:, 2], "C1--", label="F_z")
    ax2.set_ylabel("axial force F_z [N] (dashed)")
    ax[0, 1].plot(x, sweep["torque_offset_N_m"][:, 1], "C2")
    ax[0, 1].set(xlabel="lateral offset x [cm]", ylabel="torque τ_y about the CM [N m]", title="torque vs offset")
    ax[1, 0].plot(t, sweep["force_tilt_N"][:, 0], "C0")
    ax[1, 0].set(xlabel="tilt θ_y [mrad]", ylabel="lateral force F_x [N]", title="force vs tilt")
    ax[1, 1].plot(t, sweep["torque_tilt_N_m"][:, 1], "C2")
    ax[1, 1].set(xlabel="tilt θ_y [mrad]", ylabel="torque τ_y about the CM [N m]", title="torque vs tilt")
    for a in ax.ravel():
        a.grid(alpha=0.3)
        a.axhline(0, color="k", lw=0.5)
    if title:
        fig.suptitle(title)
    return fig


def plot_load_sweep(sweep: dict, path, *, title: str | None = None) -> Path:
    """:func:`load_sweep_figure` saved to ``path`` (PNG)."""
    from lightsail.figures import save_figure

    return save_figure(load_sweep_figure(sweep, title=title), path)
