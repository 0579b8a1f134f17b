from __future__ import annotations

from fastapi import APIRouter

from app.api.deps import RuntimeDep, SessionDep
from app.schemas.resources import JobOut
from app.services import jobs as service

router = APIRouter(prefix="/jobs", tags=["jobs"])


@router.get("/{job_id}", response_model=JobOut)
def read_job(job_id: int, session: SessionDep):
    """Status, timings, exit code, logs, the exact program/image and its version or digest."""
    return JobOut.model_validate(service.get_job(session, job_id))


@router.post("/{job_id}/retry", response_model=JobOut)
def retry(job_id: int, session: SessionDep, runtime: RuntimeDep):
    return JobOut.model_validate(service.retry_job(session, runtime.backend, job_id))


@router.post("/{job_id}/cancel", response_model=JobOut)
def cancel(job_id: int, session: SessionDep, runtime: RuntimeDep):
    return JobOut.model_validate(service.cancel_job(session, runtime.backend, job_id))
