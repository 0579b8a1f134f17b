"""``/api/v1/jobs``: one PI job's state, and retrying or cancelling it."""

from __future__ import annotations

from fastapi import APIRouter

from app.api.auth import ReaderDep, WriterDep
from app.api.deps import RuntimeDep, SessionDep
from app.schemas.resources import JobOut
from app.services import jobs as service
from app.services.access import readable_job

router = APIRouter(prefix="/jobs", tags=["jobs"])


@router.get("/{job_id}", response_model=JobOut)
def read_job(job_id: int, session: SessionDep, principal: ReaderDep):
    """Status, timings, exit code, logs, the exact program/image and its version or digest."""
    return JobOut.model_validate(readable_job(session, principal, job_id))


@router.post("/{job_id}/retry", response_model=JobOut)
def retry(job_id: int, session: SessionDep, runtime: RuntimeDep, principal: WriterDep):
    """Queue a failed or cancelled job again (its lab or an admin); 409 when it is queued or
    running.
    """
    return JobOut.model_validate(service.retry_job(session, runtime.backend, principal, job_id))


@router.post("/{job_id}/cancel", response_model=JobOut)
def cancel(job_id: int, session: SessionDep, runtime: RuntimeDep, principal: WriterDep):
    """Cancel a queued or running job (its lab or an admin); 409 when it has finished."""
    return JobOut.model_validate(service.cancel_job(session, runtime.backend, principal, job_id))
