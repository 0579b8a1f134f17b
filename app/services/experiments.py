"""Experiments: one robot doing one protocol; runs hang below."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import ColumnElement, select, true
from sqlalchemy.orm import Session

from app.core.errors import Invalid
from app.db.models import Experiment, Protocol, Robot
from app.services import audit
from app.services.access import Principal
from app.services.lookup import get_or_not_found, in_db_range
from app.services.pagination import Page, paginate


def create_experiment(session: Session, owner: Principal, protocol_id: str, robot_id: int,
                      name: str, metadata: dict[str, Any], published: bool = False) -> Experiment:
    """An experiment of ``owner``'s lab on a robot it may read (its own or a published one)."""
    if session.get(Protocol, protocol_id) is None:
        raise Invalid(f"protocol {protocol_id!r} does not exist", field="protocol_id")
    robot = session.get(Robot, robot_id) if in_db_range(robot_id) else None
    if robot is None or not owner.can_read(robot):
        raise Invalid(f"robot {robot_id} does not exist", field="robot_id")
    exp = Experiment(protocol_id=protocol_id, robot_id=robot_id, name=name, meta=metadata,
                     lab_id=owner.lab_id, published=published)
    session.add(exp)
    session.flush()
    audit.record(session, owner, "experiment.create", "experiment", exp.id, name=name,
                 protocol_id=protocol_id, robot_id=robot_id)
    session.commit()
    return exp


def get_experiment(session: Session, experiment_id: int) -> Experiment:
    """The experiment ``experiment_id``; ``NotFound`` otherwise."""
    return get_or_not_found(session, Experiment, experiment_id, "experiment")


def list_experiments(session: Session, limit: int, offset: int, robot_id: int | None = None,
                     protocol_id: str | None = None, created_after: datetime | None = None,
                     created_before: datetime | None = None,
                     visible: ColumnElement[bool] = true()) -> Page:
    """Experiments matching ``visible`` (app.services.access.visible) and the filters."""
    stmt = select(Experiment).where(visible).order_by(Experiment.id)
    if robot_id is not None:
        stmt = stmt.where(Experiment.robot_id == robot_id)
    if protocol_id is not None:
        stmt = stmt.where(Experiment.protocol_id == protocol_id)
    if created_after is not None:
        stmt = stmt.where(Experiment.created_at >= created_after)
    if created_before is not None:
        stmt = stmt.where(Experiment.created_at < created_before)
    return paginate(session, stmt, limit, offset)
