"""The worker loop: sweep expired leases (and orphaned job dirs) now and then, claim a job,
execute it, repeat.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import time

from sqlalchemy.orm import sessionmaker

from app.core.config import Settings
from app.jobs.backend import JobBackend
from app.jobs.executor import JobExecutor
from app.jobs.runners import Runner
from app.storage.filestore import FileStore

log = logging.getLogger("pibench.worker")


def worker_name(suffix: str = "") -> str:
    """A worker id unique across hosts and processes."""
    return f"{socket.gethostname()}:{os.getpid()}{':' + suffix if suffix else ''}"


class Worker:
    """Claims jobs from the backend and executes them, sweeping expired leases and orphaned work
    folders now and then.
    """
    def __init__(self, backend: JobBackend, executor: JobExecutor, worker_id: str,
                 poll_seconds: float, sweep_seconds: float) -> None:
        self.backend, self.executor, self.worker_id = backend, executor, worker_id
        self.poll_seconds, self.sweep_seconds = poll_seconds, sweep_seconds

    def run_once(self) -> bool:
        """Claim and execute one job (or one run's jobs, see ``JobExecutor.claim``); False when none
        was queued.
        """
        claims = self.executor.claim(self.backend, self.worker_id)
        if not claims:
            return False
        for claim in claims:
            log.info("job %s (%s) attempt %s", claim.job_id, claim.pi_program, claim.attempt)
        self.executor.execute(claims, self.backend)
        return True

    def run(self, stop: threading.Event) -> None:
        """Work until ``stop`` is set: claim and execute jobs, wait for new ones when none is
        queued.
        """
        last_sweep = float("-inf")
        while not stop.is_set():
            try:
                if time.monotonic() - last_sweep >= self.sweep_seconds:
                    self.backend.sweep()
                    self.executor.remove_orphans()
                    last_sweep = time.monotonic()
                if not self.run_once():
                    self.backend.wait(self.poll_seconds)
            except Exception:  # database down or similar: log, back off, keep serving
                log.exception("worker loop error")
                stop.wait(self.poll_seconds)


def make_worker(backend: JobBackend, sessions: sessionmaker, store: FileStore, settings: Settings,
                runner: Runner, suffix: str = "") -> Worker:
    """A job worker of this process on ``backend``: ``runner`` (the process's, shared by its
    workers) behind a ``JobExecutor`` (worker name: host, pid and ``suffix``).
    """
    executor = JobExecutor(sessions, store, settings, runner)
    return Worker(backend, executor, worker_name(suffix), settings.poll_seconds,
                  settings.sweep_seconds)
