"""Where the flights run: local worker processes, or an existing Dask cluster.

``local`` (:class:`LocalBackend`): a :class:`concurrent.futures.ProcessPoolExecutor` with
the ``forkserver`` start method (no fork of a process holding threads or numba state);
each worker imports the twin once (:func:`~server.campaign.worker.warm_up`, which also
keeps its BLAS single-threaded) and flies task after task. Tasks are submitted
:data:`IN_FLIGHT_PER_WORKER` per worker ahead, so the parent holds O(workers) futures
however many seeds a campaign has. ``dask`` (:class:`DaskBackend`):
:class:`distributed.Client` connected to the scheduler address the user gives; the same
task function runs on the cluster's workers (which need this package installed).

Both yield rows in completion order, and then re-fly the worst runs for the report on the
same, already warm, workers (:meth:`replay`); a backend that has not started (a resumed
campaign with nothing left to fly) replays in this process.

``twin pool`` (:mod:`server.campaign.pool_server`) keeps one :class:`LocalBackend` warm
across campaigns (``keep_warm=True``, workers started by :meth:`LocalBackend.start`): a
campaign it serves is cancelled through an event (:class:`CampaignCancelledError`), which
drops the queued tasks and lets the running ones finish, so the workers stay up.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, BrokenExecutor, Future, ProcessPoolExecutor, wait
from itertools import islice
from typing import Any

from server.campaign.worker import replay_flight, run_flight, warm_up, worker_pid

BACKENDS = ("local", "dask")

IN_FLIGHT_PER_WORKER = 2
"""Tasks submitted ahead per local worker: one flying and one queued, so a worker never
waits for the parent, while the parent keeps O(workers) futures."""

Task = dict[str, Any]
Replays = Callable[[], list[dict[str, Any]]]
"""Collects the results of :meth:`LocalBackend.replay` (blocks until they are in)."""

CANCEL_POLL_S = 0.1
"""How often a cancellable :meth:`LocalBackend.rows` looks at its cancel event while no
flight finishes, s."""


START_ROUNDS = 20
START_HOLD_S = 0.05
"""How long each of :meth:`LocalBackend.start`'s tasks holds its worker, s."""


class CampaignCancelledError(Exception):
    """The campaign's cancel event was set (a ``twin pool`` client's Ctrl-C, or the client
    or the pool went away); the rows already yielded are kept."""


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else 1)


PRELOAD = ("sim.flight", "server.campaign.worker", "server.campaign.preload")
"""Modules the forkserver imports once; every worker forked from it inherits them and the
kernels :mod:`server.campaign.preload` loaded."""


def start_forkserver() -> None:
    """Start the local backend's forkserver now, importing :data:`PRELOAD` in it (~1.3 s
    of imports, ~0.5 s of kernel loading).

    Called first thing by ``twin campaign`` and the campaign benchmark, so that import
    and the kernel load run on another core while the command imports, parses and
    validates its own inputs; then workers start forked, imported and with the kernels
    loaded. A forkserver already running (started elsewhere in this process) is kept as
    it is."""
    from multiprocessing import forkserver

    ctx = mp.get_context("forkserver")
    ctx.set_forkserver_preload(["__main__", *PRELOAD])
    forkserver.ensure_running()


def _in_process(tasks: list[Task]) -> Replays:
    return lambda: [replay_flight(t) for t in tasks]


