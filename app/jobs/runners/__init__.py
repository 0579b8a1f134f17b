"""Runners execute one PI program: ``run_pi PI_NAME <inputs...> <out_dir>``."""

from __future__ import annotations

from app.core.config import Settings
from app.jobs.runners.base import Runner, RunnerResult, RunSpec
from pi_algorithms.extras import require_extra


def make_runner(settings: Settings) -> Runner:
    """The runner chosen by ``settings.runner``."""
    if settings.runner == "docker":
        require_extra("docker", "PIBENCH_RUNNER=docker")
        from app.jobs.runners.docker import DockerRunner

        return DockerRunner.from_settings(settings)
    from app.jobs.runners.local import LocalRunner

    return LocalRunner.from_settings(settings)


__all__ = ["Runner", "RunnerResult", "RunSpec", "make_runner"]
