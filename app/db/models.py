"""Tables: files, robots (+ robot_files), protocols, experiments, runs (+ run_files), jobs, results;
accounts: labs, users, api_tokens, web_sessions, audit_events.
"""

from __future__ import annotations

from datetime import datetime
from enum import Enum
from typing import Any

from sqlalchemy import BigInteger, ForeignKey, Index, String, Text, UniqueConstraint
from sqlalchemy.orm import Mapped, mapped_column, relationship

from app.db.base import Base, utcnow


class JobStatus(str, Enum):
    """State of a job (and, summarised over its jobs, of a run): the strings stored in
    ``jobs.status``. Members are those strings (``JobStatus.QUEUED == "queued"``, same hash), so
    rows read back as plain ``str`` compare, hash and render alike.
    """

    QUEUED = "queued"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)


#: a job (run) that is still to finish: a worker may hold or claim it
ACTIVE_STATUSES = (JobStatus.QUEUED, JobStatus.RUNNING)


class StoredFile(Base):
    """One blob of the content-addressed store (deduplicated by sha256)."""

    __tablename__ = "files"
    id: Mapped[int] = mapped_column(primary_key=True)
    sha256: Mapped[str] = mapped_column(String(64), unique=True)
    size: Mapped[int] = mapped_column(BigInteger)
    media_type: Mapped[str] = mapped_column(String(100))
    storage_key: Mapped[str] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Robot(Base):
    """An uploaded robot: robot.yaml, URDF and meshes (``RobotFile``) and the facts the PI core
    found (mass, DoF, foot frames).
    """
    __tablename__ = "robots"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200), index=True)
    #: derived facts: mass (kg), dof, joints, foot frames
    facts: Mapped[dict[str, Any]]
    #: the parsed robot.yaml
    config: Mapped[dict[str, Any]]
    #: owning lab (None: rows made before accounts existed, moderated by admins only)
    lab_id: Mapped[int | None] = mapped_column(ForeignKey("labs.id"), index=True)
    #: readable by everyone (without login when ``public_read``); else by its lab and admins
    published: Mapped[bool] = mapped_column(default=False)
    #: the id of version 1 of this robot: uploads of changed files under one name in one lab
    lineage_id: Mapped[int | None] = mapped_column(index=True)
    #: 1, 2, ... in the lineage (app.services.robots: same files -> 409, changed -> next version)
    version: Mapped[int] = mapped_column(default=1)
    #: free text its lab gives it ("hardware rev B", "identified inertias"), None when unset
    label: Mapped[str | None] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    files: Mapped[list[RobotFile]] = relationship(cascade="all, delete-orphan", lazy="selectin")

    def file_keys(self) -> list[tuple[str, str]]:
        """``(name, storage_key)`` of the robot's files, for materialising its folder."""
        return [(f.name, f.file.storage_key) for f in self.files]


