"""ExtrudedScreen (issue 16) delivers the rows extrude() would, however they are asked for."""

import numpy as np

from atmosphere import extrusion


def test_stream_rows_equal_extrude_rows_for_any_request_sizes():
    ext = extrusion.extruder(16, 0.01, 0.1, L0=100.0, history=24)
    strip = extrusion.start_strip(ext, np.random.default_rng(1))
    stream = extrusion.ExtrudedScreen(ext, strip, np.random.default_rng(2), batch=7)
    got = np.concatenate([stream.rows(k) for k in (1, 1, 5, 13, 2, 9)])
    ref = extrusion.extrude(ext, strip, np.random.default_rng(2), rows=len(got), keep_all=True)[-len(got):]
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_array_equal(stream.strip(), np.concatenate([strip, got])[-ext.history:])


def test_batched_extrude_equals_the_per_row_recursion():
    """Noise drawn at once is the per-row draws' numbers in the same order."""
    ext = extrusion.extruder(12, 0.01, 0.1, L0=100.0, history=16)
    strip = extrusion.start_strip(ext, np.random.default_rng(3), count=2)
    got = extrusion.extrude(ext, strip, np.random.default_rng(4), rows=5, keep_all=True)
    rng, s = np.random.default_rng(4), np.array(strip)
    back, col = ext.stencil[:, 0], ext.stencil[:, 1]
    for _ in range(5):
        h = s.shape[1]
        row = s[:, h - back, col] @ ext.A.T + rng.standard_normal((2, ext.width)) @ ext.B.T
        s = np.concatenate([s, row[:, None]], axis=1)
    np.testing.assert_allclose(got, s, rtol=0, atol=1e-12 * np.abs(s).max())
