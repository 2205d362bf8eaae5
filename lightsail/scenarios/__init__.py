"""Built-in launch scenarios (TOML files read by :func:`lightsail.scenario.load_scenario`)."""

__all__ = []