class RobotFile(Base):
    """One file of a robot (its role: robot_yaml, urdf or mesh), stored in the file store."""
    __tablename__ = "robot_files"
    __table_args__ = (UniqueConstraint("robot_id", "name"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    robot_id: Mapped[int] = mapped_column(ForeignKey("robots.id", ondelete="CASCADE"), index=True)
    file_id: Mapped[int] = mapped_column(ForeignKey("files.id"))
    #: validated client file name (never used to build a store path)
    name: Mapped[str] = mapped_column(String(128))
    role: Mapped[str] = mapped_column(String(20))  # robot_yaml | urdf | mesh
    file: Mapped[StoredFile] = relationship(lazy="joined")


class Protocol(Base):
    """A protocol definition synchronised from ``protocols/*.yaml``."""

    __tablename__ = "protocols"
    id: Mapped[str] = mapped_column(String(100), primary_key=True)
    title: Mapped[str] = mapped_column(String(300))
    definition: Mapped[dict[str, Any]]
    pi_programs: Mapped[list[Any]]
    sha256: Mapped[str] = mapped_column(String(64))
    updated_at: Mapped[datetime] = mapped_column(default=utcnow)


class Experiment(Base):
    """A robot on a protocol: its runs, score summary and publication state."""
    __tablename__ = "experiments"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    protocol_id: Mapped[str] = mapped_column(ForeignKey("protocols.id"), index=True)
    robot_id: Mapped[int] = mapped_column(ForeignKey("robots.id"), index=True)
    meta: Mapped[dict[str, Any]] = mapped_column("metadata")
    #: owning lab (None: rows made before accounts existed, moderated by admins only)
    lab_id: Mapped[int | None] = mapped_column(ForeignKey("labs.id"), index=True)
    #: readable by everyone (without login when ``public_read``); else by its lab and admins
    published: Mapped[bool] = mapped_column(default=False)
    #: free text its lab gives it, None when unset
    label: Mapped[str | None] = mapped_column(String(200))
    created_at: Mapped[datetime] = mapped_column(default=utcnow, index=True)


class Run(Base):
    """One run of an experiment: its condition, input files and PI jobs."""
    __tablename__ = "runs"
    id: Mapped[int] = mapped_column(primary_key=True)
    experiment_id: Mapped[int] = mapped_column(ForeignKey("experiments.id"), index=True)
    #: the run's condition (e.g. chair_height_pct, repetition)
    condition: Mapped[dict[str, Any]]
    lab_id: Mapped[int | None] = mapped_column(ForeignKey("labs.id"), index=True)
    #: set when its owner or an admin retracted it: kept (audit), left out of summaries and boards
    retracted_at: Mapped[datetime | None]
    retract_reason: Mapped[str | None] = mapped_column(Text)
    created_at: Mapped[datetime] = mapped_column(default=utcnow, index=True)
    files: Mapped[list[RunFile]] = relationship(cascade="all, delete-orphan", lazy="selectin")

    def input_keys(self) -> list[tuple[str, str]]:
        """``(file name, storage key)`` of each input file of the run."""
        return [(f.name, f.file.storage_key) for f in self.files if f.kind == "input"]
    jobs: Mapped[list[Job]] = relationship(lazy="selectin", order_by="Job.id")


class RunFile(Base):
    """An input file of a run (``kind='input'``, no job) or a file a job produced (``'output'``)."""

    __tablename__ = "run_files"
    __table_args__ = (UniqueConstraint("run_id", "kind", "job_id", "name"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("runs.id", ondelete="CASCADE"), index=True)
    file_id: Mapped[int] = mapped_column(ForeignKey("files.id"))
    job_id: Mapped[int | None] = mapped_column(ForeignKey("jobs.id"))
    name: Mapped[str] = mapped_column(String(128))
    kind: Mapped[str] = mapped_column(String(10))
    file: Mapped[StoredFile] = relationship(lazy="joined")


class Job(Base):
    """One PI program on one run. The database is the source of truth for its state."""

    __tablename__ = "jobs"
    __table_args__ = (Index("ix_jobs_status_id", "status", "id"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("runs.id"), index=True)
    pi_program: Mapped[str] = mapped_column(String(100))
    status: Mapped[str] = mapped_column(String(12), default=JobStatus.QUEUED)
    attempts: Mapped[int] = mapped_column(default=0)
    max_attempts: Mapped[int] = mapped_column(default=3)
    lease_owner: Mapped[str | None] = mapped_column(String(200))
    lease_expires_at: Mapped[datetime | None]
    heartbeat_at: Mapped[datetime | None]
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    started_at: Mapped[datetime | None]
    finished_at: Mapped[datetime | None]
    exit_code: Mapped[int | None]
    runner: Mapped[str | None] = mapped_column(String(20))
    #: the exact command (local) or image (docker)
    program: Mapped[str | None] = mapped_column(Text)
    #: pibench version (local) or image digest (docker)
    program_version: Mapped[str | None] = mapped_column(String(200))
    log: Mapped[str | None] = mapped_column(Text)
    error: Mapped[str | None] = mapped_column(Text)


class Result(Base):
    """One EUROBENCH PI value a job produced (the YAML document, type preserved); unique per job,
    so a job's results are stored once however often it is re-run.
    """

    __tablename__ = "results"
    __table_args__ = (UniqueConstraint("job_id", "pi_name"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    run_id: Mapped[int] = mapped_column(ForeignKey("runs.id"), index=True)
    job_id: Mapped[int] = mapped_column(ForeignKey("jobs.id"))
    pi_program: Mapped[str] = mapped_column(String(100))
    pi_name: Mapped[str] = mapped_column(String(128))
    pi_type: Mapped[str] = mapped_column(String(30))
    value: Mapped[dict[str, Any]]
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Lab(Base):
    """A group of users owning robots, experiments and runs (see docs/service.md, Accounts)."""

    __tablename__ = "labs"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(100), unique=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class User(Base):
    """A person of a lab: name, role (member or admin), optional password (scrypt hash)."""
    __tablename__ = "users"
    id: Mapped[int] = mapped_column(primary_key=True)
    lab_id: Mapped[int] = mapped_column(ForeignKey("labs.id"), index=True)
    name: Mapped[str] = mapped_column(String(100), unique=True)
    #: ``member`` (reads, writes its lab's data) or ``admin`` (moderates everything)
    role: Mapped[str] = mapped_column(String(10), default="member")
    #: ``scrypt$<n>$<r>$<p>$<salt hex>$<hash hex>``; None: no page login (tokens only)
    password_hash: Mapped[str | None] = mapped_column(String(300))
    disabled: Mapped[bool] = mapped_column(default=False)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    lab: Mapped[Lab] = relationship(lazy="joined")


class ApiToken(Base):
    """A bearer token; only its sha256 is stored (the token is shown once, when created)."""

    __tablename__ = "api_tokens"
    id: Mapped[int] = mapped_column(primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id"), index=True)
    name: Mapped[str] = mapped_column(String(100))
    token_sha256: Mapped[str] = mapped_column(String(64), unique=True)
    #: the token's first characters, to tell tokens apart in listings
    prefix: Mapped[str] = mapped_column(String(16))
    scope: Mapped[str] = mapped_column(String(10))  # read | write | admin
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    last_used_at: Mapped[datetime | None]
    revoked_at: Mapped[datetime | None]
    user: Mapped[User] = relationship(lazy="joined")


class WebSession(Base):
    """A page login: the cookie's sha256 and the CSRF token its forms carry."""

    __tablename__ = "web_sessions"
    id: Mapped[int] = mapped_column(primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id"), index=True)
    cookie_sha256: Mapped[str] = mapped_column(String(64), unique=True)
    csrf_token: Mapped[str] = mapped_column(String(64))
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    expires_at: Mapped[datetime]
    user: Mapped[User] = relationship(lazy="joined")


class AuditEvent(Base):
    """One change: who (user, lab, token), what (action on a target) and its details."""

    __tablename__ = "audit_events"
    id: Mapped[int] = mapped_column(primary_key=True)
    at: Mapped[datetime] = mapped_column(default=utcnow, index=True)
    user_id: Mapped[int | None] = mapped_column(ForeignKey("users.id"))
    lab_id: Mapped[int | None] = mapped_column(ForeignKey("labs.id"), index=True)
    token_id: Mapped[int | None] = mapped_column(ForeignKey("api_tokens.id"))
    action: Mapped[str] = mapped_column(String(50))
    target_type: Mapped[str] = mapped_column(String(30))
    target_id: Mapped[str | None] = mapped_column(String(100))
    detail: Mapped[dict[str, Any]]
