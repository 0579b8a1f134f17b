"""Page sessions: who a page is shown to, the local mode's automatic login, session cookies."""

from __future__ import annotations

from fastapi import Request
from fastapi.responses import Response

from app.api.auth import SESSION_COOKIE, current_principal, reader
from app.db.models import User
from app.services import accounts
from app.services.access import Principal

LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "[::1]"})
#: what the error page suggests for these statuses
PAGE_HINTS = {401: "Log in first (the link at the top right).",
              403: "This belongs to another lab, or needs a login with more rights."}


def on_loopback(request: Request) -> bool:
    """Whether the browser addressed this service by a loopback name (not a DNS-rebound one)."""
    host = request.headers.get("host", "")
    name = host.rsplit(":", 1)[0] if not host.endswith("]") else host
    return name in LOOPBACK_HOSTS


def page_principal(request: Request) -> Principal:
    """The page's viewer. In local mode a browser on a loopback address without a session gets
    one of the local admin (the single user); ``public_read`` off: anonymous viewers get 401.
    """
    principal = current_principal(request)
    runtime = request.app.state.runtime
    if (principal.via == "anonymous" and runtime.settings.auth_mode == "local"
            and runtime.local_admin is not None and on_loopback(request)):
        with runtime.sessions() as session:
            user = session.get(User, runtime.local_admin.user_id)
            cookie = accounts.start_session(session, runtime.settings, user)
            session.commit()
            principal = accounts.principal_for_session(session, cookie) or principal
        request.state.new_session = cookie
        request.state.principal = principal
    return reader(request, principal)


def set_session_cookie(request: Request, response: Response, cookie: str) -> None:
    """Set the session cookie on ``response``: HttpOnly, SameSite=Lax, Secure over HTTPS, for
    ``session_hours``.
    """
    hours = request.app.state.runtime.settings.session_hours
    response.set_cookie(SESSION_COOKIE, cookie, max_age=int(hours * 3600), httponly=True,
                        samesite="lax", secure=request.url.scheme == "https", path="/")


def set_new_session_cookie(request: Request, response: Response) -> Response:
    """Give the browser the session ``page_principal`` opened for it, if any."""
    cookie = getattr(request.state, "new_session", None)
    if cookie:
        set_session_cookie(request, response, cookie)
    return response
