"""Offset pagination over a SQLAlchemy select."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sqlalchemy import Select, func, select
from sqlalchemy.orm import Session


@dataclass(frozen=True)
class Page:
    """One page of query results: the rows, the total count and the ``limit`` / ``offset`` used."""
    items: list[Any]
    total: int
    limit: int
    offset: int


def paginate(session: Session, stmt: Select, limit: int, offset: int) -> Page:
    """``limit`` rows of ``stmt`` from ``offset`` (stmt must carry its ORDER BY), with the total."""
    total = session.scalar(select(func.count()).select_from(stmt.order_by(None).subquery()))
    items = list(session.scalars(stmt.limit(limit).offset(offset)))
    return Page(items, int(total or 0), limit, offset)
