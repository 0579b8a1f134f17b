"""Serialized JSON/CSV views of a run, cached per run state.

A run's views change only when one of its jobs changes state, so an entry is keyed by the run
and remembers its jobs' ``(id, status, attempts, finished_at)``. An entry checked against the
database less than ``ttl`` seconds ago is served from memory (no query, no serialization). Once
it is older, one request re-checks it (one indexed query; rebuilt only if a job changed) while
concurrent requests are still served the entry. Views thus lag the jobs by about ``ttl`` (1 s),
except for jobs finished by this process's own workers: those expire the run's entries at once.

Access: an entry remembers whether its run was public (published experiment, ``public_read``)
when last checked, and is versioned by the run's retraction too. Only public entries are served
from memory to anyone (``fresh``, ``peek``: app.api.fastpath, the routes); for the others the
route checks the caller's access first, then reads through ``get``. Changes of publication
made through this process expire the entries of the experiment's runs at once.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

from sqlalchemy import select
from sqlalchemy.orm import Session, sessionmaker

from app.core.errors import NotFound
from app.db.models import Job, Run
from app.schemas.resources import RunResults, run_out
from app.services import results
from app.services.export import results_csv
from app.services.lookup import in_db_range
from app.services.runs import get_run, run_status
from app.storage.filestore import FileStore

TTL_SECONDS = 1.0
MAX_ENTRIES = 256
#: entries of the per-frame metrics cache (about 1.4 kB per frame each: ~3 MB for 2,000 frames)
MAX_METRICS_ENTRIES = 16


@dataclass
class _Entry:
    version: tuple
    body: bytes
    checked: float  # time.monotonic() of the last check against the database
    checking: bool = False  # a request is re-checking it now
    public: bool = False  # anyone may read it (as of the last check)


class ViewCache:
    """A thread-safe LRU of run views."""

    def __init__(self, ttl: float = TTL_SECONDS, size: int = MAX_ENTRIES) -> None:
        self.ttl, self.size = ttl, size
        self._items: OrderedDict[tuple, _Entry] = OrderedDict()
        self._lock = threading.Lock()

    def fresh(self, key: tuple) -> bytes | None:
        """The body of a public entry if it was checked less than ``ttl`` ago or another request
        is re-checking it (no database access); None tells the caller to check access and the
        entry (:meth:`get`).
        """
        with self._lock:
            entry = self._items.get(key)
            if entry is None or not entry.public:
                return None
            if time.monotonic() - entry.checked >= self.ttl and not entry.checking:
                entry.checking = True
                return None
            self._items.move_to_end(key)
            return entry.body

    def peek(self, key: tuple) -> bytes | None:
        """The body of a public entry if it was checked less than ``ttl`` ago, else None; never
        claims the re-check (the caller then goes through :meth:`fresh`).
        """
        with self._lock:
            entry = self._items.get(key)
            if entry is None or not entry.public or time.monotonic() - entry.checked >= self.ttl:
                return None
            return entry.body

    def expire_run(self, run_id: int) -> None:
        """Have the next request of each view of ``run_id`` re-check it (a job of it finished)."""
        with self._lock:
            for key, entry in self._items.items():
                if key[1] == run_id:
                    entry.checked = float("-inf")

    def release(self, key: tuple) -> None:
        """A re-check failed: let the next request try again."""
        with self._lock:
            entry = self._items.get(key)
            if entry is not None:
                entry.checking = False

    def get(
        self, key: tuple, version: tuple, make: Callable[[], bytes], public: bool = False
    ) -> bytes:
        """The entry's body if its version is ``version``, else ``make()`` stored; ``public``:
        whether anyone may read it (the caller checked).
        """
        with self._lock:
            entry = self._items.get(key)
            if entry is not None and entry.version == version:
                entry.checked, entry.checking, entry.public = time.monotonic(), False, public
                return entry.body
        body = make()
        with self._lock:
            self._items[key] = _Entry(version, body, time.monotonic(), public=public)
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        return body


def _version(session: Session, run_id: int) -> tuple:
    if not in_db_range(run_id):
        raise NotFound(f"run {run_id} does not exist", run_id=run_id)
    rows = session.execute(select(Job.id, Job.status, Job.attempts, Job.finished_at)
                           .where(Job.run_id == run_id).order_by(Job.id)).all()
    retracted = session.scalar(select(Run.retracted_at).where(Run.id == run_id))
    if not rows and retracted is None and session.get(Run, run_id) is None:
        raise NotFound(f"run {run_id} does not exist", run_id=run_id)
    return (*(tuple(r) for r in rows), retracted)


def _run(session: Session, store: FileStore, run_id: int) -> bytes:
    run = get_run(session, run_id)
    return run_out(run, run_status(run.jobs)).model_dump_json().encode()


def _results(session: Session, store: FileStore, run_id: int) -> bytes:
    run = get_run(session, run_id)
    pis, by_program = results.run_results(session, run_id)
    return RunResults(run_id=run_id, status=run_status(run.jobs), pis=pis,
                      by_program=by_program).model_dump_json().encode()


def _results_csv(session: Session, store: FileStore, run_id: int) -> bytes:
    units = results.condition_units(session, get_run(session, run_id).experiment_id)
    return results_csv(results.run_rows(session, run_id), units).encode()


def _metrics(session: Session, store: FileStore, run_id: int) -> bytes:
    return results.metrics_json(
        store.path(results.metrics_file(session, run_id).storage_key), run_id
    )


def _metrics_parquet(session: Session, store: FileStore, run_id: int) -> bytes:
    return results.metrics_parquet(store.path(results.metrics_file(session, run_id).storage_key))


#: view name -> builder
VIEWS: dict[str, Callable[[Session, FileStore, int], bytes]] = {
    "run": _run, "results": _results, "results.csv": _results_csv, "metrics": _metrics,
    "metrics.parquet": _metrics_parquet}


def cached_view(cache: ViewCache, name: str, run_id: int) -> bytes | None:
    """The view from memory if it is fresh, else None (then call :func:`view`)."""
    return cache.fresh((name, run_id))


def view(cache: ViewCache, sessions: sessionmaker, store: FileStore, name: str, run_id: int,
         public: bool = False) -> bytes:
    """The view, checked against the run's jobs and rebuilt when they changed; ``public``:
    whether anyone may read it (the caller checked access).
    """
    key = (name, run_id)
    try:
        with sessions() as session:
            return cache.get(key, _version(session, run_id),
                             lambda: VIEWS[name](session, store, run_id), public)
    except BaseException:
        cache.release(key)
        raise
