"""Runs: upload + validation with the PI core's reader, one queued job per PI program, queries."""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Sequence
from typing import IO, Any

import yaml
from sqlalchemy import select
from sqlalchemy.orm import Session

from app.core.config import Settings
from app.core.errors import Invalid
from app.db.models import ACTIVE_STATUSES, Experiment, Job, JobStatus, Protocol, Run, RunFile
from app.services import audit, pi_core
from app.services.access import Principal, writable
from app.services.isolation import run_isolated
from app.services.lookup import get_or_not_found
from app.services.pagination import Page, paginate
from app.services.protocols import parsed_protocol
from app.services.robots import ROBOT_YAML, get_robot, robot_urdf_name
from app.storage.files import register_blob
from app.storage.filestore import FileStore
from app.storage.names import CONDITION_YAML
from app.storage.uploads import NamedBlob, store_uploads
from pi_algorithms.errors import InputError
from pi_algorithms.safe_yaml import load_yaml_mapping


def parse_condition_value(text: str) -> Any:
    """A form field of the condition: an int or float when it reads as one, else the string."""
    for kind in (int, float):
        try:
            value = kind(text)
        except ValueError:
            continue
        if isinstance(value, float) and not math.isfinite(value):
            break
        return value
    return text


def _condition_from_file(data: bytes) -> dict[str, Any]:
    return load_yaml_mapping(data, CONDITION_YAML, empty_ok=True)


def _check_condition(protocol, condition: dict[str, Any]) -> None:
    """The condition must give the variables the protocol's score is computed over, each of the
    type and in the range the protocol file gives (``Protocol.check_condition``).
    """
    for name in (protocol.scoring.variable, *protocol.scoring.group_by):
        if name not in condition:
            raise Invalid(
                f"the condition lacks {name!r} (a form field or a key of condition.yaml), "
                f"which protocol {protocol.id!r} scores by",
                key=name,
                field=name,
            )
    try:
        protocol.check_condition(condition, CONDITION_YAML)
    except InputError as exc:
        raise Invalid(f"condition {exc.key}: {exc.message}", key=exc.key, field=exc.key) from None


def _check_required_files(protocol, names: list[str]) -> None:
    """Every ``input_files.required`` pattern of the protocol must match a file of the job."""
    for pattern in protocol.required_files:
        if not any(fnmatch.fnmatchcase(name, pattern) for name in names):
            raise Invalid(
                f"protocol {protocol.id!r} requires {pattern!r} but no such file was given",
                file=pattern,
                field="files",
            )


def create_run(session: Session, store: FileStore, settings: Settings, owner: Principal,
               experiment_id: int, uploads: Sequence[tuple[str | None, IO[bytes]]],
               condition: dict[str, Any]) -> Run:
    """Store, validate (in a parse worker) and record a run with its queued jobs, in an experiment
    ``owner`` may change: all or nothing, no blob kept for a rejected run. The run belongs to the
    experiment's lab.
    """
    experiment = writable(session, owner, Experiment, experiment_id, "experiment")
    if not uploads:
        raise Invalid(
            "no files: send the run's files in the repeatable field 'files'", field="files"
        )
    protocol = session.get_one(Protocol, experiment.protocol_id)
    spec = parsed_protocol(protocol)
    robot = get_robot(session, experiment.robot_id)
    with store.scratch() as scratch:
        files = store_uploads(
            scratch,
            uploads,
            settings.max_file_bytes,
            settings.max_files_per_request,
            max_total_bytes=settings.max_request_bytes,
        )
        given = {f.name: f for f in files}
        if CONDITION_YAML in given:
            condition = {
                **_condition_from_file(store.read_bytes(given.pop(CONDITION_YAML).blob.key)),
                **condition,
            }
        _check_condition(spec, condition)
        _check_required_files(spec, [*given, CONDITION_YAML, *(f.name for f in robot.files)])
        robot_dir, run_dir = scratch.folder("robot"), scratch.folder("run")
        store.materialize(robot.file_keys(), robot_dir)
        store.materialize([(f.name, f.blob.key) for f in given.values()], run_dir)
        (run_dir / CONDITION_YAML).write_text(yaml.safe_dump(condition))
        run_isolated(settings, "the run", pi_core.validate_run, robot_dir / ROBOT_YAML,
                     robot_dir / robot_urdf_name(robot), run_dir)
        given = {name: NamedBlob(name, scratch.promote(f.blob)) for name, f in given.items()}
    run = Run(experiment_id=experiment.id, condition=condition, lab_id=experiment.lab_id)
    for item in given.values():
        run.files.append(RunFile(name=item.name, kind="input",
                                 file=register_blob(session, item.blob, item.name)))
    session.add(run)
    session.flush()
    for program in dict.fromkeys([*settings.base_programs, *protocol.pi_programs]):
        session.add(Job(run_id=run.id, pi_program=program, max_attempts=settings.max_attempts))
    audit.record(session, owner, "run.create", "run", run.id, experiment_id=experiment.id,
                 files=sorted(given), bytes=sum(f.blob.size for f in given.values()))
    session.commit()
    session.refresh(run)
    return run


def get_run(session: Session, run_id: int) -> Run:
    """The run ``run_id``; ``NotFound`` otherwise."""
    return get_or_not_found(session, Run, run_id, "run")


def list_runs(session: Session, experiment_id: int, limit: int, offset: int) -> Page:
    """The experiment's runs, retracted ones included (they say so); check access first."""
    stmt = select(Run).where(Run.experiment_id == experiment_id).order_by(Run.id)
    return paginate(session, stmt, limit, offset)


def run_ids(session: Session, experiment_id: int) -> list[int]:
    """Ids of the runs of experiment ``experiment_id``."""
    return list(session.scalars(select(Run.id).where(Run.experiment_id == experiment_id)))


def run_status(jobs: list[Job]) -> JobStatus:
    """``succeeded`` when every job did; ``queued``/``running`` while any is active; else
    ``failed``.
    """
    statuses = {job.status for job in jobs}
    if not jobs or statuses == {JobStatus.SUCCEEDED}:
        return JobStatus.SUCCEEDED
    if statuses & set(ACTIVE_STATUSES):
        return JobStatus.RUNNING if statuses - {JobStatus.QUEUED} else JobStatus.QUEUED
    return JobStatus.FAILED


