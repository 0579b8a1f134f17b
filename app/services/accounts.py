"""Labs, users, API tokens and page sessions; the local admin made on first start.

Secrets are high-entropy random strings (``secrets.token_urlsafe``, 256 bits); the database keeps
only their sha256 (tokens, session cookies) or a scrypt hash (passwords), so a copy of the
database lets nobody in.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import secrets
from dataclasses import dataclass
from datetime import timedelta
from pathlib import Path
from typing import TypeVar

from sqlalchemy import select
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session, sessionmaker

from app.core.config import Settings
from app.core.errors import Conflict, Invalid, NotFound
from app.db.base import as_utc, utcnow
from app.db.models import ApiToken, Lab, User, WebSession
from app.services import audit
from app.services.access import SCOPES, Principal, system_principal
from app.services.lookup import get_or_not_found

#: a row with a unique ``name``
Named = TypeVar("Named", Lab, User)

TOKEN_PREFIX = "pib_"
LOCAL_LAB = "local"
LOCAL_ADMIN = "admin"
ROLES = ("member", "admin")
#: scrypt cost: 2^14 x 8 x 128 B = 16 MiB and ~50 ms per hash
SCRYPT_N, SCRYPT_R, SCRYPT_P = 2**14, 8, 1
#: a token's last use is written at most this often (reads must not write on every request)
LAST_USED_RESOLUTION = timedelta(minutes=1)


def sha256_hex(secret: str) -> str:
    """Hex SHA-256 of a secret: how tokens and session cookies are stored."""
    return hashlib.sha256(secret.encode()).hexdigest()


def hash_password(password: str) -> str:
    """``scrypt$N$r$p$salt$digest`` of ``password`` with a new random salt."""
    salt = os.urandom(16)
    digest = hashlib.scrypt(password.encode(), salt=salt, n=SCRYPT_N, r=SCRYPT_R, p=SCRYPT_P)
    return f"scrypt${SCRYPT_N}${SCRYPT_R}${SCRYPT_P}${salt.hex()}${digest.hex()}"


def check_password(password: str, stored: str | None) -> bool:
    """True if ``password`` matches the stored scrypt hash (constant-time compare); False without
    one.
    """
    if not stored:
        return False
    _, n, r, p, salt, digest = stored.split("$")
    actual = hashlib.scrypt(
        password.encode(), salt=bytes.fromhex(salt), n=int(n), r=int(r), p=int(p)
    )
    return hmac.compare_digest(actual.hex(), digest)


def _check_name(name: str, what: str) -> str:
    if (
        not (1 <= len(name) <= 100)
        or not name.replace("-", "").replace("_", "").replace(".", "").isalnum()
    ):
        raise Invalid(f"{what} name must be 1-100 letters, digits, '-', '_' or '.', got {name!r}",
                      field="name")
    return name


def _named(session: Session, model: type[Named], name: str) -> Named | None:
    """The lab or user called ``name`` (names are unique), or None."""
    return session.scalar(select(model).where(model.name == name))


def _by_name(session: Session, model: type[Named], name: str, what: str) -> Named:
    row = _named(session, model, name)
    if row is None:
        raise NotFound(f"{what} {name!r} does not exist", **{what: name})
    return row


def create_lab(session: Session, actor: Principal, name: str) -> Lab:
    """Create the lab ``name`` (admins); ``Conflict`` if it exists. Audited."""
    if _named(session, Lab, name) is not None:
        raise Conflict(f"lab {name!r} exists", field="name")
    lab = Lab(name=_check_name(name, "lab"))
    session.add(lab)
    session.flush()
    audit.record(session, actor, "lab.create", "lab", lab.id, name=name)
    session.commit()
    return lab


def lab_by_name(session: Session, name: str) -> Lab:
    """The lab called ``name``; ``NotFound`` otherwise."""
    return _by_name(session, Lab, name, "lab")


def create_user(session: Session, actor: Principal, lab_id: int, name: str, role: str = "member",
                password: str | None = None) -> User:
    """Create a user of lab ``lab_id`` with ``role`` and an optional password (admins); ``Conflict``
    if the name exists. Audited.
    """
    get_or_not_found(session, Lab, lab_id, "lab")
    if role not in ROLES:
        raise Invalid(f"role must be one of {', '.join(ROLES)}, got {role!r}", field="role")
    if _named(session, User, name) is not None:
        raise Conflict(f"user {name!r} exists", field="name")
    user = User(lab_id=lab_id, name=_check_name(name, "user"), role=role,
                password_hash=hash_password(password) if password else None)
    session.add(user)
    session.flush()
    audit.record(
        session, actor, "user.create", "user", user.id, name=name, lab_id=lab_id, role=role
    )
    session.commit()
    return user


def user_by_name(session: Session, name: str) -> User:
    """The user called ``name``; ``NotFound`` otherwise."""
    return _by_name(session, User, name, "user")


def max_scope(user: User) -> str:
    """The widest scope ``user``'s role grants: admin for admins, write for members."""
    return "admin" if user.role == "admin" else "write"


