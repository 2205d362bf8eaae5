"""One error hierarchy (issue 11 item 7): bad input exits 2 with one line; a solver or
internal failure exits 3 and says so; a bug's KeyError/TypeError is never a user typo."""

import pytest

from kinematics import IntegrationError
from lightsail import errors
from lightsail.cli import main
from waveoptics.errors import ParameterError, SamplingError


@pytest.mark.parametrize("exc, kind", [
    (errors.InputError("x"), "input"), (errors.UnitError("x"), "input"), (errors.ConfigError("x"), "input"),
    (ParameterError("x"), "input"), (SamplingError("x"), "input"), (ValueError("x"), "input"),
    (FileNotFoundError(2, "No such file", "a.toml"), "input"),
    (IntegrationError("x"), "solver"), (errors.SolverError("x"), "solver"),
    (KeyError("x"), "internal"), (TypeError("x"), "internal"), (AttributeError("x"), "internal"),
    (errors.InternalError("x"), "internal"), (KeyboardInterrupt(), "interrupted"),
])
def test_each_exception_has_its_kind(exc, kind):
    assert errors.classify(exc) == kind


def test_input_errors_are_parameter_errors():
    """waveoptics' ParameterError is the input-error base, so ``except ValueError`` still works."""
    assert issubclass(errors.UnitError, ParameterError) and issubclass(errors.ConfigError, ValueError)
    assert not issubclass(errors.SolverError, ValueError) and not issubclass(errors.InternalError, ValueError)


def _fail_with(monkeypatch, exc):
    """Make the closed-form launch's integration raise ``exc``."""
    import kinematics

    def boom(*args, **kwargs):
        raise exc

    monkeypatch.setattr(kinematics, "integrate_launch", boom)


def _run(capsys, tmp_path, *argv):
    capsys.readouterr()
    code = main(["launch", "--eta", "closed-form", "--quiet", "--out", str(tmp_path / "o"), *argv])
    return code, capsys.readouterr().err


def test_bad_input_is_exit_2_one_line(capsys, tmp_path):
    code, err = _run(capsys, tmp_path, "--set", "mass=12 bananas")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "error:" in err and "mass" in err


def test_solver_failure_is_exit_3_not_bad_input(capsys, tmp_path, monkeypatch):
    _fail_with(monkeypatch, IntegrationError("DOP853 failed at t = 1 s: step size too small"))
    code, err = _run(capsys, tmp_path)
    assert code == errors.EXIT_FAILURE and len(err.strip().splitlines()) == 1
    assert "solver failure" in err and "error:" not in err and "DOP853" in err


@pytest.mark.parametrize("exc", [KeyError("eta_source"), TypeError("unsupported operand")])
def test_internal_failure_is_exit_3_with_how_to_report(capsys, tmp_path, monkeypatch, exc):
    _fail_with(monkeypatch, exc)
    code, err = _run(capsys, tmp_path)
    first = err.splitlines()[0]
    assert code == errors.EXIT_FAILURE and "internal failure" in first and type(exc).__name__ in first
    assert "report" in first and "error:" not in first and "Traceback" in err
    assert not (tmp_path / "o").exists()


def test_interrupt_is_130(capsys, tmp_path, monkeypatch):
    _fail_with(monkeypatch, KeyboardInterrupt())
    code, err = _run(capsys, tmp_path)
    assert code == 130 and "interrupted" in err
