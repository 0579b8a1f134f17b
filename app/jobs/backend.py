"""Job backends: how workers learn that jobs are queued. The database holds the job state.

``JobBackend`` implements claim/heartbeat/complete/sweep on the SQL queue; a subclass decides
how ``enqueue`` reaches workers. ``EmbeddedBackend`` runs worker threads in this process and wakes
them on enqueue; ``PollingBackend`` only records (standalone ``pibench worker`` processes poll).
A Celery backend (``app.jobs.celery_backend``) sends job ids as tasks whose workers call
``claim(worker_id, job_id)`` and ``complete``.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence

from app.jobs.queue import Claim, JobOutcome, JobQueue


class JobBackend:
    """How jobs reach workers: the database queue plus a way to wake workers (embedded threads or
    Celery).
    """
    def __init__(self, queue: JobQueue) -> None:
        self.queue = queue
        #: called with the run id after a job of this process stored its outcome (e.g. to expire
        #: the cached views of that run at once instead of after their TTL)
        self.finished_listeners: list[Callable[[int], None]] = []

    def enqueue(self, job_ids: Sequence[int]) -> None:
        """Tell workers that these jobs (already ``queued`` in the database) are ready."""

    def claim(self, worker_id: str, job_id: int | None = None) -> Claim | None:
        """Lease a queued job for ``worker_id`` (see ``JobQueue.claim``)."""
        return self.queue.claim(worker_id, job_id)

    def claim_run(self, worker_id: str, job_id: int | None = None) -> list[Claim]:
        """Lease every queued job of one run (``JobQueue.claim_run``)."""
        return self.queue.claim_run(worker_id, job_id)

    def heartbeat(self, claim: Claim) -> bool:
        """Extend the lease of ``claim``; False once the lease was lost."""
        return self.queue.heartbeat(claim)

    def complete(self, claim: Claim, outcome: JobOutcome) -> bool:
        """Store the outcome of ``claim`` and tell the finished listeners; False if the lease was
        lost first.
        """
        stored = self.queue.finish(claim, outcome)
        for listener in self.finished_listeners:
            listener(claim.run_id)
        return stored

    def sweep(self) -> list[int]:
        """Re-queue jobs with expired leases and enqueue them again."""
        ids = self.queue.sweep()
        if ids:
            self.enqueue(ids)
        return ids

    def wait(self, timeout: float) -> None:
        """Block until work may be available (at most ``timeout`` s)."""
        threading.Event().wait(timeout)

    def start(self) -> None:
        """Start in-process workers, if any."""

    def stop(self) -> None:
        """Stop in-process workers, if any (the running job finishes first)."""


class PollingBackend(JobBackend):
    """No in-process workers: standalone workers poll the database."""


class EmbeddedBackend(JobBackend):
    """``workers`` threads in this process, each running ``worker_factory(backend).run(stop)``."""

    def __init__(self, queue: JobQueue, worker_factory, workers: int = 1) -> None:
        super().__init__(queue)
        self.worker_factory = worker_factory
        self.workers = workers
        self._wake = threading.Condition()
        self._pending = 0
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []

    def enqueue(self, job_ids: Sequence[int]) -> None:
        """Wake the embedded workers for ``job_ids``."""
        with self._wake:
            self._pending += len(job_ids)
            self._wake.notify_all()

    def wait(self, timeout: float) -> None:
        """Block until a job is announced, the backend stops, or ``timeout`` s pass."""
        with self._wake:
            if self._pending == 0 and not self._stop.is_set():
                self._wake.wait(timeout)
            self._pending = max(0, self._pending - 1)

    def start(self) -> None:
        """Start the ``workers`` worker threads."""
        for i in range(self.workers):
            worker = self.worker_factory(self, f"embedded-{i}")
            thread = threading.Thread(target=worker.run, args=(self._stop,), daemon=True,
                                      name=f"pibench-worker-{i}")
            thread.start()
            self._threads.append(thread)

    def stop(self) -> None:
        """Stop the worker threads and wait for them (a running job finishes first)."""
        self._stop.set()
        with self._wake:
            self._wake.notify_all()
        for thread in self._threads:
            thread.join()
        self._threads.clear()
