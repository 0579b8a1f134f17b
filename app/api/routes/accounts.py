"""The caller, its API tokens, and the admin's labs, users and audit log."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Query
from sqlalchemy import select

from app.api.auth import AdminDep, WriterDep, current_principal, require_scope
from app.api.deps import PageDep, SessionDep
from app.core.errors import Forbidden
from app.db.models import Lab, User
from app.schemas.accounts import (
    AuditEventOut,
    LabIn,
    LabOut,
    Me,
    NewTokenOut,
    TokenIn,
    TokenOut,
    UserIn,
    UserOut,
)
from app.schemas.common import Page
from app.services import accounts, audit
from app.services.access import SCOPES, Principal
from app.services.lookup import get_or_not_found

router = APIRouter(tags=["accounts"])
CallerDep = Annotated[Principal, Depends(current_principal)]


@router.get("/auth/me", response_model=Me)
def me(principal: CallerDep):
    """Who the request acts as: its user, lab and scope (``anonymous`` without credentials)."""
    return Me(via=principal.via, name=principal.name, user_id=principal.user_id,
              lab_id=principal.lab_id, scope=principal.scope)


@router.get("/tokens", response_model=list[TokenOut])
def list_tokens(session: SessionDep, principal: CallerDep):
    """The caller's tokens (every token for an admin), revoked ones included; never the secret."""
    require_scope(principal, "read")
    return [TokenOut.model_validate(t) for t in accounts.list_tokens(session, principal)]


@router.post("/tokens", status_code=201, response_model=NewTokenOut)
def create_token(body: TokenIn, session: SessionDep, principal: WriterDep):
    """A new token of the caller (of any user for an admin), of at most the caller's scope.
    The answer's ``token`` is shown this once.
    """
    if SCOPES.index(body.scope) > SCOPES.index(principal.scope):
        raise Forbidden(f"a {principal.scope!r} caller cannot make a {body.scope!r} token")
    user_id = body.user_id if body.user_id is not None else principal.user_id
    if user_id != principal.user_id and not principal.is_admin:
        raise Forbidden("only admins make tokens of other users")
    if user_id is None:
        raise Forbidden("this caller has no user account: name the token's user_id")
    user = get_or_not_found(session, User, user_id, "user")
    new = accounts.create_token(session, principal, user, body.scope, body.name)
    return NewTokenOut(**TokenOut.model_validate(new.row).model_dump(), token=new.secret)


@router.delete("/tokens/{token_id}", response_model=TokenOut)
def revoke_token(token_id: int, session: SessionDep, principal: WriterDep):
    """Revoke one of the caller's tokens (any token for an admin); it stays listed, revoked."""
    return TokenOut.model_validate(accounts.revoke_token(session, principal, token_id))


@router.get("/admin/labs", response_model=list[LabOut])
def list_labs(session: SessionDep, _: AdminDep):
    """Every lab (admins only)."""
    return [LabOut.model_validate(lab) for lab in session.scalars(select(Lab).order_by(Lab.id))]


@router.post("/admin/labs", status_code=201, response_model=LabOut)
def create_lab(body: LabIn, session: SessionDep, principal: AdminDep):
    """Create a lab (admins only); its name must be new."""
    return LabOut.model_validate(accounts.create_lab(session, principal, body.name))


@router.get("/admin/users", response_model=list[UserOut])
def list_users(session: SessionDep, _: AdminDep):
    """Every user account (admins only)."""
    return [UserOut.model_validate(u) for u in session.scalars(select(User).order_by(User.id))]


@router.post("/admin/users", status_code=201, response_model=UserOut)
def create_user(body: UserIn, session: SessionDep, principal: AdminDep):
    """A user of a lab; ``member``s change their lab's data, ``admin``s moderate everything."""
    return UserOut.model_validate(accounts.create_user(session, principal, body.lab_id, body.name,
                                                       body.role, body.password))


@router.get("/admin/audit", response_model=Page[AuditEventOut])
def read_audit(session: SessionDep, page: PageDep, _: AdminDep,
               lab_id: Annotated[int | None, Query()] = None,
               action: Annotated[str | None, Query(max_length=50)] = None):
    """The audit log, newest first: every change with who made it (user, lab, token)."""
    result = audit.list_events(session, page.limit, page.offset, lab_id, action)
    return Page(items=[AuditEventOut.model_validate(e) for e in result.items], total=result.total,
                limit=result.limit, offset=result.offset)
