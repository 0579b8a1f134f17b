"""Blob registration: one ``files`` row per sha256, shared by every robot/run that uses it."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.dialects.postgresql import insert as postgresql_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from app.db.base import utcnow
from app.db.models import StoredFile
from app.storage.filestore import Blob
from app.storage.names import media_type


def register_blob(session: Session, blob: Blob, name: str) -> StoredFile:
    """The ``files`` row of ``blob`` (created if new; safe against a concurrent insert)."""
    row = session.scalar(select(StoredFile).where(StoredFile.sha256 == blob.sha256))
    if row is not None:
        return row
    try:
        with session.begin_nested():
            row = StoredFile(sha256=blob.sha256, size=blob.size, media_type=media_type(name),
                             storage_key=blob.key)
            session.add(row)
    except IntegrityError:  # a concurrent insert won: its row
        row = session.scalars(select(StoredFile).where(StoredFile.sha256 == blob.sha256)).one()
    return row


def register_blobs(session: Session, named: list[tuple[str, Blob]]) -> dict[str, int]:
    """The ``files`` row id of each blob by sha256, creating the missing rows: three statements
    whatever the count (a job's result transaction stays short), safe against concurrent inserts.
    """
    shas = {blob.sha256 for _, blob in named}
    if not shas:
        return {}
    insert = postgresql_insert if session.get_bind().dialect.name == "postgresql" else sqlite_insert
    rows = select(StoredFile.sha256, StoredFile.id)
    ids = {sha: row_id for sha, row_id in session.execute(rows.where(StoredFile.sha256.in_(shas)))}
    new = {blob.sha256: dict(sha256=blob.sha256, size=blob.size, media_type=media_type(name),
                             storage_key=blob.key, created_at=utcnow())
           for name, blob in named if blob.sha256 not in ids}
    if new:
        session.execute(insert(StoredFile).values(list(new.values()))
                        .on_conflict_do_nothing(index_elements=["sha256"]))
        ids.update(session.execute(rows.where(StoredFile.sha256.in_(new))).all())
    return ids
