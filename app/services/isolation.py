"""Heavy parsing of uploads (URDF model building, reading a run's CSVs) in worker processes with a
time and memory budget, off the server's interpreter: a hostile upload can neither hold the
interpreter lock (``/health`` keeps answering) nor grow the server's memory.

Workers are spawned (not forked from the threaded server) once per process, shared by its
runtimes (an app started again in the same process, as the tests do, finds them warm) and stopped
when the process exits; capped with ``RLIMIT_AS`` at
``Settings.parse_memory_bytes`` and recycled after ``TASKS_PER_WORKER`` calls. A call that takes
longer than ``Settings.parse_timeout`` seconds gets its worker killed; it, a worker running out of
memory or dying, answers ``Invalid`` (HTTP 422) saying which budget the upload exceeded.
"""

from __future__ import annotations

import atexit
import multiprocessing
import resource
import threading
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, TimeoutError
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

from app.core.config import MiB, Settings
from app.core.errors import Invalid

T = TypeVar("T")
TASKS_PER_WORKER = 50
#: how long a new pool's first worker may take to start and import the checks (s): not charged to
#: the first call
STARTUP_SECONDS = 300.0

_lock = threading.Lock()
_pool: ProcessPoolExecutor | None = None
_pool_key: tuple | None = None


def _limit_memory(memory_bytes: int) -> None:
    """Worker initializer: cap the address space (bytes)."""
    resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))


def _ready() -> bool:
    """The first task of a new pool: imports the checks' modules (Pinocchio, yourdfpy, pandas)."""
    import yourdfpy  # noqa: F401  (app.services.urdf imports it where it checks a URDF)

    import app.services.pi_core  # noqa: F401

    return True


def _get_pool(settings: Settings) -> ProcessPoolExecutor:
    global _pool, _pool_key
    key = (settings.parse_workers, settings.parse_memory_bytes)
    with _lock:
        if _pool is None or _pool_key != key:
            if _pool is not None:
                _pool.shutdown(wait=False, cancel_futures=True)
            _pool = ProcessPoolExecutor(
                settings.parse_workers,
                mp_context=multiprocessing.get_context("spawn"),
                initializer=_limit_memory,
                initargs=(settings.parse_memory_bytes,),
                max_tasks_per_child=TASKS_PER_WORKER,
            )
            _pool_key = key
            _pool.submit(_ready).result(timeout=STARTUP_SECONDS)
        return _pool


def _discard(pool: ProcessPoolExecutor) -> None:
    """Kill the workers of ``pool`` (a call overran its time) and forget it; the next call starts
    afresh.
    """
    global _pool
    with _lock:
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.kill()
        pool.shutdown(wait=False, cancel_futures=True)
        if _pool is pool:
            _pool = None


@atexit.register
def shutdown() -> None:
    """Stop the workers (at the end of the process)."""
    global _pool
    with _lock:
        if _pool is not None:
            _pool.shutdown(wait=True, cancel_futures=True)
            _pool = None


def run_isolated(settings: Settings, what: str, function: Callable[..., T], *args: Any) -> T:
    """``function(*args)`` in a parse worker within the budgets; ``what`` names the upload for
    errors (e.g. ``"the robot"``). ``function`` and its arguments must be picklable (module-level).
    """
    pool = _get_pool(settings)
    try:
        future = pool.submit(function, *args)
    except (BrokenProcessPool, RuntimeError):  # shut down by a concurrent overrun: start afresh
        _discard(pool)
        pool = _get_pool(settings)
        future = pool.submit(function, *args)
    try:
        return future.result(timeout=settings.parse_timeout)
    except TimeoutError:
        _discard(pool)
        raise Invalid(
            f"checking {what} took longer than {settings.parse_timeout:g} s: the upload is too "
            "large or too complex",
            limit_seconds=settings.parse_timeout,
        ) from None
    except MemoryError:
        raise Invalid(
            f"checking {what} needs more than {settings.parse_memory_bytes // MiB} MiB of memory: "
            "the upload is too large or too complex",
            limit_bytes=settings.parse_memory_bytes,
        ) from None
    except BrokenProcessPool:
        _discard(pool)
        raise Invalid(
            f"checking {what} stopped its worker process (out of memory or crashed): the upload "
            "is too large or too complex",
            limit_bytes=settings.parse_memory_bytes,
        ) from None
