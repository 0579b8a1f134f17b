"""Fetch one row by primary key, or answer 404 naming what was asked for."""

from __future__ import annotations

from typing import TypeVar

from sqlalchemy.orm import Session

from app.core.errors import NotFound

Row = TypeVar("Row")
#: the largest id or offset a database integer holds (SQLite and PostgreSQL BIGINT: 64-bit signed)
MAX_DB_INT = 2**63 - 1


def in_db_range(key: int | str) -> bool:
    """Whether an integer ``key`` fits a database integer (strings always do)."""
    return not isinstance(key, int) or -MAX_DB_INT - 1 <= key <= MAX_DB_INT


def get_or_not_found(session: Session, model: type[Row], key: int | str, what: str) -> Row:
    """``session.get(model, key)``; ``NotFound`` ("<what> <key> does not exist", with a
    ``<what>_id`` detail) when there is no such row.
    """
    row = session.get(model, key) if in_db_range(key) else None
    if row is None:
        shown = repr(key) if isinstance(key, str) else key
        raise NotFound(f"{what} {shown} does not exist", **{f"{what}_id": key})
    return row
