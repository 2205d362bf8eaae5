"""The distributed engine: a Dask client (a LocalCluster here by default, or an existing
scheduler), the tasks of a study, and the store that receives them as they finish.

* Default: ``LocalCluster`` of ``n_workers`` processes (default: the cores available),
  one thread each, no set-up. Each local worker is pinned to its own share of the
  cores (:class:`CoreShare`): the FFT backends of :mod:`waveoptics._fft` size their
  thread pools from the process's CPU affinity, so a worker's FFTW and scipy.fft use
  its cores only and the workers do not oversubscribe the machine; the nanny already
  sets ``OMP_NUM_THREADS=1`` (and the MKL / OpenBLAS equivalents) for BLAS.
* ``scheduler="tcp://HOST:8786"`` or ``scheduler_file=FILE`` connect to a running cluster
  (``dask scheduler`` / ``dask worker``, or dask-jobqueue on SLURM/PBS); start its
  workers with ``--nthreads 1`` and as many processes per host as its cores (see the
  README: on a remote cluster the workers' affinity is theirs to set).
* Each point is a task with a deterministic key (its SHA-256), so a resubmission is the
  same task; Dask reruns a task whose worker was lost (up to
  ``distributed.scheduler.allowed-failures`` times), and the store writes a point's file
  once per index, so a retried point is never duplicated.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading

__all__ = ["CoreShare", "open_client", "run_tasks", "Task"]


def _worker_plugin_base():
    from distributed.diagnostics.plugin import WorkerPlugin

    return WorkerPlugin


class CoreShare(_worker_plugin_base()):
    """Dask worker plugin: pin local worker ``i`` (its name) to the i-th of ``n_workers``
    equal shares of ``cores`` (every thread of the worker process)."""

    name = "lightsail-core-share"

    def __init__(self, n_workers: int, cores: tuple):
        self.n_workers, self.cores = int(n_workers), tuple(cores)

    def share(self, index: int) -> set:
        per = max(1, len(self.cores) // self.n_workers)
        start = (index * per) % len(self.cores)
        return set(self.cores[start:start + per])

    def setup(self, worker):
        try:
            index = int(worker.name)
        except (TypeError, ValueError):
            return
        cores = self.share(index)
        for tid in os.listdir("/proc/self/task"):
            with contextlib.suppress(OSError):
                os.sched_setaffinity(int(tid), cores)


def _cores() -> tuple:
    try:
        return tuple(sorted(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return tuple(range(os.cpu_count() or 1))


def open_client(*, scheduler: str | None = None, scheduler_file: str | None = None, n_workers: int | None = None,
                log=None):
    """A ``distributed.Client`` (module notes); ``log(text)`` receives the dashboard address."""
    from distributed import Client, LocalCluster

    if scheduler and scheduler_file:
        from lightsail.errors import InputError

        raise InputError("give --scheduler or --scheduler-file, not both")
    if scheduler or scheduler_file:
        client = Client(address=scheduler, scheduler_file=scheduler_file, timeout="30s")
        where = f"scheduler {scheduler or scheduler_file}"
    else:
        cores = _cores()
        n = int(n_workers or len(cores))
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0",
                               silence_logs=40)
        client = Client(cluster)
        client.register_plugin(CoreShare(n, cores))
        where = f"LocalCluster, {n} worker processes x 1 thread, {max(1, len(cores) // n)} core(s) each"
    if log is not None:
        log(f"dask: {where}; dashboard {client.dashboard_link}")
    return client


class Task:
    """One point of a study: ``index``, its ``key`` and the arguments of the work unit."""

    __slots__ = ("index", "key", "args")

    def __init__(self, index: int, key: str, args: tuple):
        self.index, self.key, self.args = index, key, args


def run_tasks(client, func, tasks, store, *, progress: bool = True) -> dict:
    """Submit ``func(*task.args)`` for each task, store each result as it finishes
    (``store.save(index, key, record)``) and return index -> record.

    A task that fails in Dask itself (its worker lost more often than allowed) is stored
    as an error record; a point's own failure is already a record (:func:`run_point`).
    """
    from distributed import wait

    results, lock, done = {}, threading.Lock(), threading.Event()
    futures = {client.submit(func, *t.args, key=f"lightsail-point-{t.key}", pure=False, retries=0): t
               for t in tasks}
    remaining = [len(futures)]

    def finished(fut):
        t = futures[fut]
        try:
            record = fut.result()
        except BaseException as e:  # noqa: BLE001 - recorded as the point's error
            record = {"status": "error", "error": f"{type(e).__name__}: {e}", "values": {}, "provenance": None}
        store.save(t.index, t.key, record)
        with lock:
            results[t.index] = record
            remaining[0] -= 1
            if remaining[0] == 0:
                done.set()

    for fut in futures:
        fut.add_done_callback(finished)
    if futures:
        if progress:
            from distributed import progress as dask_progress

            with contextlib.redirect_stdout(sys.stderr):
                dask_progress(list(futures), notebook=False, multi=False)
                sys.stderr.write("\n")
        wait(list(futures))
        done.wait()
    return results
