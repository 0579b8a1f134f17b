"""Who is asking (a ``Principal``) and what it may see and change.

Scopes are ordered: ``read`` < ``write`` < ``admin``. A principal reads what is published and
what its lab owns; it changes what its lab owns; an admin reads and changes everything (it
moderates). Rows another principal may not read answer 404, exactly as missing ones do, so ids
of unpublished data leak nothing; rows it may read but not change answer 403.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeVar

from sqlalchemy import ColumnElement, false, or_, select, true
from sqlalchemy.orm import Session

from app.core.errors import Forbidden, NotFound
from app.db.models import Experiment, Job, Robot, Run
from app.services.lookup import get_or_not_found, in_db_range

SCOPES = ("read", "write", "admin")
Owned = TypeVar("Owned", Robot, Experiment)


@dataclass(frozen=True)
class Principal:
    """The caller of a request. ``via``: token | session | local | anonymous | system."""

    via: str = "anonymous"
    scope: str | None = None
    user_id: int | None = None
    lab_id: int | None = None
    token_id: int | None = None
    name: str = "anonymous"
    #: the CSRF token of a page login (None for other principals)
    csrf: str | None = None

    def allows(self, scope: str) -> bool:
        """True if this caller's scope covers ``scope`` (read < write < admin)."""
        return self.scope is not None and SCOPES.index(self.scope) >= SCOPES.index(scope)

    @property
    def is_admin(self) -> bool:
        """True for an admin caller."""
        return self.allows("admin")

    @property
    def rate_key(self) -> str:
        """What the write rate limit counts by: the token, else the user."""
        return (
            f"token:{self.token_id}" if self.token_id is not None else f"{self.via}:{self.user_id}"
        )

    def can_read(self, row: Robot | Experiment) -> bool:
        """True if the row is published or of the caller's lab (or the caller is an admin)."""
        return row.published or self.owns(row)

    def owns(self, row: Robot | Experiment | Run) -> bool:
        """True if the row is of the caller's lab, or the caller is an admin."""
        return self.is_admin or (self.lab_id is not None and row.lab_id == self.lab_id)


ANONYMOUS = Principal()


def system_principal(lab_id: int | None, user_id: int | None = None) -> Principal:
    """The service itself acting for a lab (bundled samples, CLI commands)."""
    return Principal(via="system", scope="admin", user_id=user_id, lab_id=lab_id, name="system")


def visible(model: type[Robot] | type[Experiment], principal: Principal) -> ColumnElement[bool]:
    """SQL condition: rows of ``model`` the principal may read."""
    if principal.is_admin:
        return true()
    own = model.lab_id == principal.lab_id if principal.lab_id is not None else false()
    return or_(model.published.is_(True), own)


def readable(
    session: Session, principal: Principal, model: type[Owned], key: int, what: str
) -> Owned:
    """The row, or 404 ("<what> <key> does not exist") when it is missing or not readable."""
    row = get_or_not_found(session, model, key, what)
    if not principal.can_read(row):
        raise NotFound(f"{what} {key} does not exist", **{f"{what}_id": key})
    return row


def check_owner(principal: Principal, row: Robot | Experiment | Run, what: str) -> None:
    """``Forbidden`` unless the caller owns ``row`` (``what`` names it in the message)."""
    if not principal.owns(row):
        raise Forbidden(f"{what} {row.id} belongs to another lab: only its lab or an admin may "
                        f"change it", **{f"{what}_id": row.id})


def writable(
    session: Session, principal: Principal, model: type[Owned], key: int, what: str
) -> Owned:
    """The row if the principal may change it: 404 when not readable, 403 when readable only."""
    row = readable(session, principal, model, key, what)
    check_owner(principal, row, what)
    return row


def readable_run(session: Session, principal: Principal, run_id: int) -> Run:
    """The run if its experiment is readable (else 404, :func:`readable_run_experiment`)."""
    readable_run_experiment(session, principal, run_id)
    return session.get_one(Run, run_id)


def readable_run_experiment(session: Session, principal: Principal, run_id: int) -> Experiment:
    """The experiment of the run if it is readable (else 404 "run N does not exist"): one
    query, without loading the run's files and jobs (the check before each of a run's views,
    which clients poll while its jobs run).
    """
    experiment = session.scalar(
        select(Experiment).join(Run, Run.experiment_id == Experiment.id).where(Run.id == run_id)
    ) if in_db_range(run_id) else None
    if experiment is None or not principal.can_read(experiment):
        raise NotFound(f"run {run_id} does not exist", run_id=run_id)
    return experiment


def writable_job(session: Session, principal: Principal, job_id: int) -> Job:
    """The job if the principal may retry or cancel it (its run's lab, or an admin)."""
    job = get_or_not_found(session, Job, job_id, "job")
    try:
        run = readable_run(session, principal, job.run_id)
    except NotFound:
        raise NotFound(f"job {job_id} does not exist", job_id=job_id) from None
    check_owner(principal, run, "run")
    return job


def readable_job(session: Session, principal: Principal, job_id: int) -> Job:
    """The job ``job_id`` if the caller may read its run; 404 otherwise."""
    job = get_or_not_found(session, Job, job_id, "job")
    try:
        readable_run_experiment(session, principal, job.run_id)
    except NotFound:
        raise NotFound(f"job {job_id} does not exist", job_id=job_id) from None
    return job
