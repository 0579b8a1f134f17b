"""``/health``: liveness and database reachability, for load balancers and compose checks."""

from __future__ import annotations

from fastapi import APIRouter
from sqlalchemy import text

from app.api.deps import RuntimeDep, SessionDep

router = APIRouter(tags=["health"])


@router.get("/health")
def health(session: SessionDep, runtime: RuntimeDep) -> dict:
    """Liveness + database reachability."""
    session.execute(text("SELECT 1"))
    return {"status": "ok", "database": session.get_bind().dialect.name,
            "runner": runtime.settings.runner, "job_backend": type(runtime.backend).__name__}
