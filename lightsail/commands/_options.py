"""argparse options shared by the beam commands (``plan``, ``propagate``)."""

from lightsail.units import quantity

__all__ = ["add_focus_arguments", "curvature_from_args"]


def add_focus_arguments(parser) -> None:
    """``--focus`` [m] and ``--defocus-waves`` [waves]."""
    parser.add_argument("--focus", type=quantity("m", "--focus"), default=None,
                        help="focus distance of the source [m], e.g. 1.9e8m; the focus phase is carried "
                             "analytically as the field's reference curvature (default: no focus, collimated)")
    parser.add_argument("--defocus-waves", type=quantity("", "--defocus-waves"), default=None,
                        help="peak defocus at the aperture edge [waves] (positive diverges; default 0); adds to --focus")


def curvature_from_args(args, aperture_radius: float) -> float:
    """Reference curvature [1/m] from --focus and --defocus-waves (they add)."""
    from waveoptics.sources import defocus_curvature, focus_curvature

    c = 0.0 if args.focus is None else focus_curvature(args.focus)
    if args.defocus_waves:
        c += defocus_curvature(args.defocus_waves, aperture_radius, args.wavelength)
    return c
