"""Wiring of one service process: settings -> engine, sessions, file store, job queue, backend."""

from __future__ import annotations

from dataclasses import dataclass, field

from sqlalchemy import Engine
from sqlalchemy.orm import sessionmaker

from app.core.config import Settings
from app.core.ratelimit import RateLimiter
from app.db.migrate import upgrade
from app.db.session import make_engine, make_sessionmaker
from app.jobs.backend import EmbeddedBackend, JobBackend, PollingBackend
from app.jobs.queue import JobQueue
from app.jobs.runners import Runner, make_runner
from app.jobs.worker import Worker, make_worker
from app.services.accounts import LocalAdmin, ensure_local_admin
from app.services.protocols import sync_protocols
from app.services.views import MAX_METRICS_ENTRIES, ViewCache
from app.storage.filestore import FileStore
from pi_algorithms.extras import require_extra


@dataclass
class Runtime:
    """What a service process needs, assembled from ``Settings``: database engine and sessions, file
    store, job queue and backend, view caches, the local admin.
    """
    settings: Settings
    engine: Engine
    sessions: sessionmaker
    store: FileStore
    queue: JobQueue
    backend: JobBackend
    #: the local admin (made on first start): local mode's caller, owner of the bundled samples;
    #: None in job-only processes (Celery workers)
    local_admin: LocalAdmin | None = None
    #: serialized run views of this process (see app.services.views)
    views: ViewCache = field(default_factory=ViewCache)
    #: the per-frame metrics JSON of recently read runs (large bodies: a smaller cache)
    metrics_views: ViewCache = field(default_factory=lambda: ViewCache(size=MAX_METRICS_ENTRIES))
    write_limiter: RateLimiter = field(init=False)
    #: the PI runner every worker of this process shares (its warm processes, its engine client)
    _runner: Runner | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        self.write_limiter = RateLimiter(
            self.settings.write_rate_per_minute, self.settings.write_burst
        )

    @property
    def runner(self) -> Runner:
        """Made on first use: a process that runs no job starts no warm process."""
        if self._runner is None:
            self._runner = make_runner(self.settings)
        return self._runner

    @classmethod
    def create(cls, settings: Settings, workers: int | None = None) -> Runtime:
        """Migrate the database, sync the protocols, make the local admin on first start and
        build the backend (not started yet).
        """
        settings.data_dir.mkdir(parents=True, exist_ok=True)
        upgrade(settings.db_url)
        engine = make_engine(settings.db_url)
        sessions = make_sessionmaker(engine)
        store = FileStore(settings.store_dir)
        store.sweep()  # what a killed server left in the store's tmp/
        queue = JobQueue(sessions, settings.lease_seconds)
        with sessions() as session:
            sync_protocols(session, settings.protocols_dir)
        local_admin = ensure_local_admin(sessions, settings)
        runtime = cls(settings, engine, sessions, store, queue, PollingBackend(queue), local_admin)
        runtime.backend = make_backend(runtime, settings.workers if workers is None else workers)
        runtime.backend.finished_listeners += [runtime.views.expire_run,
                                               runtime.metrics_views.expire_run]
        return runtime

    def make_worker(self, backend: JobBackend, suffix: str = "") -> Worker:
        """A job worker of this process on ``backend`` (name: host, pid and ``suffix``)."""
        return make_worker(backend, self.sessions, self.store, self.settings, self.runner, suffix)

    def close(self) -> None:
        """Stop the job backend, dispose of the database engine. The parse workers of
        ``app.services.isolation`` belong to the process, not to one runtime: they stop when it
        exits.
        """
        self.backend.stop()
        if self._runner is not None:
            self._runner.close()
        self.engine.dispose()


def make_backend(runtime: Runtime, workers: int) -> JobBackend:
    """The backend chosen by ``settings.job_backend``."""
    kind = runtime.settings.job_backend
    if kind == "celery":
        require_extra("celery", "PIBENCH_JOB_BACKEND=celery")
        from app.jobs.celery_backend import CeleryBackend

        return CeleryBackend(runtime.queue, runtime.settings)
    if kind == "embedded" and workers > 0:
        return EmbeddedBackend(runtime.queue, runtime.make_worker, workers)
    return PollingBackend(runtime.queue)