@dataclass(frozen=True)
class NewToken:
    """A token just made: its database row and the secret (shown once, never stored)."""
    row: ApiToken
    #: the token itself: shown once, never stored
    secret: str


def create_token(session: Session, actor: Principal, user: User, scope: str, name: str) -> NewToken:
    """A new token of ``user`` with ``scope`` (at most what the user's role allows)."""
    if scope not in SCOPES:
        raise Invalid(f"scope must be one of {', '.join(SCOPES)}, got {scope!r}", field="scope")
    if SCOPES.index(scope) > SCOPES.index(max_scope(user)):
        raise Invalid(f"user {user.name!r} ({user.role}) cannot hold a token of scope {scope!r}",
                      field="scope")
    secret = TOKEN_PREFIX + secrets.token_urlsafe(32)
    row = ApiToken(user_id=user.id, name=name[:100] or "token", token_sha256=sha256_hex(secret),
                   prefix=secret[:12], scope=scope)
    session.add(row)
    session.flush()
    audit.record(session, actor, "token.create", "token", row.id, user=user.name, scope=scope)
    session.commit()
    return NewToken(row, secret)


def revoke_token(session: Session, actor: Principal, token_id: int) -> ApiToken:
    """Revoke a token of the actor's own (any token for an admin); revoked tokens stay listed."""
    row = session.get(ApiToken, token_id)
    if row is None or not (actor.is_admin or row.user_id == actor.user_id):
        raise NotFound(f"token {token_id} does not exist", token_id=token_id)
    if row.revoked_at is None:
        row.revoked_at = utcnow()
        audit.record(session, actor, "token.revoke", "token", row.id, user=row.user.name)
        session.commit()
    return row


def list_tokens(session: Session, actor: Principal) -> list[ApiToken]:
    """The caller's API tokens (an admin's: everyone's), oldest first."""
    stmt = select(ApiToken).order_by(ApiToken.id)
    if not actor.is_admin:
        stmt = stmt.where(ApiToken.user_id == actor.user_id)
    return list(session.scalars(stmt))


def _principal(user: User, via: str, scope: str, **extra) -> Principal:
    return Principal(
        via=via, scope=scope, user_id=user.id, lab_id=user.lab_id, name=user.name, **extra
    )


def principal_for_token(session: Session, secret: str) -> Principal | None:
    """The token's principal, None for an unknown or revoked token or a disabled user."""
    row = session.scalar(select(ApiToken).where(ApiToken.token_sha256 == sha256_hex(secret)))
    if row is None or row.revoked_at is not None or row.user.disabled:
        return None
    now = utcnow()
    if row.last_used_at is None or now - as_utc(row.last_used_at) > LAST_USED_RESOLUTION:
        row.last_used_at = now
        session.commit()
    # a token never grants more than its user's role now allows
    scope = SCOPES[min(SCOPES.index(row.scope), SCOPES.index(max_scope(row.user)))]
    return _principal(row.user, "token", scope, token_id=row.id)


def user_principal(user: User, via: str) -> Principal:
    """The caller ``user`` authenticated ``via`` (token, session, ...), with their role's scope."""
    return _principal(user, via, max_scope(user))


def principal_for_session(session: Session, cookie: str) -> Principal | None:
    """The user of a web session cookie; None for an unknown, expired or revoked session."""
    row = session.scalar(select(WebSession).where(WebSession.cookie_sha256 == sha256_hex(cookie)))
    if row is None or as_utc(row.expires_at) <= utcnow() or row.user.disabled:
        return None
    return _principal(row.user, "session", max_scope(row.user), csrf=row.csrf_token)


