"""Protocols: synchronised from ``protocols/*.yaml`` into the database, then queried."""

from __future__ import annotations

import hashlib
from pathlib import Path

import yaml
from sqlalchemy import select
from sqlalchemy.orm import Session

from app.db.base import utcnow
from app.db.models import Protocol
from app.services.lookup import get_or_not_found
from app.services.pagination import Page, paginate
from pi_algorithms.protocol import load_protocol
from pi_algorithms.protocol.schema import parse_protocol


def sync_protocols(session: Session, protocols_dir: Path) -> list[str]:
    """Insert or update every protocol file of ``protocols_dir``; returns the protocol ids."""
    ids = []
    for path in sorted(Path(protocols_dir).glob("*.yaml")):
        protocol = load_protocol(path)  # the core's validation: a broken file fails at start
        data = path.read_bytes()
        pid = protocol.id
        sha = hashlib.sha256(data).hexdigest()
        row = session.get(Protocol, pid)
        if row is None:
            row = Protocol(id=pid)
            session.add(row)
        if row.sha256 != sha:
            row.title = protocol.name
            row.definition = yaml.safe_load(data)
            row.pi_programs = [algo.name for algo in protocol.pi_algo]
            row.sha256 = sha
            row.updated_at = utcnow()
        ids.append(pid)
    session.commit()
    return ids


def parsed_protocol(row: Protocol):
    """The core's ``Protocol`` object of a stored definition."""
    return parse_protocol(row.definition, Path(f"{row.id}.yaml"))


def get_protocol(session: Session, protocol_id: str) -> Protocol:
    """The protocol ``protocol_id``; ``NotFound`` otherwise."""
    return get_or_not_found(session, Protocol, protocol_id, "protocol")


def list_protocols(session: Session, limit: int, offset: int) -> Page:
    """A page of the protocols, by id."""
    return paginate(session, select(Protocol).order_by(Protocol.id), limit, offset)
