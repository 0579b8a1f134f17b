"""The job queue in SQL: leases, heartbeats, idempotent completion, a sweeper for lost leases.

Every transition is one guarded ``UPDATE`` (``WHERE status = ... AND lease_owner = token``), so
two workers can never both own a job and results are stored by the attempt that holds the lease
only; a ``(job_id, pi_name)`` unique key makes each PI value of a job unique in the database.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass, field
from datetime import timedelta

from sqlalchemy import insert, select, update
from sqlalchemy.orm import sessionmaker

from app.db.base import utcnow
from app.db.models import ACTIVE_STATUSES, Job, JobStatus, Result, RunFile
from app.storage.files import register_blobs
from app.storage.filestore import Blob


@dataclass(frozen=True)
class Claim:
    """A job leased by one worker for one attempt; ``token`` identifies the lease."""

    job_id: int
    run_id: int
    pi_program: str
    attempt: int
    token: str


@dataclass
class JobOutcome:
    """What a runner produced. ``error`` None means success."""

    runner: str
    program: str
    program_version: str | None
    exit_code: int | None
    log: str
    error: str | None = None
    pis: dict[str, dict] = field(default_factory=dict)
    files: list[tuple[str, Blob]] = field(default_factory=list)


class JobQueue:
    """The job queue in the database: claims with leases (``SELECT ... FOR UPDATE SKIP LOCKED`` on
    PostgreSQL), heartbeats, outcomes, sweeps of expired leases.
    """
    def __init__(self, sessions: sessionmaker, lease_seconds: float) -> None:
        self.sessions = sessions
        self.lease = timedelta(seconds=lease_seconds)

    def claim(self, worker_id: str, job_id: int | None = None) -> Claim | None:
        """Lease the oldest queued job (or ``job_id`` if still queued); None when there is none."""
        claims = self._lease(Job.id == self._pick(Job.id, job_id), worker_id)
        return claims[0] if claims else None

    def claim_run(self, worker_id: str, job_id: int | None = None) -> list[Claim]:
        """Lease, in one statement and under one token, every queued job of the run of the oldest
        queued job (or of ``job_id`` if still queued), for a runner that runs a run's programs
        together; in job order, [] when there is none.
        """
        return self._lease(Job.run_id == self._pick(Job.run_id, job_id), worker_id)

    @staticmethod
    def _pick(column, job_id: int | None):
        """``column`` of the oldest queued job (or of ``job_id`` if queued), locked rows skipped."""
        pick = select(column).where(Job.status == JobStatus.QUEUED)
        if job_id is not None:
            pick = pick.where(Job.id == job_id)
        return pick.order_by(Job.id).limit(1).with_for_update(skip_locked=True).scalar_subquery()

    def _lease(self, which, worker_id: str) -> list[Claim]:
        """Lease the queued jobs ``which`` selects, in one guarded ``UPDATE``, under one token."""
        now = utcnow()
        token = f"{worker_id}/{uuid.uuid4().hex[:12]}"
        stmt = (update(Job).where(which, Job.status == JobStatus.QUEUED)
                .values(status=JobStatus.RUNNING, attempts=Job.attempts + 1, lease_owner=token,
                        lease_expires_at=now + self.lease, heartbeat_at=now, started_at=now,
                        finished_at=None, exit_code=None, error=None)
                .returning(Job.id, Job.run_id, Job.pi_program, Job.attempts)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            rows = sorted(session.execute(stmt).all(), key=lambda row: row.id)
        return [Claim(row.id, row.run_id, row.pi_program, row.attempts, token) for row in rows]

    def heartbeat(self, claim: Claim) -> bool:
        """Extend the lease; False when the job was cancelled or the lease was lost."""
        now = utcnow()
        stmt = (update(Job).where(Job.id == claim.job_id, Job.status == JobStatus.RUNNING,
                                  Job.lease_owner == claim.token)
                .values(heartbeat_at=now, lease_expires_at=now + self.lease)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            return session.execute(stmt).rowcount == 1

    def finish(self, claim: Claim, outcome: JobOutcome) -> bool:
        """Record the outcome (results and output files on success) if the lease still holds."""
        status = JobStatus.SUCCEEDED if outcome.error is None else JobStatus.FAILED
        return self._finish(claim, outcome, status)

    def _finish(self, claim: Claim, outcome: JobOutcome, status: str) -> bool:
        now = utcnow()
        stmt = (update(Job).where(Job.id == claim.job_id, Job.status == JobStatus.RUNNING,
                                  Job.lease_owner == claim.token)
                .values(status=status, finished_at=now, lease_owner=None, lease_expires_at=None,
                        exit_code=outcome.exit_code, log=outcome.log, error=outcome.error,
                        runner=outcome.runner, program=outcome.program,
                        program_version=outcome.program_version)
                .execution_options(synchronize_session=False))
        # the rows are made before the transaction: it only writes
        results = [dict(run_id=claim.run_id, job_id=claim.job_id, pi_name=name,
                        pi_program=claim.pi_program, pi_type=doc["type"], value=doc, created_at=now)
                   for name, doc in outcome.pis.items()]
        with self.sessions.begin() as session:  # the guarded UPDATE first: it takes the lock
            if session.execute(stmt).rowcount != 1:
                session.execute(self._cancelled_log(claim, outcome))
                return False
            # a few statements whatever the number of PIs and files (SQLite has one writer)
            if results:
                session.execute(insert(Result), results)
            file_ids = register_blobs(session, outcome.files)
            if outcome.files:
                session.execute(insert(RunFile), [
                    dict(run_id=claim.run_id, job_id=claim.job_id, name=name, kind="output",
                         file_id=file_ids[blob.sha256]) for name, blob in outcome.files])
        return True

    @staticmethod
    def _cancelled_log(claim: Claim, outcome: JobOutcome):
        """Keep the log (and exit code) of the attempt a cancel stopped; no results."""
        return (update(Job).where(Job.id == claim.job_id, Job.status == JobStatus.CANCELLED,
                                  Job.lease_owner == claim.token)
                .values(lease_owner=None, exit_code=outcome.exit_code, log=outcome.log,
                        error=outcome.error, runner=outcome.runner, program=outcome.program,
                        program_version=outcome.program_version)
                .execution_options(synchronize_session=False))

    def sweep(self) -> list[int]:
        """Re-queue running jobs whose lease expired (or fail them after ``max_attempts``)."""
        now = utcnow()
        expired = (Job.status == JobStatus.RUNNING, Job.lease_expires_at < now)
        lost = "lease expired: the worker stopped heartbeating"
        requeue = (
            update(Job)
            .where(*expired, Job.attempts < Job.max_attempts)
            .values(status=JobStatus.QUEUED, lease_owner=None, lease_expires_at=None, error=lost)
            .returning(Job.id)
            .execution_options(synchronize_session=False)
        )
        give_up = (
            update(Job)
            .where(*expired, Job.attempts >= Job.max_attempts)
            .values(
                status=JobStatus.FAILED,
                lease_owner=None,
                lease_expires_at=None,
                finished_at=now,
                error=f"{lost}; no attempts left",
            )
            .execution_options(synchronize_session=False)
        )
        with self.sessions.begin() as session:
            ids = list(session.scalars(requeue))
            session.execute(give_up)
        return ids

    def cancel(self, job_id: int) -> bool:
        """Cancel a queued or running job (a running one is stopped at its next heartbeat). The
        lease owner stays recorded until that attempt reports, so its log is kept.
        """
        stmt = (update(Job).where(Job.id == job_id, Job.status.in_(ACTIVE_STATUSES))
                .values(status=JobStatus.CANCELLED, finished_at=utcnow(), lease_expires_at=None)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            return session.execute(stmt).rowcount == 1

    def retry(self, job_id: int) -> bool:
        """Queue a failed or cancelled job again with a fresh attempt budget."""
        stmt = (
            update(Job)
            .where(Job.id == job_id, Job.status.in_((JobStatus.FAILED, JobStatus.CANCELLED)))
            .values(
                status=JobStatus.QUEUED,
                attempts=0,
                error=None,
                exit_code=None,
                finished_at=None,
                started_at=None,
                lease_owner=None,
            )
            .execution_options(synchronize_session=False)
        )
        with self.sessions.begin() as session:
            return session.execute(stmt).rowcount == 1