def login(
    session: Session, settings: Settings, name: str, password: str
) -> tuple[str, User] | None:
    """``(session cookie, user)`` when the password is right, else None (audited either way)."""
    user = session.scalar(select(User).where(User.name == name))
    if user is None or user.disabled or not check_password(password, user.password_hash):
        audit.record(
            session,
            Principal(name=name),
            "login.failed",
            "user",
            user.id if user else None,
            name=name[:100],
        )
        session.commit()
        return None
    cookie = start_session(session, settings, user)
    audit.record(session, user_principal(user, "session"), "login", "user", user.id)
    session.commit()
    return cookie, user


def start_session(session: Session, settings: Settings, user: User) -> str:
    """A new page session of ``user`` (added, not committed); returns the cookie value."""
    cookie = secrets.token_urlsafe(32)
    session.add(WebSession(user_id=user.id, cookie_sha256=sha256_hex(cookie),
                           csrf_token=secrets.token_urlsafe(32),
                           expires_at=utcnow() + timedelta(hours=settings.session_hours)))
    return cookie


def logout(session: Session, cookie: str) -> None:
    """End the web session of ``cookie`` (audited); nothing for an unknown cookie."""
    row = session.scalar(select(WebSession).where(WebSession.cookie_sha256 == sha256_hex(cookie)))
    if row is not None:
        audit.record(session, user_principal(row.user, "session"), "logout", "user", row.user_id)
        session.delete(row)
        session.commit()


@dataclass(frozen=True)
class LocalAdmin:
    """The admin the first start created (or the first admin found on later starts)."""

    user_id: int
    lab_id: int
    name: str
    #: the credentials file, when this start wrote it
    credentials_file: Path | None

    @property
    def principal(self) -> Principal:
        """The local admin as a caller (local mode's principal, admin scope)."""
        return Principal(via="local", scope="admin", user_id=self.user_id, lab_id=self.lab_id,
                         name=self.name)


def ensure_local_admin(sessions: sessionmaker, settings: Settings) -> LocalAdmin:
    """On a database without users: lab ``local``, its admin ``admin`` with a token and a
    password written to ``settings.admin_credentials_file`` (mode 0600). Safe against a
    concurrent first start of another process (the unique names decide).
    """
    with sessions() as session:
        admin = session.scalar(select(User).where(User.role == "admin").order_by(User.id))
        if admin is not None:
            return LocalAdmin(admin.id, admin.lab_id, admin.name, None)
        try:
            return _create_local_admin(session, settings)
        except IntegrityError:
            session.rollback()
    return ensure_local_admin(sessions, settings)


def _create_local_admin(session: Session, settings: Settings) -> LocalAdmin:
    lab = _named(session, Lab, LOCAL_LAB) or Lab(name=LOCAL_LAB)
    session.add(lab)
    session.flush()
    password = secrets.token_urlsafe(16)
    user = User(
        lab_id=lab.id, name=LOCAL_ADMIN, role="admin", password_hash=hash_password(password)
    )
    session.add(user)
    session.flush()
    actor = system_principal(lab.id)
    audit.record(session, actor, "user.create", "user", user.id, name=LOCAL_ADMIN, role="admin",
                 reason="first start")
    token = create_token(session, actor, user, "admin", "created on first start")
    path = settings.admin_credentials_file
    write_private(path, f"# pibench: the local admin (created {utcnow():%Y-%m-%d %H:%M} UTC); keep "
                        f"this file private\nuser: {LOCAL_ADMIN}\npassword: {password}\n"
                        f"token: {token.secret}\n")
    return LocalAdmin(user.id, lab.id, user.name, path)


def write_private(path: Path, text: str) -> None:
    """Write ``text`` to a new file readable by its owner only (0600 from the start)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as out:
        out.write(text)


def read_credentials(path: Path) -> dict[str, str]:
    """The ``key: value`` lines of a credentials file (tests and scripts)."""
    lines = [line.split(":", 1) for line in path.read_text().splitlines()
             if line and not line.startswith("#")]
    return {key.strip(): value.strip() for key, value in lines}
