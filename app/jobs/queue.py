"""The job queue in SQL: leases, heartbeats, idempotent completion, a sweeper for lost leases.

Every transition is one guarded ``UPDATE`` (``WHERE status = ... AND lease_owner = token``), so
two workers can never both own a job and results are stored by the attempt that holds the lease
only; a ``(job_id, pi_name)`` unique key makes each PI value of a job unique in the database.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass, field
from datetime import timedelta

from sqlalchemy import select, update
from sqlalchemy.orm import sessionmaker

from app.db.base import utcnow
from app.db.models import Job, Result, RunFile
from app.services.files import register_blob
from app.storage.filestore import Blob

ACTIVE = ("queued", "running")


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
        pick = select(Job.id).where(Job.status == "queued")
        if job_id is not None:
            pick = pick.where(Job.id == job_id)
        pick = pick.order_by(Job.id).limit(1).with_for_update(skip_locked=True).scalar_subquery()
        now = utcnow()
        token = f"{worker_id}/{uuid.uuid4().hex[:12]}"
        stmt = (update(Job).where(Job.id == pick, Job.status == "queued")
                .values(status="running", attempts=Job.attempts + 1, lease_owner=token,
                        lease_expires_at=now + self.lease, heartbeat_at=now, started_at=now,
                        finished_at=None, exit_code=None, error=None)
                .returning(Job.id, Job.run_id, Job.pi_program, Job.attempts)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            row = session.execute(stmt).first()
        if row is None:
            return None
        return Claim(row.id, row.run_id, row.pi_program, row.attempts, token)

    def heartbeat(self, claim: Claim) -> bool:
        """Extend the lease; False when the job was cancelled or the lease was lost."""
        now = utcnow()
        stmt = (update(Job).where(Job.id == claim.job_id, Job.status == "running",
                                  Job.lease_owner == claim.token)
                .values(heartbeat_at=now, lease_expires_at=now + self.lease)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            return session.execute(stmt).rowcount == 1

    def finish(self, claim: Claim, outcome: JobOutcome) -> bool:
        """Record the outcome (results and output files on success) if the lease still holds."""
        status = "succeeded" if outcome.error is None else "failed"
        return self._finish(claim, outcome, status)

    def _finish(self, claim: Claim, outcome: JobOutcome, status: str) -> bool:
        stmt = (
            update(Job)
            .where(Job.id == claim.job_id, Job.status == "running", Job.lease_owner == claim.token)
            .values(
                status=status,
                finished_at=utcnow(),
                lease_owner=None,
                lease_expires_at=None,
                exit_code=outcome.exit_code,
                log=outcome.log,
                error=outcome.error,
                runner=outcome.runner,
                program=outcome.program,
                program_version=outcome.program_version,
            )
            .execution_options(synchronize_session=False)
        )
        with self.sessions.begin() as session:  # the guarded UPDATE first: it takes the lock
            if session.execute(stmt).rowcount != 1:
                session.execute(self._cancelled_log(claim, outcome))
                return False
            for name, doc in outcome.pis.items():
                session.add(Result(run_id=claim.run_id, job_id=claim.job_id, pi_name=name,
                                   pi_program=claim.pi_program, pi_type=doc["type"], value=doc))
            for name, blob in outcome.files:
                session.add(RunFile(run_id=claim.run_id, job_id=claim.job_id, name=name,
                                    kind="output", file=register_blob(session, blob, name)))
        return True

    @staticmethod
    def _cancelled_log(claim: Claim, outcome: JobOutcome):
        """Keep the log (and exit code) of the attempt a cancel stopped; no results."""
        return (update(Job).where(Job.id == claim.job_id, Job.status == "cancelled",
                                  Job.lease_owner == claim.token)
                .values(lease_owner=None, exit_code=outcome.exit_code, log=outcome.log,
                        error=outcome.error, runner=outcome.runner, program=outcome.program,
                        program_version=outcome.program_version)
                .execution_options(synchronize_session=False))

    def sweep(self) -> list[int]:
        """Re-queue running jobs whose lease expired (or fail them after ``max_attempts``)."""
        now = utcnow()
        expired = (Job.status == "running", Job.lease_expires_at < now)
        lost = "lease expired: the worker stopped heartbeating"
        requeue = (update(Job).where(*expired, Job.attempts < Job.max_attempts)
                   .values(status="queued", lease_owner=None, lease_expires_at=None, error=lost)
                   .returning(Job.id).execution_options(synchronize_session=False))
        give_up = (
            update(Job)
            .where(*expired, Job.attempts >= Job.max_attempts)
            .values(
                status="failed",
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
        stmt = (update(Job).where(Job.id == job_id, Job.status.in_(ACTIVE))
                .values(status="cancelled", finished_at=utcnow(), lease_expires_at=None)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            return session.execute(stmt).rowcount == 1

    def retry(self, job_id: int) -> bool:
        """Queue a failed or cancelled job again with a fresh attempt budget."""
        stmt = (update(Job).where(Job.id == job_id, Job.status.in_(("failed", "cancelled")))
                .values(status="queued", attempts=0, error=None, exit_code=None, finished_at=None,
                        started_at=None, lease_owner=None)
                .execution_options(synchronize_session=False))
        with self.sessions.begin() as session:
            return session.execute(stmt).rowcount == 1
