"""Runs of a generator over all cores: a process pool whose results come back in submission order.

Every run is a pure function of its arguments (fixed seed per run, one MuJoCo/Pinocchio model per
run, single-threaded), and the summaries are assembled in the submitting process in task order,
so the files written are the same whatever the number of workers
(``tests/simulator/test_sim_parallel.py`` checks 1 against 2 byte for byte).

``jobs == 1`` runs each task in this process when its result is asked for (no pool, nothing
computed ahead); ``jobs > 1`` submits every task at once to a pool of ``jobs`` processes, so that
several scenarios started on one :class:`Runner` keep all workers busy.

Workers are forked from this process, so they start with its modules imported (the scenario
modules, imported to parse the command line): a spawned worker first re-imports MuJoCo,
Pinocchio, SciPy and pandas, ~3 s of CPU time each, as much as a whole run, which made the pool
slower than one process on short series (``benchmarks/ladder_parallel.py``). The workers run only
the generator's own code, no lock another thread of this process may hold at the fork (tqdm's
monitor, OpenBLAS's pool: reset in the child). Each result comes back with its worker's CPU time,
so :attr:`Runner.worker_cpu` says how the work was shared.
"""

from __future__ import annotations

import multiprocessing
import os
import pickle
import time
import traceback
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any, Callable, Iterable, Iterator

#: thread counts of the numeric libraries in the workers: the pool is the parallelism
SINGLE_THREADED = {name: "1" for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                          "MKL_NUM_THREADS")}


def default_jobs() -> int:
    """Worker processes by default: the cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def single_threaded_libraries() -> None:
    """Ask BLAS/OpenMP for one thread (only libraries loaded after this call read it; an explicit
    setting in the environment is kept).
    """
    for name, value in SINGLE_THREADED.items():
        os.environ.setdefault(name, value)


def worker_context() -> multiprocessing.context.BaseContext:
    """How workers start: forked from this process (see module docstring), spawned where processes
    cannot fork.
    """
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


#: what :class:`Runner` knows of a finished task: the pid of the process that ran it, its CPU
#: time [s] and that process's CPU time [s] at its end
Measure = tuple[int, float, float]


class Runner:
    """Context manager running tasks ``fn(*args)`` on ``jobs`` workers (see module docstring)."""

    def __init__(self, jobs: int = 1):
        if jobs < 1:
            raise ValueError(f"jobs must be >= 1, not {jobs}")
        self.jobs = jobs
        #: tasks given to :meth:`map`
        self.submitted = 0
        self._futures: list[Future] = []  # with a pool
        self._measured_here: dict[int, Measure] = {}  # without one: task index -> its measure
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> "Runner":
        if self.jobs > 1:
            single_threaded_libraries()  # read by spawned workers
            self._pool = ProcessPoolExecutor(self.jobs, worker_context())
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
        tasks, first = list(tasks), self.submitted
        self.submitted += len(tasks)
        if self._pool is None:
            return self._in_turn(fn, tasks, first)
        futures = [self._pool.submit(_measured, fn, task) for task in tasks]
        self._futures += futures
        return _ordered(futures)

    def measures(self) -> list[Measure | None]:
        """Per task, in the order of submission: its :data:`Measure`, None while it is not
        finished (or when it failed or was cancelled).
        """
        if not self._futures:
            return [self._measured_here.get(index) for index in range(self.submitted)]
        return [future.result()[1] if future.done() and not future.cancelled()
                and future.exception() is None else None for future in self._futures]

    @property
    def finished(self) -> int:
        """Tasks run to their end so far."""
        return sum(measure is not None for measure in self.measures())

    @property
    def worker_cpu(self) -> dict[int, float]:
        """Worker pid -> its CPU time [s] at the end of its last finished task (empty without a
        pool).
        """
        cpu: dict[int, float] = {}
        for measure in self.measures() if self._futures else ():
            if measure is not None:
                cpu[measure[0]] = max(measure[2], cpu.get(measure[0], 0.0))
        return cpu

    def task_cpu(self, first: int, stop: int) -> float:
        """CPU time [s] of the finished tasks submitted ``first``-th to before ``stop``-th."""
        return sum(measure[1] for measure in self.measures()[first:stop] if measure is not None)

    def _in_turn(self, fn: Callable[..., Any], tasks: list[tuple], first: int) -> Iterator[Any]:
        for index, task in enumerate(tasks, start=first):
            result, self._measured_here[index] = _measured(fn, task)
            yield result


def _measured(fn: Callable[..., Any], task: tuple) -> tuple[Any, Measure]:
    """``fn(*task)`` and its :data:`Measure` (in a worker, or here without a pool). An exception
    that would not survive the way back to the submitting process (pickled, rebuilt from its
    ``args``) comes back as a RuntimeError with its type, message and traceback.
    """
    start = time.process_time()
    try:
        result = fn(*task)
    except Exception as exc:
        if _survives_pickling(exc):
            raise
        raise RuntimeError(f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}") from None
    end = time.process_time()
    return result, (os.getpid(), end - start, end)


def _survives_pickling(exc: Exception) -> bool:
    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return False
    return True


def _ordered(futures: list[Future]) -> Iterator[Any]:
    try:
        for future in futures:
            yield future.result()[0]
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
