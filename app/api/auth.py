"""Authentication of requests: API tokens, page sessions (+ CSRF), the local single-user mode.

* ``Authorization: Bearer <token>``: the token's user, lab and scope.
* the ``pibench_session`` cookie of a page login: its user; every state-changing request must
  carry the session's CSRF token in ``X-CSRF-Token`` (the pages' scripts send it).
* neither, in local mode (``PIBENCH_AUTH=local``): non-browser clients (no ``Origin`` or
  ``Sec-Fetch-*`` header) act as the local admin; browsers get a page session (app.web.routes).
* else anonymous: reads of published data (when ``public_read``), nothing else.

``WriteGuard`` checks every state-changing request before its body is read: same-origin
``Origin``, a known caller with scope ``write``, the CSRF token of a session, the write rate.
Route dependencies then check finer scopes (``AdminDep``) and ownership (app.services.access).
"""

from __future__ import annotations

import hmac
import json
from collections.abc import Mapping
from typing import Annotated
from urllib.parse import urlsplit

from fastapi import Depends, Request
from starlette.concurrency import run_in_threadpool

from app.core.config import Settings
from app.core.errors import Forbidden, ServiceError, TooManyRequests, Unauthorized
from app.runtime import Runtime
from app.services import accounts
from app.services.access import ANONYMOUS, Principal

SESSION_COOKIE = "pibench_session"
CSRF_HEADER = "x-csrf-token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})
#: state-changing page routes that check origin and CSRF themselves (plain HTML forms)
SELF_CHECKED = frozenset({"/login", "/logout"})
TOKEN_HINT = "send 'Authorization: Bearer <token>' (see docs/service.md, Accounts and access)"


def from_browser(headers: Mapping[str, str]) -> bool:
    """Browsers send ``Origin`` on every POST and ``Sec-Fetch-Site`` on every request."""
    return "origin" in headers or "sec-fetch-site" in headers or "sec-fetch-mode" in headers


def resolve_principal(runtime: Runtime, headers: Mapping[str, str],
                      cookies: Mapping[str, str]) -> Principal:
    """Who sends a request with these headers (401 for a bad or revoked token)."""
    header = headers.get("authorization")
    if header is not None:
        scheme, _, secret = header.partition(" ")
        if scheme.lower() != "bearer" or not secret.strip():
            raise Unauthorized("the Authorization header must read 'Bearer <token>'")
        with runtime.sessions() as session:
            principal = accounts.principal_for_token(session, secret.strip())
        if principal is None:
            raise Unauthorized("unknown or revoked API token")
        return principal
    cookie = cookies.get(SESSION_COOKIE)
    if cookie:
        with runtime.sessions() as session:
            principal = accounts.principal_for_session(session, cookie)
        if principal is not None:
            return principal
    if runtime.local_admin and runtime.settings.auth_mode == "local" and not from_browser(headers):
        return runtime.local_admin.principal
    return ANONYMOUS


def check_origin(headers: Mapping[str, str], settings: Settings) -> None:
    """403 unless the request's ``Origin`` (else ``Referer``) is this service or a trusted one."""
    origin = headers.get("origin") or headers.get("referer")
    if origin is None:
        return  # not sent by a browser on a cross-site request
    parts = urlsplit(origin)
    own = headers.get("host", "")
    trusted = {urlsplit(o).netloc for o in settings.trusted_origins}
    if origin == "null" or (parts.netloc != own and parts.netloc not in trusted):
        raise Forbidden(f"cross-site request refused: Origin {origin!r} is not this service "
                        f"({own}); add it to PIBENCH_TRUSTED_ORIGINS if it is a front end of it")


def check_csrf(principal: Principal, sent: str | None) -> None:
    """A page session's state-changing request must carry the session's CSRF token."""
    if principal.via != "session":
        return
    if not sent or not hmac.compare_digest(sent, principal.csrf or ""):
        raise Forbidden("missing or wrong CSRF token: reload the page and try again "
                        f"(scripts send the page's csrf-token in {CSRF_HEADER})")


