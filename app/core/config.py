"""Service settings from environment variables (prefix ``PIBENCH_``) and an optional ``.env`` file.

Sizes are in bytes, durations in seconds.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from pi_algorithms.protocol.schema import protocols_dir

MiB = 1024 * 1024
GiB = 1024 * MiB


class Settings(BaseSettings):
    """All knobs of the service; every field maps to ``PIBENCH_<FIELD>`` (case-insensitive)."""

    model_config = SettingsConfigDict(env_prefix="PIBENCH_", env_file=".env", extra="ignore")

    data_dir: Path = Field(Path("pibench-data"), description="file store + default SQLite database")
    database_url: str | None = Field(None, description="SQLAlchemy URL; default sqlite:///<data_dir>/pibench.db")
    #: the protocol files; the same variable (``PIBENCH_PROTOCOLS_DIR``) as the command line's,
    #: default the package's bundled protocols (pi_algorithms.protocol.protocols_dir)
    protocols_dir: Path = Field(default_factory=protocols_dir)

    # uploads
    max_file_bytes: int = 64 * MiB
    max_request_bytes: int = 256 * MiB
    max_files_per_request: int = 64
    #: a URDF larger than this, or with more links or joints, is refused before it is parsed
    max_urdf_bytes: int = 8 * MiB
    max_urdf_links: int = 1000

    # parse workers (app.services.isolation): URDF model building and run validation
    parse_workers: int = Field(1, ge=1)
    parse_timeout: float = 60.0
    parse_memory_bytes: int = 3072 * MiB

    # PI manager
    job_backend: Literal["embedded", "celery", "none"] = "embedded"
    workers: int = Field(2, ge=0, description="in-process worker threads of the embedded backend")
    runner: Literal["local", "docker"] = "local"
    #: programs run on every run besides the protocol's ``pi_algo`` ones (``balance`` writes the
    #: per-frame metrics table and the balance PIs of ``pibench compute``)
    base_programs: list[str] = ["balance"]
    #: local runner: the command prefix; the runner appends ``PI_NAME <inputs...> <out_dir>``
    pi_command: list[str] = [sys.executable, "-m", "pi_algorithms.cli", "run_pi"]
    #: local runner: fork each program from one of ``workers`` warm processes that imported
    #: ``pi_preload`` once (when ``pi_command`` runs this interpreter; app.jobs.runners.local);
    #: false: a fresh interpreter per program
    pi_warm: bool = True
    pi_preload: list[str] = ["pi_algorithms.preload"]
    #: local runner, warm: ``MODULE:FUNCTION`` called with a run's input files in its run process
    #: before its programs fork from it (what they share, computed once; None: nothing)
    pi_prepare: str | None = "pi_algorithms.preload:prepare"
    #: local runner, warm: how many programs of a run its run process runs at once (default:
    #: the cores this process may use)
    pi_parallel: int = Field(default_factory=lambda: len(os.sched_getaffinity(0)), ge=1)
    #: docker runner: the image holding ``run_pi``
    pi_image: str = "pibench/pi:latest"
    #: docker runner: ``uid:gid`` of the PI container, never root (the images' user is 10001)
    pi_container_user: str = Field("10001:10001", pattern=r"^[1-9][0-9]*:[1-9][0-9]*$")
    job_timeout: float = 600.0
    job_memory_bytes: int = 2048 * MiB
    job_output_bytes: int = 128 * MiB
    job_log_bytes: int = 256 * 1024
    job_cpus: float = 1.0
    job_pids: int = 256
    lease_seconds: float = 30.0
    heartbeat_seconds: float = 5.0
    sweep_seconds: float = 5.0
    poll_seconds: float = 0.5
    max_attempts: int = 3
    #: root of the per-job temp dirs (default ``<system temp>/pibench-jobs``); keep it on a local
    #: disk
    job_work_dir: Path | None = None

    # accounts (docs/service.md, "Accounts and access")
    #: ``local``: requests without credentials from a non-browser client act as the local admin,
    #: and pages opened on a loopback address log in as it; ``tokens``: every write needs a token
    #: or a page login; ``auto``: what ``pibench serve`` picks from its bind address (local on
    #: loopback, tokens elsewhere), tokens for an app built otherwise
    auth: Literal["auto", "local", "tokens"] = "auto"
    #: published robots, experiments, runs and leaderboards readable without login
    public_read: bool = True
    #: further origins (``https://host[:port]``) whose state-changing requests are accepted
    #: besides the request's own (a reverse proxy that rewrites Host)
    trusted_origins: list[str] = []
    session_hours: float = 12.0
    #: writes per token (or page login) and minute, and the burst allowed above that rate
    write_rate_per_minute: float = Field(120.0, gt=0)
    write_burst: int = Field(60, ge=1)
    #: per-lab quotas (0: none): bytes of uploaded robot and run files, runs per 24 h
    lab_quota_bytes: int = Field(50 * GiB, ge=0)
    lab_runs_per_day: int = Field(5000, ge=0)

    @property
    def db_url(self) -> str:
        """The database URL actually used."""
        if self.database_url:
            return self.database_url
        return f"sqlite:///{(self.data_dir / 'pibench.db').resolve()}"

    @property
    def auth_mode(self) -> Literal["local", "tokens"]:
        """The access mode in force: ``auto`` means tokens here (``pibench serve`` resolves it
        from its bind address first).
        """
        return "local" if self.auth == "local" else "tokens"

    @property
    def admin_credentials_file(self) -> Path:
        """Where the first start writes the local admin's token and password (mode 0600)."""
        return self.data_dir / "admin-credentials.txt"

    @property
    def work_root(self) -> Path:
        """Root of the per-job temp dirs (see app.storage.workdir)."""
        return self.job_work_dir or Path(tempfile.gettempdir()) / "pibench-jobs"

    @property
    def store_dir(self) -> Path:
        """Root of the content-addressed file store."""
        return self.data_dir / "store"


def get_settings() -> Settings:
    """Settings read from the environment now (not cached: tests and commands build their own)."""
    return Settings()
