"""LaunchFigureWorker (issue 16): the launch figure drawn in a second process that
imported matplotlib while the launch was computed. Reference: the same figure drawn
in-process (:meth:`LaunchResult.plot`), compared byte for byte (Agg and the PNG writer
are deterministic: no time stamp in the file)."""

import pytest

import lightsail
from lightsail.figures import LaunchFigureWorker


@pytest.fixture(scope="module")
def result():
    return lightsail.launch(eta="closed-form", compare=("constant:0.5",), t_end="60 s")


@pytest.mark.parametrize("fork", [True, False], ids=["forked", "new-interpreter"])
def test_worker_png_equals_the_in_process_png(result, tmp_path, fork):
    with LaunchFigureWorker(fork=fork) as worker:
        assert worker.draw(result.runs, result.summary["title"], tmp_path / "w.png") is True
    result.plot(tmp_path / "in.png")
    assert (tmp_path / "w.png").read_bytes() == (tmp_path / "in.png").read_bytes()


def test_write_draws_through_the_worker(result, tmp_path, monkeypatch):
    """With a live worker, write() never draws in-process (plot() would raise here)."""
    def in_process(*args, **kwargs):
        raise AssertionError("drawn in-process")

    monkeypatch.setattr(type(result), "plot", in_process)
    with LaunchFigureWorker() as worker:
        written = result.write(tmp_path / "w", figure=worker)
    assert (tmp_path / "w" / "launch.png") in written
    assert sorted(p.name for p in (tmp_path / "w").iterdir() if not p.name.startswith(".")) == \
        ["launch.png", "scenario.toml", "summary.json", "timeseries.csv", "timeseries.ecsv",
         "timeseries_constant-0.5.csv", "timeseries_constant-0.5.ecsv"]


def test_a_dead_worker_falls_back_to_drawing_in_process(result, tmp_path):
    worker = LaunchFigureWorker()
    worker.close()   # killed before it was sent anything
    assert worker._proc.returncode is not None
    assert worker.draw(result.runs, None, tmp_path / "x.png") is False and not (tmp_path / "x.png").exists()
    result.write(tmp_path / "w", figure=worker)
    result.plot(tmp_path / "in.png")
    assert (tmp_path / "w" / "launch.png").read_bytes() == (tmp_path / "in.png").read_bytes()


def test_closing_an_unused_worker_ends_it_and_writes_nothing(tmp_path):
    with LaunchFigureWorker() as worker:
        pass
    assert worker._proc.returncode is not None
    assert list(tmp_path.iterdir()) == []


def test_an_error_while_the_worker_draws_ends_it_and_leaves_no_temporary_folder(result, tmp_path):
    """launch.png is sent first and drawn while the other files are written; a writer that
    fails then must end the worker before the temporary folder is removed."""
    def failing(path):
        raise RuntimeError("disk full")

    with LaunchFigureWorker() as worker:
        with pytest.raises(RuntimeError, match="disk full"):
            result.write(tmp_path / "w", figure=worker, extra={"zzz.csv": failing})
        assert worker._proc.returncode is not None
    assert list(tmp_path.iterdir()) == []


def test_a_closed_worker_is_not_sent_anything(result, tmp_path):
    """send() after close() (forked worker: its pipe closed) reports failure, no exception."""
    worker = LaunchFigureWorker(fork=True)
    worker.close()
    worker.send(result.runs, None, tmp_path / "x.png")
    assert worker.wait() is False and not (tmp_path / "x.png").exists()


def test_two_live_forked_workers_each_see_the_end_of_their_own_input(result, tmp_path):
    """The second child must not hold the first one's pipe open (the first would wait
    for the end of its input as long as the second lives): both draw."""
    with LaunchFigureWorker(fork=True) as first, LaunchFigureWorker(fork=True) as second:
        first.send(result.runs, None, tmp_path / "a.png")  # while the second child lives
        assert first.wait(timeout=60) is True
        assert second.draw(result.runs, None, tmp_path / "b.png") is True
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
