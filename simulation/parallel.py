"""Runs of a generator over all cores: a process pool whose results come back in submission order.

Every run is a pure function of its arguments (fixed seed per run, one MuJoCo/Pinocchio model per
process, single-threaded), and the summaries are assembled in the submitting process in task
order, so the files written are the same whatever the number of workers
(``tests/simulator/test_sim_parallel.py`` checks 1 against 2 byte for byte).

``jobs == 1`` runs each task in this process when its result is asked for (no pool, nothing
computed ahead); ``jobs > 1`` submits every task at once to a pool of ``jobs`` processes, so that
several scenarios started on one :class:`Runner` keep all workers busy.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable, Iterable, Iterator


def default_jobs() -> int:
    """Worker processes by default: the cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def _single_threaded() -> None:
    """Worker initializer: one thread per process (BLAS, OpenMP), the pool is the parallelism."""
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"


class Runner:
    """Context manager running tasks ``fn(*args)`` on ``jobs`` workers (see module docstring)."""

    def __init__(self, jobs: int = 1):
        if jobs < 1:
            raise ValueError(f"jobs must be >= 1, not {jobs}")
        self.jobs = jobs
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> "Runner":
        if self.jobs > 1:  # spawn: workers import the code afresh, no state forked from here
            self._pool = ProcessPoolExecutor(self.jobs, multiprocessing.get_context("spawn"),
                                             initializer=_single_threaded)
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def map(self, fn: Callable[..., Any], tasks: Iterable[tuple]) -> Iterator[Any]:
        """Results of ``fn(*task)`` in task order. With a pool every task is submitted now;
        closing the iterator early (``break``, ``close()``) cancels the tasks not yet started
        and waits for the running ones.
        """
        tasks = list(tasks)
        if self._pool is None:
            return (fn(*task) for task in tasks)
        return _ordered([self._pool.submit(fn, *task) for task in tasks])


def _ordered(futures: list[Future]) -> Iterator[Any]:
    try:
        for future in futures:
            yield future.result()
    finally:
        for future in futures:
            future.cancel()
        for future in futures:
            if not future.cancelled():
                future.exception()  # wait for the running ones; their errors were raised above


def add_run_arguments(parser) -> None:
    """``--jobs`` and ``--timestep``, common to the ``pibench generate`` scenarios."""
    parser.add_argument("--jobs", type=int, default=default_jobs(),
                        help="worker processes (default: all cores; the files do not depend on it)")
    parser.add_argument("--timestep", type=float, default=0.002, help="physics step [s]")
