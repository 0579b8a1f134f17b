"""Blob registration: one ``files`` row per sha256, shared by every robot/run that uses it."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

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
