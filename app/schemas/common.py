"""Shared response shapes: pages, errors, UTC timestamps."""

from __future__ import annotations

from datetime import datetime, timezone
from typing import Annotated, Any, Generic, TypeVar

from pydantic import BaseModel, BeforeValidator, ConfigDict


def _utc(value: Any) -> Any:
    if isinstance(value, datetime) and value.tzinfo is None:
        return value.replace(tzinfo=timezone.utc)
    return value


#: a timestamp, always with its UTC offset
UTCDateTime = Annotated[datetime, BeforeValidator(_utc)]

T = TypeVar("T")


class ORMModel(BaseModel):
    """Base of the answer models read from database rows (``from_attributes``)."""
    model_config = ConfigDict(from_attributes=True)


class Page(BaseModel, Generic[T]):
    """One page of a list: ``items``, the ``total`` count and the ``limit`` / ``offset`` used."""
    items: list[T]
    total: int
    limit: int
    offset: int

