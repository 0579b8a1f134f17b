"""Distributed job backend on Celery: the broker carries job ids, the database keeps job state.

- ``CeleryBackend.enqueue`` (API side) sends one ``pibench.run_job(job_id)`` task per job.
- The task (worker side) claims *that* job with a lease (``JobQueue.claim``: only a ``queued``
  job can be claimed), runs it with heartbeats through the service's ``JobExecutor`` and finishes
  it with a guarded update. A task delivered twice, or for a job that is running elsewhere, done
  or cancelled, claims nothing and returns ``"skipped"``: the result is stored once.
- Late acknowledgement: the message leaves the broker only when the task returned, and a worker
  process lost mid-task re-queues it (``task_reject_on_worker_lost``).
- Transient database errors retry the task with exponential backoff (``autoretry_for``).
- Every worker runs the dead-job sweeper in its main process (``SweeperStep``): jobs whose lease
  expired (their worker died) go back to ``queued`` and are sent again; jobs still ``queued``
  after a lease while the broker queue is empty (their message was lost) are sent again too, so
  the broker follows the database and not the other way round.
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import timedelta

from celery import Celery, bootsteps
from kombu.exceptions import ChannelError
from kombu.exceptions import OperationalError as KombuOperationalError
from sqlalchemy import Engine, select
from sqlalchemy.exc import InterfaceError, OperationalError
from sqlalchemy.orm import sessionmaker

from app.core.config import Settings
from app.db.base import utcnow
from app.db.models import Job, JobStatus
from app.db.session import make_engine, make_sessionmaker
from app.jobs.backend import JobBackend
from app.jobs.queue import JobQueue
from app.jobs.runners import Runner, make_runner
from app.jobs.worker import make_worker
from app.storage.filestore import FileStore

log = logging.getLogger("pibench.celery")

RUN_JOB = "pibench.run_job"
#: database errors worth retrying the task for (server restarting, connection dropped, lock timeout)
TRANSIENT = (OperationalError, InterfaceError)


class CeleryBackend(JobBackend):
    """Workers are Celery worker processes (``celery -A app.jobs.celery_app worker``)."""

    def __init__(self, queue: JobQueue, settings: Settings, app: Celery | None = None) -> None:
        super().__init__(queue)
        if app is None:
            from app.jobs.celery_app import make_celery

            app = make_celery(settings)
        self.app = app

    def enqueue(self, job_ids: Sequence[int]) -> None:
        """Send one task per job. With the broker unreachable (after Celery's publish retries) the
        jobs stay ``queued`` in the database and a worker's sweeper re-sends them later.
        """
        try:
            for job_id in job_ids:
                self.app.send_task(RUN_JOB, args=[int(job_id)])
        except KombuOperationalError:
            log.exception("broker unreachable: job(s) %s stay queued until a worker re-sends them",
                          list(job_ids))

    def stop(self) -> None:
        """Release the broker connections of this process."""
        self.app.close()

    def broker_backlog(self) -> int:
        """Messages waiting in the broker queue (0 when the queue does not exist yet)."""
        with self.app.connection_for_write() as conn:
            try:
                return conn.default_channel.queue_declare(queue=self.app.conf.task_default_queue,
                                                          passive=True).message_count
            except ChannelError:
                return 0

    def resend_lost(self, age_seconds: float) -> list[int]:
        """Re-send jobs ``queued`` for more than ``age_seconds`` while the broker holds no message:
        theirs was lost (broker data lost, API stopped between commit and send).
        """
        if self.broker_backlog() > 0:
            return []
        cutoff = utcnow() - timedelta(seconds=age_seconds)
        with self.queue.sessions() as session:
            ids = list(
                session.scalars(
                    select(Job.id)
                    .where(Job.status == JobStatus.QUEUED, Job.created_at < cutoff)
                    .order_by(Job.id)
                )
            )
        self.enqueue(ids)
        return ids


# ------------------------------------------------------------------ worker side


@dataclass
class WorkerProcess:
    """The job wiring of one Celery worker process: database, file store, queue and backend
    (no migration: the API migrates on start).
    """

    settings: Settings
    engine: Engine
    sessions: sessionmaker
    store: FileStore
    backend: CeleryBackend
    #: the PI runner of this process (its warm processes, its engine client)
    runner: Runner

    @classmethod
    def connect(cls, settings: Settings, app: Celery) -> WorkerProcess:
        """Open the database and the file store of ``settings`` for the tasks of ``app``."""
        engine = make_engine(settings.db_url)
        sessions = make_sessionmaker(engine)
        queue = JobQueue(sessions, settings.lease_seconds)
        return cls(settings, engine, sessions, FileStore(settings.store_dir),
                   CeleryBackend(queue, settings, app), make_runner(settings))


class ProcessWiring:
    """Per-process ``WorkerProcess`` of a Celery app: made on first use in each process, so a
    forked pool process drops its parent's connections (unclosed: the parent's sockets) and makes
    its own. ``register`` attaches one to the app and resets its lock after a fork.
    """

    def __init__(self, app: Celery) -> None:
        self.app = app
        self.process: WorkerProcess | None = None
        self.pid: int | None = None
        self.lock = threading.Lock()

    def after_fork(self) -> None:
        """A pool process forked while the sweeper thread held the lock must not inherit it held."""
        self.lock = threading.Lock()

    def get(self) -> WorkerProcess:
        """This process's wiring, made on first use."""
        with self.lock:
            process = self.process
            if process is None or self.pid != os.getpid():
                if process is not None:  # the parent's sockets: not ours to close
                    process.engine.dispose(close=False)
                process = WorkerProcess.connect(self.app.pibench_settings, self.app)
                self.process, self.pid = process, os.getpid()
        return process


