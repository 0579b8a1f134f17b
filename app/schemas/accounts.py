"""Request and response models of labs, users, API tokens, the caller and the audit log."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

from app.schemas.common import ORMModel, UTCDateTime

Scope = Literal["read", "write", "admin"]


class Me(BaseModel):
    """The caller as the service sees them: how they authenticated, name, user, lab and scope."""
    via: str = Field(description="token | session | local | anonymous")
    name: str
    user_id: int | None
    lab_id: int | None
    scope: str | None


class LabIn(BaseModel):
    """Body of creating a lab."""
    name: str = Field(min_length=1, max_length=100)


class LabOut(ORMModel):
    """A lab."""
    id: int
    name: str
    created_at: UTCDateTime


class UserIn(BaseModel):
    """Body of creating a user of a lab."""
    lab_id: int
    name: str = Field(min_length=1, max_length=100)
    role: Literal["member", "admin"] = "member"
    password: str | None = Field(None, min_length=12, max_length=200,
                                 description="for the page login; none: tokens only")


class UserOut(ORMModel):
    """A user account (never its password hash)."""
    id: int
    lab_id: int
    name: str
    role: str
    disabled: bool
    created_at: UTCDateTime


class TokenIn(BaseModel):
    """Body of creating an API token: its name, scope and (admins) owner."""
    name: str = Field("token", min_length=1, max_length=100)
    scope: Scope = "write"
    user_id: int | None = Field(None, description="admins only: a token of another user")


class TokenOut(ORMModel):
    """An API token's record (never the token itself)."""
    id: int
    user_id: int
    name: str
    prefix: str = Field(description="the token's first characters")
    scope: str
    created_at: UTCDateTime
    last_used_at: UTCDateTime | None
    revoked_at: UTCDateTime | None


class NewTokenOut(TokenOut):
    """A token just created: the record and, this once, the token."""
    token: str = Field(description="the token: shown this once, only its sha256 is stored")


class AuditEventOut(ORMModel):
    """One entry of the audit log: who did what to which object, when."""
    id: int
    at: UTCDateTime
    user_id: int | None
    lab_id: int | None
    token_id: int | None
    action: str
    target_type: str
    target_id: str | None
    detail: dict[str, Any]
