"""Changes owners (and admins) make after upload: rename, publish or unpublish robots and
experiments; retract a run (kept for audit, left out of summaries and leaderboards) or restore it.
"""

from __future__ import annotations

from sqlalchemy.orm import Session

from app.core.errors import Conflict
from app.db.base import utcnow
from app.db.models import Experiment, Robot, Run
from app.services import audit
from app.services.access import Owned, Principal, check_owner, readable_run, writable


def update(session: Session, principal: Principal, model: type[Owned], key: int,
           what: str, name: str | None, published: bool | None,
           label: str | None = None) -> Owned:
    """Rename, label ('' removes the label) and/or (un)publish a robot or experiment the
    principal may change; None leaves a field as it is. Each change is audited as [old, new].
    """
    row = writable(session, principal, model, key, what)
    requested: dict[str, str | bool | None] = {
        field: value for field, value in (("name", name), ("published", published))
        if value is not None}
    if label is not None:
        requested["label"] = label or None
    changes: dict[str, list] = {}
    for field, value in requested.items():
        if value != getattr(row, field):
            changes[field] = [getattr(row, field), value]
            setattr(row, field, value)
    if changes:
        audit.record(session, principal, f"{what}.update", what, key, **changes)
        session.commit()
    return row


def update_experiment(session: Session, principal: Principal, experiment_id: int,
                      name: str | None, published: bool | None,
                      label: str | None = None) -> Experiment:
    """``update`` of an experiment; publishing it needs its robot published (409 otherwise:
    a published experiment shows its robot).
    """
    if published:
        experiment = writable(session, principal, Experiment, experiment_id, "experiment")
        robot = session.get_one(Robot, experiment.robot_id)
        if not robot.published:
            raise Conflict(
                f"publish robot {robot.id} first: a published experiment shows its robot",
                robot_id=robot.id,
            )
    return update(session, principal, Experiment, experiment_id, "experiment", name, published,
                  label)


def retract_run(session: Session, principal: Principal, run_id: int, reason: str) -> Run:
    """Mark the run retracted with ``reason`` (its lab or an admin): it leaves its experiment's
    summary and the leaderboards. Audited.
    """
    run = readable_run(session, principal, run_id)
    check_owner(principal, run, "run")
    if run.retracted_at is not None:
        raise Conflict(f"run {run_id} is already retracted", run_id=run_id)
    run.retracted_at, run.retract_reason = utcnow(), reason
    audit.record(session, principal, "run.retract", "run", run_id, reason=reason)
    session.commit()
    return run


def restore_run(session: Session, principal: Principal, run_id: int) -> Run:
    """Undo a retraction (its lab or an admin). Audited."""
    run = readable_run(session, principal, run_id)
    check_owner(principal, run, "run")
    if run.retracted_at is None:
        raise Conflict(f"run {run_id} is not retracted", run_id=run_id)
    run.retracted_at, run.retract_reason = None, None
    audit.record(session, principal, "run.restore", "run", run_id)
    session.commit()
    return run
