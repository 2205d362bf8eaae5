"""Every discovered validation case runs in quick mode with all checks passing, so
no case rots silently. Parametrized by case name: a new module in validation/cases is
picked up without editing this file.

Marked slow (about 220 s on 2 cores): CI runs exactly these cases right after the
test command, as `lightsail validate --quick` (.ci/run), and fails on any failed check,
so the default test run does not repeat them. Run them here with `pytest -m slow
tests/validation/test_cases_quick.py`."""

from pathlib import Path

import pytest

from validation.cases import case_names
from validation.runner import run_case


@pytest.mark.slow
@pytest.mark.parametrize("name", case_names())
def test_case_passes_in_quick_mode(name, tmp_path):
    """The case's own references (analytic formulas, independent methods) are met."""
    run = run_case(name, tmp_path, quick=True)
    failed = [f"{c.name}: {c.why if run.error else (c.value, c.reference, c.kind, c.tolerance)}"
              for c in run.result.checks if not c.passed]
    assert not failed, "\n".join(failed)
    assert run.error is None
    for fig in run.result.figures:
        path = Path(fig.path)
        assert path.is_file() and path.stat().st_size > 0, path
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
        assert fig.caption.strip(), f"{path.name} has no caption"
