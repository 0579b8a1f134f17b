"""Every error as the project's JSON error ``{"detail": message, "error": {...}}``.

Service errors and ``InputError`` keep their status (4xx); a store or database that cannot be
written (read-only, full) answers 503 with a message; a number too large for the database 422;
anything else 500 with a generic message (the traceback goes to the server log only).
"""

from __future__ import annotations

import errno
import logging

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse
from sqlalchemy.exc import OperationalError

from app.core.errors import ServiceError, Unavailable
from pi_algorithms.errors import InputError

log = logging.getLogger("pibench")
#: OS errors that mean "the store cannot take writes now", with the message the client gets
STORE_ERRNOS = {
    errno.EROFS: "the file store is read-only",
    errno.ENOSPC: "the file store is full",
    errno.EDQUOT: "the file store is over its quota",
    errno.EACCES: "the file store is not writable",
}
#: SQLite / PostgreSQL messages of a database that cannot take writes
DATABASE_UNAVAILABLE = ("readonly database", "read-only", "disk is full", "disk i/o error",
                        "no space left", "could not extend file")


def error_response(status: int, message: str, **detail) -> JSONResponse:
    """JSON error body ``{detail, error: {message, ...}}`` with HTTP status ``status``."""
    return JSONResponse({"detail": message, "error": {"message": message, **detail}}, status)


def unavailable(exc: BaseException) -> Unavailable | None:
    """The 503 for an OS or database error caused by an unwritable store or database, else None."""
    if isinstance(exc, OSError) and exc.errno in STORE_ERRNOS:
        return Unavailable(
            f"{STORE_ERRNOS[exc.errno]}: nothing was stored; try again later or tell the operator",
            reason=errno.errorcode[exc.errno],
        )
    if isinstance(exc, OperationalError) and any(
        m in str(exc.orig).lower() for m in DATABASE_UNAVAILABLE
    ):
        return Unavailable(
            "the database cannot take writes now (read-only or full): nothing was stored",
            reason="database",
        )
    return None


def install_error_handlers(app: FastAPI) -> None:
    """Register the handlers turning service, validation and unexpected errors into JSON."""
    @app.exception_handler(ServiceError)
    async def service_error(_request: Request, exc: ServiceError) -> JSONResponse:
        return JSONResponse({"detail": exc.message, "error": exc.to_dict()}, exc.status_code,
                            headers=exc.headers)

    @app.exception_handler(InputError)
    async def input_error(_request: Request, exc: InputError) -> JSONResponse:
        return JSONResponse({"detail": str(exc), "error": exc.to_dict()}, 422)

    @app.exception_handler(OverflowError)
    async def overflow(_request: Request, _exc: OverflowError) -> JSONResponse:
        return error_response(422, "a number in the request is out of range")

    @app.exception_handler(OSError)
    @app.exception_handler(OperationalError)
    async def store_error(request: Request, exc: Exception) -> JSONResponse:
        known = unavailable(exc)
        if known is None:
            return internal_error(request, exc)
        log.warning("%s %s: %s (%s)", request.method, request.url.path, known.message, exc)
        return JSONResponse({"detail": known.message, "error": known.to_dict()}, known.status_code)

    @app.exception_handler(Exception)
    async def unexpected(request: Request, exc: Exception) -> JSONResponse:
        return internal_error(request, exc)


def internal_error(request: Request, exc: Exception) -> JSONResponse:
    """500 for an unexpected exception: logged with its traceback; the body tells the caller it was
    logged, never the trace.
    """
    log.error("unexpected error on %s %s", request.method, request.url.path, exc_info=exc)
    return error_response(
        500, "internal error: the server could not answer this request; it is logged"
    )
