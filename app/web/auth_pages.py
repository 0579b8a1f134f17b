"""``/login`` and ``/logout``: plain HTML forms (work without scripts), CSRF-protected.

The login form carries a token that must equal a cookie set with the form (double submit:
another site can neither read the cookie nor the form); the logout form carries the session's
CSRF token. Both refuse a foreign ``Origin`` and count against the caller's write rate.
"""

from __future__ import annotations

import hmac
import secrets

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from starlette.concurrency import run_in_threadpool

from app.api.auth import SESSION_COOKIE, check_origin
from app.core.errors import Forbidden, ServiceError, TooManyRequests
from app.services import accounts
from app.web.routes import page
from app.web.sessions import set_session_cookie

LOGIN_CSRF_COOKIE = "pibench_login_csrf"
MAX_FIELD = 200

router = APIRouter(include_in_schema=False)


def _next_path(value: str | None) -> str:
    """Where to go after login: a path of this site only (no open redirect)."""
    if value and value.startswith("/") and not value.startswith("//") and "\\" not in value:
        return value
    return "/"


def _login_form(request: Request, status_code: int = 200, message: str | None = None,
                username: str = "", next_path: str = "/") -> HTMLResponse:
    token = secrets.token_urlsafe(32)
    response = page(request, "login.html", status_code=status_code, message=message,
                    username=username, csrf_token=token, next_path=next_path)
    response.set_cookie(LOGIN_CSRF_COOKIE, token, httponly=True, samesite="strict", path="/login",
                        secure=request.url.scheme == "https")
    return response


@router.get("/login", name="web_login", response_class=HTMLResponse)
def login_page(request: Request, next: str | None = None):
    """The login form; after logging in the browser goes to ``next`` (a local path)."""
    return _login_form(request, next_path=_next_path(next))


async def _form(request: Request) -> dict[str, str]:
    form = await request.form(max_files=0, max_fields=10)
    return {key: value[:MAX_FIELD] for key, value in form.items() if isinstance(value, str)}


def _refuse(exc: ServiceError) -> HTMLResponse:
    return HTMLResponse(f"<!doctype html><title>Refused</title><p>{exc.message}</p>"
                        "<p><a href=\"/login\">Back to the login</a></p>",
                        status_code=exc.status_code, headers=exc.headers)


@router.post("/login", name="web_login_post", response_class=HTMLResponse)
async def login(request: Request) -> Response:
    """Check the login form (CSRF, name, password); on success set the session cookie and redirect,
    else show the form again with the error.
    """
    runtime = request.app.state.runtime
    form = await _form(request)
    try:
        check_origin(request.headers, runtime.settings)
        sent, expected = form.get("csrf_token", ""), request.cookies.get(LOGIN_CSRF_COOKIE, "")
        if not sent or not hmac.compare_digest(sent, expected):
            raise Forbidden("the login form expired or came from another site: reload it")
        client = request.client.host if request.client else "unknown"
        wait = runtime.write_limiter.hit(f"login:{client}")
        if wait > 0:
            raise TooManyRequests(f"too many logins from {client}: retry in {wait:.0f} s", wait)
    except ServiceError as exc:
        return _refuse(exc)
    name, next_path = form.get("username", ""), _next_path(form.get("next"))

    def attempt():
        with runtime.sessions() as session:
            return accounts.login(session, runtime.settings, name, form.get("password", ""))

    result = await run_in_threadpool(attempt)
    if result is None:
        return _login_form(request, 401, "Unknown user or wrong password.", name, next_path)
    response = RedirectResponse(next_path, status_code=303)
    set_session_cookie(request, response, result[0])
    response.delete_cookie(LOGIN_CSRF_COOKIE, path="/login")
    return response


@router.post("/logout", name="web_logout")
async def logout(request: Request) -> Response:
    """End the session of the cookie (CSRF-checked) and go to the home page."""
    runtime = request.app.state.runtime
    form = await _form(request)
    cookie = request.cookies.get(SESSION_COOKIE)
    try:
        check_origin(request.headers, runtime.settings)
        principal = None
        if cookie:
            with runtime.sessions() as session:
                principal = accounts.principal_for_session(session, cookie)
        if principal is not None and not (
            principal.csrf and hmac.compare_digest(form.get("csrf_token", ""), principal.csrf)
        ):
            raise Forbidden("missing or wrong CSRF token: reload the page and log out again")
    except ServiceError as exc:
        return _refuse(exc)
    if principal is not None and cookie:
        with runtime.sessions() as session:
            accounts.logout(session, cookie)
    response = RedirectResponse("/", status_code=303)
    response.delete_cookie(SESSION_COOKIE, path="/")
    return response
