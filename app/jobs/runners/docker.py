"""Docker runner: ``run_pi`` in the PI image through the Docker SDK.

The container sees the inputs read-only at ``/in`` and writes to ``/out``; no network, all
capabilities dropped, ``no-new-privileges``, read-only root file system, memory/CPU/pids limits,
the caller's uid. On timeout or cancellation it is killed; it is always removed (``force=True``).
The image digest is recorded with the job.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from app.core.config import Settings
from app.jobs.runners.base import Runner, RunnerResult, RunSpec, cap_text, dir_size, exit_error


def _docker_client():
    import docker

    return docker.from_env()


class DockerRunner(Runner):
    name = "docker"

    def __init__(self, image: str, timeout: float, memory_bytes: int, cpus: float, pids: int,
                 output_bytes: int, log_bytes: int,
                 client_factory: Callable[[], Any] = _docker_client, poll: float = 1.0) -> None:
        self.image = image
        self.timeout = timeout
        self.memory_bytes = memory_bytes
        self.cpus = cpus
        self.pids = pids
        self.output_bytes = output_bytes
        self.log_bytes = log_bytes
        self.client_factory = client_factory
        self.poll = poll

    @classmethod
    def from_settings(cls, settings: Settings, **kwargs: Any) -> DockerRunner:
        return cls(settings.pi_image, settings.job_timeout, settings.job_memory_bytes,
                   settings.job_cpus, settings.job_pids, settings.job_output_bytes,
                   settings.job_log_bytes, **kwargs)

    def container_args(self, spec: RunSpec) -> dict[str, Any]:
        """The exact keyword arguments of ``client.containers.run``."""
        in_dir = spec.inputs[0].parent
        return {
            "image": self.image,
            "command": ["run_pi", spec.pi_program, *[f"/in/{p.name}" for p in spec.inputs], "/out"],
            "volumes": {str(in_dir): {"bind": "/in", "mode": "ro"},
                        str(spec.out_dir): {"bind": "/out", "mode": "rw"}},
            "working_dir": "/out",
            "network_disabled": True,
            "cap_drop": ["ALL"],
            "security_opt": ["no-new-privileges"],
            "read_only": True,
            "tmpfs": {"/tmp": "rw,size=64m"},
            "user": f"{os.getuid()}:{os.getgid()}",
            "mem_limit": self.memory_bytes,
            "memswap_limit": self.memory_bytes,
            "nano_cpus": int(self.cpus * 1e9),
            "pids_limit": self.pids,
            "environment": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "HOME": "/tmp"},
            "labels": {"pibench.pi_program": spec.pi_program},
            "detach": True,
        }

    def run(self, spec: RunSpec) -> RunnerResult:
        import docker.errors

        client = self.client_factory()
        try:
            image = client.images.get(self.image)
        except docker.errors.ImageNotFound:
            return RunnerResult(None, "", self.image, None, f"image {self.image!r} not found")
        digest = (image.attrs.get("RepoDigests") or [image.id])[0]
        container = client.containers.run(**self.container_args(spec))
        try:
            exit_code, error = self._wait(container, spec)
            log = container.logs(stdout=True, stderr=True)
        finally:
            container.remove(force=True)
        return RunnerResult(exit_code, cap_text(log, self.log_bytes), self.image, digest,
                            error or exit_error(exit_code))

    def _wait(self, container, spec: RunSpec) -> tuple[int | None, str | None]:
        import docker.errors
        import requests

        deadline = time.monotonic() + self.timeout
        while True:
            try:
                return int(container.wait(timeout=self.poll)["StatusCode"]), None
            except (requests.exceptions.ReadTimeout, requests.exceptions.ConnectionError):
                pass
            reason = None
            if time.monotonic() > deadline:
                reason = f"timed out after {self.timeout:g} s"
            elif spec.cancel.is_set():
                reason = "stopped: the job was cancelled or its lease was lost"
            elif dir_size(spec.out_dir) > self.output_bytes:
                reason = f"output exceeds the cap of {self.output_bytes} bytes"
            if reason:
                try:
                    container.kill()
                except docker.errors.APIError:
                    pass  # exited meanwhile; removal below is forced anyway
                return None, reason
