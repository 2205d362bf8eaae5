"""validation: quality assurance of lightsail-optics -- the check framework, the case
runner, the HTML report, the validation cases, the benchmarks and analytic references.

It uses the physics packages and the :mod:`lightsail` library like any other user; it
never imports the command line (:mod:`lightsail.cli`). ``lightsail validate`` and
``python -m validation`` run it.
"""

__all__ = []
