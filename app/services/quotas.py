"""Per-lab quotas: bytes of uploaded files (robots + run inputs) and runs per 24 hours.

Checked before an upload's body is read, with its ``Content-Length`` as the bytes it may add
(an upper bound: blobs the store already holds cost nothing more on disk but count for the lab).
"""

from __future__ import annotations

from datetime import timedelta

from sqlalchemy import func, select, union
from sqlalchemy.orm import Session

from app.core.config import Settings
from app.core.errors import TooLarge, TooManyRequests
from app.db.base import as_utc, utcnow
from app.db.models import Robot, RobotFile, Run, RunFile, StoredFile

DAY = timedelta(hours=24)


def lab_bytes(session: Session, lab_id: int) -> int:
    """Bytes of the distinct files the lab uploaded (its robots' files and its runs' inputs)."""
    robot_files = (
        select(RobotFile.file_id.label("file_id"))
        .join(Robot, Robot.id == RobotFile.robot_id)
        .where(Robot.lab_id == lab_id)
    )
    run_files = (select(RunFile.file_id.label("file_id")).join(Run, Run.id == RunFile.run_id)
                 .where(Run.lab_id == lab_id, RunFile.kind == "input"))
    ids = union(robot_files, run_files).subquery()
    total = session.scalar(
        select(func.sum(StoredFile.size)).where(StoredFile.id.in_(select(ids.c.file_id)))
    )
    return int(total or 0)


def check_upload(session: Session, settings: Settings, lab_id: int | None, incoming_bytes: int,
                 is_run: bool) -> None:
    """429 when the lab already has its runs of the last 24 h (``is_run``); 413 when the upload
    could take it over its byte quota. Rows without a lab (old data) are not limited.
    """
    if lab_id is None:
        return
    if is_run and settings.lab_runs_per_day:
        since = utcnow() - DAY
        recent = select(Run.created_at).where(Run.lab_id == lab_id, Run.created_at > since)
        count = session.scalar(select(func.count()).select_from(recent.subquery())) or 0
        if count >= settings.lab_runs_per_day:
            oldest = session.scalar(select(func.min(Run.created_at)).where(Run.lab_id == lab_id,
                                                                           Run.created_at > since))
            wait = (as_utc(oldest) + DAY - utcnow()).total_seconds() if oldest else 0.0
            raise TooManyRequests(f"the lab uploaded {count} runs in the last 24 h, its quota is "
                                  f"{settings.lab_runs_per_day}", retry_after=max(wait, 1.0),
                                  runs_per_day=settings.lab_runs_per_day)
    if settings.lab_quota_bytes:
        used = lab_bytes(session, lab_id)
        if used + incoming_bytes > settings.lab_quota_bytes:
            raise TooLarge(f"the lab's storage quota is {settings.lab_quota_bytes} bytes: it uses "
                           f"{used} and this upload may add {incoming_bytes}",
                           quota_bytes=settings.lab_quota_bytes, used_bytes=used)
