"""Authenticated test clients (tests/ only, not the package).

``api_client(settings)`` is the app under a TestClient acting as the local admin (the token the
first start wrote to the data dir); ``lab_client(client, lab, scope)`` makes a lab, a member of
it and a token of ``scope`` through the admin API and returns a client sending that token.
"""

from __future__ import annotations

import uuid
from contextlib import contextmanager

from fastapi.testclient import TestClient
from sqlalchemy import select

from app.core.config import Settings
from app.db.models import User
from app.main import create_app
from app.services.accounts import create_token, read_credentials, system_principal


def admin_credentials(settings: Settings) -> dict[str, str]:
    """``{"user", "password", "token"}`` of the local admin made on first start."""
    return read_credentials(settings.admin_credentials_file)


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


@contextmanager
def api_client(settings: Settings, **kwargs):
    """A started app (lifespan entered) whose requests carry the local admin's token."""
    with TestClient(create_app(settings), **kwargs) as client:
        if settings.admin_credentials_file.exists():
            token = admin_credentials(settings)["token"]
        else:  # a database shared by a module's tests: its admin was made with another data dir
            with client.app.state.runtime.sessions() as session:
                admin = session.scalar(select(User).where(User.role == "admin").order_by(User.id))
                token = create_token(session, system_principal(admin.lab_id), admin, "admin",
                                     "test client").secret
                session.commit()
        client.headers.update(bearer(token))
        yield client


def token_client(client: TestClient, token: str | None, **kwargs) -> TestClient:
    """Another client of the same running app, with ``token`` (None: no credentials)."""
    other = TestClient(client.app, **kwargs)
    if token:
        other.headers.update(bearer(token))
    return other


def make_member(admin: TestClient, lab: str, password: str | None = None) -> dict:
    """A lab (made if new) and a new member of it: ``{"lab_id", "user_id", "name"}``."""
    labs = {item["name"]: item["id"] for item in admin.get("/api/v1/admin/labs").json()}
    if lab not in labs:
        response = admin.post("/api/v1/admin/labs", json={"name": lab})
        assert response.status_code == 201, response.text
        labs[lab] = response.json()["id"]
    name = f"{lab}-{uuid.uuid4().hex[:6]}"
    body = {"lab_id": labs[lab], "name": name, **({"password": password} if password else {})}
    response = admin.post("/api/v1/admin/users", json=body)
    assert response.status_code == 201, response.text
    return {"lab_id": labs[lab], "user_id": response.json()["id"], "name": name}


def make_token(admin: TestClient, user_id: int, scope: str = "write") -> str:
    response = admin.post(
        "/api/v1/tokens", json={"user_id": user_id, "scope": scope, "name": "test"}
    )
    assert response.status_code == 201, response.text
    return response.json()["token"]


def lab_client(admin: TestClient, lab: str, scope: str = "write") -> TestClient:
    """A client of a new member of ``lab`` with a token of ``scope``."""
    member = make_member(admin, lab)
    return token_client(admin, make_token(admin, member["user_id"], scope))