def require_scope(principal: Principal, scope: str) -> Principal:
    """``principal`` if it may act with ``scope`` (read < write < admin); 401 for an anonymous
    caller, 403 for a too narrow token or role.
    """
    if principal.via == "anonymous":
        raise Unauthorized(f"this needs a login or an API token: {TOKEN_HINT}")
    if not principal.allows(scope):
        raise Forbidden(f"this needs scope {scope!r}; the caller has {principal.scope!r}",
                        scope=principal.scope)
    return principal


def guard_write(
    runtime: Runtime, headers: Mapping[str, str], cookies: Mapping[str, str]
) -> Principal:
    """The checks of a state-changing request (see the module docstring)."""
    check_origin(headers, runtime.settings)
    principal = require_scope(resolve_principal(runtime, headers, cookies), "write")
    check_csrf(principal, headers.get(CSRF_HEADER))
    wait = runtime.write_limiter.hit(principal.rate_key)
    if wait > 0:
        raise TooManyRequests(f"write rate limit: {runtime.settings.write_rate_per_minute:g} per "
                              f"minute (bursts of {runtime.settings.write_burst}); retry in "
                              f"{wait:.1f} s", retry_after=wait)
    return principal


class WriteGuard:
    """ASGI middleware: ``guard_write`` on every state-changing request, before its body."""

    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send):
        """ASGI entry: state-changing HTTP requests pass ``guard_write`` first; others go straight
        through.
        """
        if (scope["type"] != "http" or scope["method"] in SAFE_METHODS
                or scope["path"] in SELF_CHECKED):
            return await self.app(scope, receive, send)
        request = Request(scope)
        runtime = scope["app"].state.runtime
        try:
            principal = await run_in_threadpool(
                guard_write, runtime, request.headers, request.cookies
            )
        except ServiceError as exc:
            return await send_error(send, exc)
        scope.setdefault("state", {})["principal"] = principal
        await self.app(scope, receive, send)


async def send_error(send, exc: ServiceError) -> None:
    """The project's JSON error (``detail`` + ``error``) straight from middleware."""
    body = json.dumps({"detail": exc.message, "error": exc.to_dict()}).encode()
    headers = [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode())]
    headers += [(k.lower().encode(), v.encode()) for k, v in (exc.headers or {}).items()]
    await send({"type": "http.response.start", "status": exc.status_code, "headers": headers})
    await send({"type": "http.response.body", "body": body})


def current_principal(request: Request) -> Principal:
    """Who sends the request (token, session cookie, local mode or anonymous), resolved once per
    request and kept on ``request.state``.
    """
    principal = getattr(request.state, "principal", None)
    if principal is None:
        principal = resolve_principal(request.app.state.runtime, request.headers, request.cookies)
        request.state.principal = principal
    return principal


def reader(
    request: Request, principal: Annotated[Principal, Depends(current_principal)]
) -> Principal:
    """Anyone may read published data when ``public_read``; else a login or a token is needed."""
    if principal.via == "anonymous" and not request.app.state.runtime.settings.public_read:
        raise Unauthorized(f"this service publishes nothing anonymously: {TOKEN_HINT}")
    return principal


def writer(principal: Annotated[Principal, Depends(current_principal)]) -> Principal:
    """FastAPI dependency: the caller, if they may write (403/401 otherwise)."""
    return require_scope(principal, "write")


def admin(principal: Annotated[Principal, Depends(current_principal)]) -> Principal:
    """FastAPI dependency: the caller, if they are an admin (403/401 otherwise)."""
    return require_scope(principal, "admin")


ReaderDep = Annotated[Principal, Depends(reader)]
WriterDep = Annotated[Principal, Depends(writer)]
AdminDep = Annotated[Principal, Depends(admin)]
