"""Jobs seen from the API: inspect, retry, cancel."""

from __future__ import annotations

from sqlalchemy.orm import Session

from app.core.errors import Conflict
from app.services.lookup import get_or_not_found
from app.db.models import Job
from app.jobs.backend import JobBackend


def get_job(session: Session, job_id: int) -> Job:
    return get_or_not_found(session, Job, job_id, "job")


def retry_job(session: Session, backend: JobBackend, job_id: int) -> Job:
    job = get_job(session, job_id)
    if not backend.queue.retry(job_id):
        raise Conflict(f"job {job_id} is {job.status}: only failed or cancelled jobs can be retried",
                       job_id=job_id, status=job.status)
    backend.enqueue([job_id])
    session.refresh(job)
    return job


def cancel_job(session: Session, backend: JobBackend, job_id: int) -> Job:
    job = get_job(session, job_id)
    if not backend.queue.cancel(job_id):
        raise Conflict(f"job {job_id} is {job.status}: only queued or running jobs can be cancelled",
                       job_id=job_id, status=job.status)
    session.refresh(job)
    return job
