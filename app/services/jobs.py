"""Jobs changed from the API: retry, cancel (audited; reading them: access.readable_job)."""

from __future__ import annotations

from sqlalchemy.orm import Session

from app.core.errors import Conflict
from app.db.models import Job
from app.jobs.backend import JobBackend
from app.services import audit
from app.services.access import Principal, writable_job


def retry_job(session: Session, backend: JobBackend, principal: Principal, job_id: int) -> Job:
    """Queue the job again (the caller must own its run); ``Conflict`` while it is queued or
    running.
    """
    job = writable_job(session, principal, job_id)
    if not backend.queue.retry(job_id):
        raise Conflict(
            f"job {job_id} is {job.status}: only failed or cancelled jobs can be retried",
            job_id=job_id,
            status=job.status,
        )
    audit.record(session, principal, "job.retry", "job", job_id, run_id=job.run_id)
    session.commit()
    backend.enqueue([job_id])
    session.refresh(job)
    return job


def cancel_job(session: Session, backend: JobBackend, principal: Principal, job_id: int) -> Job:
    """Cancel the job (the caller must own its run); ``Conflict`` once it has finished."""
    job = writable_job(session, principal, job_id)
    if not backend.queue.cancel(job_id):
        raise Conflict(
            f"job {job_id} is {job.status}: only queued or running jobs can be cancelled",
            job_id=job_id,
            status=job.status,
        )
    audit.record(session, principal, "job.cancel", "job", job_id, run_id=job.run_id)
    session.commit()
    session.refresh(job)
    return job
