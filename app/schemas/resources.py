"""Response models of robots, protocols, experiments, runs, jobs."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field, field_validator

from app.schemas.common import ORMModel, UTCDateTime


class FileInfo(ORMModel):
    """A stored file: name, sha256 and size (bytes)."""
    name: str
    sha256: str
    size: int = Field(description="bytes")
    media_type: str


class RobotOut(ORMModel):
    """A robot: its facts (as the PI core sees the model), files, lab and publication state."""
    id: int
    name: str
    facts: dict[str, Any] = Field(
        description="mass_model/mass_nominal (kg), dof, joints, foot frames"
    )
    files: list[FileInfo]
    lab_id: int | None = Field(description="owning lab (None: data from before accounts)")
    published: bool = Field(description="readable by everyone; else by its lab and admins")
    lineage_id: int = Field(description="id of version 1 of this robot (its versions share it)")
    version: int = Field(description="1, 2, ...: uploads of changed files under the same name")
    label: str | None = Field(description="free text its lab gives it")
    created_at: UTCDateTime


class ProtocolOut(ORMModel):
    """A protocol: title, PI programs, and the condition fields of its runs."""
    id: str
    title: str
    pi_programs: list[str]
    definition: dict[str, Any]
    updated_at: UTCDateTime


class ExperimentIn(BaseModel):
    """Body of creating an experiment: protocol, robot and name."""
    protocol_id: str
    robot_id: int
    name: str = Field(min_length=1, max_length=200)
    metadata: dict[str, Any] = {}


class ExperimentOut(ORMModel):
    """An experiment: protocol, robot, metadata, lab and publication state."""
    id: int
    name: str
    protocol_id: str
    robot_id: int
    metadata: dict[str, Any]
    lab_id: int | None = Field(description="owning lab (None: data from before accounts)")
    published: bool = Field(description="readable by everyone; else by its lab and admins")
    label: str | None = Field(description="free text its lab gives it")
    created_at: UTCDateTime


def _printable(value: str | None, field: str) -> str | None:
    """Names and labels are shown on pages and in CSV files: one line of printable text."""
    if value is not None and any(not ch.isprintable() for ch in value):
        raise ValueError(f"{field} must be one line of printable text (no control characters)")
    return value


class OwnedUpdate(BaseModel):
    """A rename, a new label and/or a change of publication of a robot or an experiment."""

    name: str | None = Field(None, min_length=1, max_length=200,
                             description="new name: printable text, not only spaces")
    label: str | None = Field(None, max_length=200, description="new label; '' removes it")
    published: bool | None = None

    @field_validator("name")
    @classmethod
    def _name(cls, value: str | None) -> str | None:
        if value is not None and not value.strip():
            raise ValueError("name must not be blank")
        return _printable(value if value is None else value.strip(), "name")

    @field_validator("label")
    @classmethod
    def _label(cls, value: str | None) -> str | None:
        return _printable(value if value is None else value.strip(), "label")


class RetractIn(BaseModel):
    """Body of retracting a run: the reason, kept in the audit log."""
    reason: str = Field(min_length=1, max_length=1000, description="why (kept in the audit log)")


class JobOut(ORMModel):
    """A PI job: program, status, attempts, times, runner and error."""
    id: int
    run_id: int
    pi_program: str
    status: str = Field(description="queued | running | succeeded | failed | cancelled")
    attempts: int
    max_attempts: int
    created_at: UTCDateTime
    started_at: UTCDateTime | None
    finished_at: UTCDateTime | None
    heartbeat_at: UTCDateTime | None
    lease_expires_at: UTCDateTime | None
    exit_code: int | None
    runner: str | None
    program: str | None = Field(description="exact command (local) or image (docker)")
    program_version: str | None = Field(description="package version (local) or image digest")
    error: str | None
    log: str | None


class JobBrief(ORMModel):
    """A PI job in a run's listing: program and status."""
    id: int
    pi_program: str
    status: str
    attempts: int


class RunBrief(BaseModel):
    """A run in a listing: condition, status (from its jobs) and its jobs."""
    id: int
    experiment_id: int
    condition: dict[str, Any]
    status: str = Field(description="queued | running | succeeded | failed (from its jobs)")
    lab_id: int | None
    retracted_at: UTCDateTime | None = Field(
        description="set when retracted: kept, but out of summaries and leaderboards")
    retract_reason: str | None
    created_at: UTCDateTime
    jobs: list[JobBrief]


class RunOut(RunBrief):
    """A run with its input and output files."""
    inputs: list[FileInfo]
    outputs: list[FileInfo]


class RunResults(BaseModel):
    """The PI values of a run, by PI name, with the run's status."""
    run_id: int
    status: str
    pis: dict[str, dict[str, Any]] = Field(
        description="PI name -> EUROBENCH value (type kept; NaN as null); where programs overlap, "
                    "the protocol's programs win in pi_algo order")
    by_program: dict[str, dict[str, dict[str, Any]]] = Field(
        description="program -> PI name -> value, as each PI program wrote it")


def file_info(link) -> FileInfo:
    """A robot/run file link with its blob's facts."""
    return FileInfo(name=link.name, sha256=link.file.sha256, size=link.file.size,
                    media_type=link.file.media_type)


def robot_out(robot) -> RobotOut:
    """The answer model of a ``Robot`` row."""
    return RobotOut(id=robot.id, name=robot.name, facts=robot.facts, created_at=robot.created_at,
                    files=[file_info(f) for f in robot.files], lab_id=robot.lab_id,
                    published=robot.published, lineage_id=robot.lineage_id or robot.id,
                    version=robot.version, label=robot.label)


def experiment_out(exp) -> ExperimentOut:
    """The answer model of an ``Experiment`` row."""
    return ExperimentOut(id=exp.id, name=exp.name, protocol_id=exp.protocol_id,
                         robot_id=exp.robot_id, metadata=exp.meta, created_at=exp.created_at,
                         lab_id=exp.lab_id, published=exp.published, label=exp.label)


def _run_fields(run, status: str) -> dict[str, Any]:
    return dict(id=run.id, experiment_id=run.experiment_id, condition=run.condition, status=status,
                lab_id=run.lab_id, retracted_at=run.retracted_at, retract_reason=run.retract_reason,
                created_at=run.created_at)


def run_brief(run, status: str) -> RunBrief:
    """The listing model of a ``Run`` row with its ``status``."""
    return RunBrief(**_run_fields(run, status), jobs=[JobBrief.model_validate(j) for j in run.jobs])


def run_out(run, status: str) -> RunOut:
    """The answer model of a ``Run`` row with its ``status`` and files."""
    return RunOut(**_run_fields(run, status),
                  inputs=[file_info(f) for f in run.files if f.kind == "input"],
                  outputs=[file_info(f) for f in run.files if f.kind == "output"],
                  jobs=[JobBrief.model_validate(j) for j in run.jobs])
