"""FastAPI dependencies: the process runtime, a database session per request, pagination."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Query, Request
from sqlalchemy.orm import Session

from app.runtime import Runtime
from app.services.lookup import MAX_DB_INT

PAGE_LIMIT_MAX = 500


def get_runtime(request: Request) -> Runtime:
    """FastAPI dependency: the process's ``Runtime`` (settings, database, store, job backend)."""
    return request.app.state.runtime


def get_session(runtime: Annotated[Runtime, Depends(get_runtime)]) -> Iterator[Session]:
    """FastAPI dependency: one database session per request, closed afterwards."""
    with runtime.sessions() as session:
        yield session


@dataclass(frozen=True)
class PageParams:
    """The ``limit`` / ``offset`` query parameters of a list endpoint."""
    limit: int
    offset: int


def page_params(limit: Annotated[int, Query(ge=1, le=PAGE_LIMIT_MAX)] = 50,
                offset: Annotated[int, Query(ge=0, le=MAX_DB_INT)] = 0) -> PageParams:
    """FastAPI dependency: validated ``limit`` (1 to ``PAGE_LIMIT_MAX``) and ``offset``."""
    return PageParams(limit, offset)


RuntimeDep = Annotated[Runtime, Depends(get_runtime)]
SessionDep = Annotated[Session, Depends(get_session)]
PageDep = Annotated[PageParams, Depends(page_params)]


def upload_bytes(request: Request, runtime: Runtime) -> int:
    """Bytes an upload may add: its ``Content-Length``, else the request size limit."""
    length = request.headers.get("content-length", "")
    return int(length) if length.isdigit() else runtime.settings.max_request_bytes
