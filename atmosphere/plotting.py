"""Figures for screens and structure functions (matplotlib imported inside the functions,
figures built with :class:`matplotlib.figure.Figure`, no pyplot state)."""

import numpy as np

__all__ = ["screen_preview", "structure_function_figure"]


def screen_preview(screen, dx: float, *, title: str = "phase screen", unit: str = "rad"):
    """Image of one screen with axes in metres and a colour bar.

    Parameters
    ----------
    screen : ndarray
        (ny, nx) phase [rad] (or OPD, with ``unit``).
    dx : float
        Pixel pitch [m].
    title, unit : str
        Title and colour-bar unit.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    screen = np.asarray(screen)
    ny, nx = screen.shape
    fig = Figure(figsize=(5.2, 4.4), layout="constrained")
    ax = fig.add_subplot()
    extent = (-nx / 2 * dx, nx / 2 * dx, -ny / 2 * dx, ny / 2 * dx)
    span = float(np.nanmax(np.abs(screen))) or 1.0  # diverging map centred on 0
    im = ax.imshow(screen, origin="lower", extent=extent, cmap="RdBu_r", vmin=-span, vmax=span)
    fig.colorbar(im, ax=ax, label=f"phase [{unit}]")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    return fig


def structure_function_figure(r, curves: dict, theory, *, title: str = "structure function"):
    """Measured mean structure functions (with error bars) over theory, and their ratio.

    Parameters
    ----------
    r : ndarray
        Separations [m].
    curves : dict
        label -> (mean [rad²], standard error [rad²], expected [rad²] or None).
    theory : ndarray
        Theoretical D(r) [rad²].
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    top.loglog(r, theory, "k-", lw=2, label="von Kármán theory")
    for i, (label, (mean, se, expected)) in enumerate(curves.items()):
        color = f"C{i}"
        top.errorbar(r, mean, yerr=se, fmt="o", ms=3, color=color, label=f"{label} (mean ± SE)")
        bottom.errorbar(r, mean / theory, yerr=se / theory, fmt="o", ms=3, color=color)
        if expected is not None:
            top.loglog(r, expected, "--", color=color, lw=1)
            bottom.semilogx(r, expected / theory, "--", color=color, lw=1, label=f"{label} expected")
    for y in (0.95, 1.05):
        bottom.axhline(y, color="0.5", lw=0.8, ls=":")
    bottom.axhline(1.0, color="k", lw=0.8)
    top.set_ylabel("D(r) [rad²]")
    bottom.set_ylabel("ratio to theory")
    bottom.set_xlabel("separation r [m]")
    top.set_title(title)
    top.legend(fontsize=8)
    bottom.legend(fontsize=7)
    return fig
