"""Errors the service layers raise; the API maps each to its HTTP status (never a 500)."""

from __future__ import annotations

from typing import Any


class ServiceError(Exception):
    """Base: ``message`` for people, ``detail`` (JSON-ready) for programs."""

    status_code = 400
    #: extra response headers (e.g. ``WWW-Authenticate``, ``Retry-After``)
    headers: dict[str, str] | None = None

    def __init__(self, message: str, **detail: Any) -> None:
        super().__init__(message)
        self.message = message
        self.detail = detail

    def to_dict(self) -> dict[str, Any]:
        """The error body: ``message`` and the detail fields (file, field, ...)."""
        return {"message": self.message, **self.detail}

    def __reduce__(self):
        """Picklable with its detail (raised in a parse worker process, re-raised in the server)."""
        return _rebuild, (type(self), self.message, self.detail)


def _rebuild(kind: type[ServiceError], message: str, detail: dict[str, Any]) -> ServiceError:
    return kind(message, **detail)


class NotFound(ServiceError):
    """404: the named resource does not exist or the caller may not see it."""
    status_code = 404


class Invalid(ServiceError):
    """Bad input (names the file/row/column/key where known)."""

    status_code = 422


class TooLarge(ServiceError):
    """413: an upload or a request body beyond the configured limits."""
    status_code = 413


class Conflict(ServiceError):
    """409: the request contradicts the current state (a duplicate name, a finished job)."""
    status_code = 409


class Unavailable(ServiceError):
    """The service cannot store anything now (read-only or full store, database read-only)."""

    status_code = 503


class Unauthorized(ServiceError):
    """No credentials, or unknown, revoked or expired ones."""

    status_code = 401
    headers = {"WWW-Authenticate": "Bearer"}


class Forbidden(ServiceError):
    """Known caller, not allowed: scope too small, another lab's data, a foreign Origin, no CSRF
    token.
    """

    status_code = 403


class TooManyRequests(ServiceError):
    """A rate limit or a per-day quota; ``retry_after`` in seconds."""

    status_code = 429

    def __init__(self, message: str, retry_after: float, **detail: Any) -> None:
        super().__init__(message, retry_after=round(retry_after, 1), **detail)
        self.headers = {"Retry-After": str(max(1, int(retry_after + 0.999)))}