class LocalBackend:
    """Worker processes on this machine, started on the first flight (or by :meth:`start`).

    Parameters
    ----------
    workers : int
        Number of worker processes (one per core is the default of ``twin campaign``).
    keep_warm : bool
        Keep the workers after a failed or cancelled :meth:`rows` (the queued tasks are
        cancelled, the running ones finish): ``twin pool``'s backend, closed by its owner.
        Default: shut the workers down, as a one-campaign command does.
    initializer : callable
        Run once in each worker before its first task (default
        :func:`~server.campaign.worker.warm_up`).
    """

    def __init__(
        self,
        workers: int,
        *,
        keep_warm: bool = False,
        initializer: Callable[[], None] = warm_up,
    ) -> None:
        self.workers = workers
        self.keep_warm = keep_warm
        self._initializer = initializer
        self._ex: ProcessPoolExecutor | None = None

    def _pool(self) -> ProcessPoolExecutor:
        if self._ex is None:
            start_forkserver()
            ctx = mp.get_context("forkserver")
            self._ex = ProcessPoolExecutor(
                max_workers=self.workers, mp_context=ctx, initializer=self._initializer
            )
        return self._ex

    def start(self) -> list[int]:
        """Start every worker now (forked from the forkserver, initialized, idle), so the
        first flight begins at once; the workers' process ids.

        The executor forks a worker per submitted task while none is idle; a worker that
        is up first may take a task meant for another, so tasks that each hold their
        worker a moment are submitted in rounds until every worker has answered (at most
        :data:`START_ROUNDS`)."""
        ex = self._pool()
        pids: set[int] = set()
        for _ in range(START_ROUNDS):
            futs = [ex.submit(worker_pid, START_HOLD_S) for _ in range(self.workers)]
            pids |= {f.result() for f in futs}
            if len(pids) >= self.workers:
                break
        return sorted(pids)

    def rows(
        self, tasks: list[Task], cancel: threading.Event | None = None
    ) -> Iterator[dict[str, Any]]:
        """Fly ``tasks``; yields rows as they finish. An exception in the caller (Ctrl-C)
        or in a worker shuts the pool down, cancelling the tasks not yet started (with
        ``keep_warm``: cancels them and waits for the running ones, keeping the workers;
        a broken pool is shut down all the same). ``cancel`` set: the rows finished so
        far are yielded, then :class:`CampaignCancelledError` is raised."""
        if not tasks:
            return
        ex = self._pool()
        todo = iter(tasks)
        ahead = IN_FLIGHT_PER_WORKER * self.workers
        timeout = None if cancel is None else CANCEL_POLL_S
        pending: set[Future[dict[str, Any]]] = set()
        try:
            pending = {ex.submit(run_flight, t) for t in islice(todo, ahead)}
            while pending:
                done, pending = wait(pending, timeout=timeout, return_when=FIRST_COMPLETED)
                if cancel is not None and cancel.is_set():
                    for fut in done:
                        yield fut.result()
                    raise CampaignCancelledError("campaign cancelled")
                pending |= {ex.submit(run_flight, t) for t in islice(todo, len(done))}
                for fut in done:
                    yield fut.result()
        except BaseException as e:
            if self.keep_warm and not isinstance(e, BrokenExecutor):
                _settle(pending)
            else:
                self.close()
            raise

    def replay(self, tasks: list[Task]) -> Replays:
        """Start re-flying ``tasks`` (:func:`~server.campaign.worker.replay_flight`) on the
        workers, in this process if none was started; call the result to collect them."""
        if self._ex is None or not tasks:
            return _in_process(tasks)
        futs = [self._ex.submit(replay_flight, t) for t in tasks]
        return lambda: [f.result() for f in futs]

    def close(self) -> None:
        if self._ex is not None:
            self._ex.shutdown(wait=True, cancel_futures=True)
            self._ex = None


def _settle(pending: set[Future[dict[str, Any]]]) -> None:
    """Cancel the ``pending`` tasks not yet started and wait for the others to finish (a
    kept-warm pool must be idle before its next campaign)."""
    for fut in pending:
        fut.cancel()
    wait(pending)


class DaskBackend:
    """An existing Dask cluster at ``scheduler`` (e.g. ``tcp://10.0.0.5:8786``)."""

    def __init__(self, scheduler: str) -> None:
        self.scheduler = scheduler
        self._client: Any = None

    def rows(
        self, tasks: list[Task], cancel: threading.Event | None = None
    ) -> Iterator[dict[str, Any]]:
        """Fly ``tasks`` on the cluster; yields rows as they finish (``cancel`` is looked
        at after each row: :class:`CampaignCancelledError`)."""
        if not tasks:
            return
        from distributed import Client, as_completed

        self._client = Client(self.scheduler, timeout="30s")
        futures = self._client.map(run_flight, tasks, pure=False)
        try:
            for fut in as_completed(futures):
                yield fut.result()
                if cancel is not None and cancel.is_set():
                    raise CampaignCancelledError("campaign cancelled")
        finally:
            self._client.cancel(futures)

    def replay(self, tasks: list[Task]) -> Replays:
        """Start re-flying ``tasks`` on the cluster (here if it was not used)."""
        if self._client is None or not tasks:
            return _in_process(tasks)
        futs = self._client.map(replay_flight, tasks, pure=False)
        client = self._client
        return lambda: list(client.gather(futs))

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None


def make_backend(backend: str, workers: int, scheduler: str | None) -> LocalBackend | DaskBackend:
    """The backend named ``backend`` (one of :data:`BACKENDS`)."""
    if backend == "dask":
        if not scheduler:
            raise ValueError("field 'scheduler': required with --backend dask")
        return DaskBackend(scheduler)
    if backend != "local":
        raise ValueError(f"field 'backend': value {backend!r} must be one of {BACKENDS}")
    return LocalBackend(workers)
