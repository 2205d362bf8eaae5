"""Session-wide test fixtures.

- The FFTW wisdom cache (``waveoptics._fft.wisdom_path``) points at a temporary
  directory for the whole session through ``LIGHTSAIL_CACHE_DIR`` (read at each call,
  inherited by subprocesses), so tests never read or write the user's cache.
- ``rng``: a seeded ``numpy.random.Generator`` (STYLE.md: random draws take a
  Generator; one stream per test).
"""

import numpy as np
import pytest


@pytest.fixture(scope="session", autouse=True)
def _private_wisdom_cache(tmp_path_factory):
    """``LIGHTSAIL_CACHE_DIR`` = a session temporary directory, restored afterwards."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("LIGHTSAIL_CACHE_DIR", str(tmp_path_factory.mktemp("lightsail-cache")))
        yield


@pytest.fixture
def rng() -> np.random.Generator:
    """A fresh generator with the project's test seed."""
    return np.random.default_rng(20261217)