def worker_process(app: Celery) -> WorkerProcess:
    """The ``WorkerProcess`` of this process for ``app`` (see ``ProcessWiring``)."""
    return app.pibench_wiring.get()


def run_job(app: Celery, job_id: int) -> str:
    """Claim job ``job_id`` and run it: ``"finished"`` (outcome stored), ``"lost"`` (the lease was
    lost meanwhile: outcome dropped) or ``"skipped"`` (not queued: done, running elsewhere,
    cancelled).
    """
    process = worker_process(app)
    worker = make_worker(process.backend, process.sessions, process.store, process.settings,
                         process.runner, "celery")
    claims = worker.executor.claim(process.backend, worker.worker_id, job_id)
    if not claims:
        with process.sessions() as session:
            status = session.scalar(select(Job.status).where(Job.id == job_id))
        log.info("job %s skipped: %s", job_id, status or "unknown job")
        return "skipped"
    for claim in claims:  # a batching runner takes the run's other queued jobs along
        log.info("job %s (%s) attempt %s on %s", claim.job_id, claim.pi_program, claim.attempt,
                 worker.worker_id)
    if worker.executor.execute(claims, process.backend):
        log.info("job %s finished", job_id)
        return "finished"
    log.warning("job %s lost its lease meanwhile: outcome dropped", job_id)
    return "lost"


def sweep_loop(app: Celery, stop: threading.Event) -> None:
    """Every ``sweep_seconds`` until ``stop``: re-queue and re-send jobs whose lease expired, and
    re-send queued jobs the broker lost.
    """
    settings: Settings = app.pibench_settings
    while not stop.wait(settings.sweep_seconds):
        try:
            backend = worker_process(app).backend
            requeued = backend.sweep()
            if requeued:
                log.warning("re-queued job(s) %s: their worker stopped heartbeating", requeued)
            resent = backend.resend_lost(max(settings.lease_seconds, settings.sweep_seconds))
            if resent:
                log.warning("re-sent job(s) %s: queued, but not in the broker", resent)
        except Exception:  # database or broker unreachable: the next sweep tries again
            log.exception("sweep failed")


class SweeperStep(bootsteps.StartStopStep):
    """Runs ``sweep_loop`` in a thread of the worker's main process."""

    requires = {"celery.worker.components:Pool"}

    def __init__(self, worker, **kwargs) -> None:
        super().__init__(worker, **kwargs)
        self.stop_event = threading.Event()
        self.thread: threading.Thread | None = None

    def start(self, worker) -> None:
        """Start the sweeper thread with the worker."""
        self.thread = threading.Thread(target=sweep_loop, args=(worker.app, self.stop_event),
                                       name="pibench-sweeper", daemon=True)
        self.thread.start()

    def stop(self, worker) -> None:
        """Stop the sweeper thread (waits up to 10 s)."""
        self.stop_event.set()
        if self.thread is not None:
            self.thread.join(timeout=10)


def register(app: Celery) -> None:
    """Add the ``pibench.run_job`` task, the sweeper and the per-process wiring to ``app``."""
    celery_settings = app.pibench_celery_settings
    app.pibench_wiring = ProcessWiring(app)
    os.register_at_fork(after_in_child=app.pibench_wiring.after_fork)

    @app.task(
        name=RUN_JOB,
        shared=False,
        acks_late=True,
        autoretry_for=TRANSIENT,
        retry_backoff=True,
        retry_backoff_max=celery_settings.retry_backoff_max,
        retry_jitter=True,
        max_retries=celery_settings.max_retries,
    )
    def _run_job(job_id: int) -> str:
        return run_job(app, job_id)

    app.steps["worker"].add(SweeperStep)
