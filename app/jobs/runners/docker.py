"""Docker runner: ``run_pi`` in the PI image through the Docker Engine API (Docker or podman).

The container sees the inputs read-only at ``/in`` and writes to ``/out``; no network, all
capabilities dropped, ``no-new-privileges``, read-only root file system (a small ``/tmp``
tmpfs), memory (= memory + swap), CPU and pids limits, a fixed non-root uid
(``Settings.pi_container_user``, never the caller's: a service running as root must not run PIs
as root). On timeout, cancellation or output past the cap it is killed; it is always removed
(``force=True``). The image digest is recorded with the job. ``DOCKER_HOST`` selects the engine
(e.g. ``unix:///run/podman/podman.sock`` for ``podman system service``).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from typing import Any

from app.core.config import Settings
from app.jobs.runners.base import Runner, RunnerResult, RunSpec, cap_text, dir_size, exit_error

#: tmpfs of the container's ``/tmp`` (matplotlib's config dir, Python's temp files)
TMPFS_BYTES = 64 * 1024 * 1024


def _docker_client():
    import docker

    return docker.from_env()


class DockerRunner(Runner):
    """Runs the PI program in a container of the PI image: no network, read-only root, memory, CPU,
    PID and output limits.
    """
    name = "docker"

    def __init__(self, image: str, timeout: float, memory_bytes: int, cpus: float, pids: int,
                 output_bytes: int, log_bytes: int, user: str = "10001:10001",
                 client_factory: Callable[[], Any] = _docker_client, poll: float = 0.2) -> None:
        self.image = image
        self.timeout = timeout
        self.memory_bytes = memory_bytes
        self.cpus = cpus
        self.pids = pids
        self.output_bytes = output_bytes
        self.log_bytes = log_bytes
        self.user = user
        self.client_factory = client_factory
        self.poll = poll
        self._client = None

    @classmethod
    def from_settings(cls, settings: Settings, **kwargs: Any) -> DockerRunner:
        """A runner with the image and limits of ``settings``."""
        return cls(settings.pi_image, settings.job_timeout, settings.job_memory_bytes,
                   settings.job_cpus, settings.job_pids, settings.job_output_bytes,
                   settings.job_log_bytes, settings.pi_container_user, **kwargs)

    @property
    def client(self):
        """One Engine API client per runner (its HTTP connection pool is reused across jobs)."""
        if self._client is None:
            self._client = self.client_factory()
        return self._client

    def container_args(self, spec: RunSpec) -> dict[str, Any]:
        """The exact keyword arguments of ``client.containers.run``."""
        in_dir = spec.inputs[0].parent
        return {
            "image": self.image,
            "command": ["run_pi", spec.pi_program, *[f"/in/{p.name}" for p in spec.inputs], "/out"],
            "volumes": {str(in_dir): {"bind": "/in", "mode": "ro"},
                        str(spec.out_dir): {"bind": "/out", "mode": "rw"}},
            "working_dir": "/out",
            # both: podman's Docker API ignores NetworkDisabled and attaches its default network
            "network_disabled": True,
            "network_mode": "none",
            "cap_drop": ["ALL"],
            "security_opt": ["no-new-privileges"],
            "read_only": True,
            "tmpfs": {"/tmp": f"rw,size={TMPFS_BYTES}"},
            "user": self.user,
            "mem_limit": self.memory_bytes,
            "memswap_limit": self.memory_bytes,
            "nano_cpus": int(self.cpus * 1e9),
            "pids_limit": self.pids,
            "environment": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "HOME": "/tmp"},
            "labels": {"pibench.pi_program": spec.pi_program},
            "detach": True,
        }

    def run(self, spec: RunSpec) -> RunnerResult:
        """Run ``spec`` in a new container; container and engine errors become a result with
        ``error``.
        """
        import docker.errors

        try:
            image = self.client.images.get(self.image)
        except docker.errors.ImageNotFound:
            return RunnerResult(None, "", self.image, None, f"image {self.image!r} not found")
        digest = (image.attrs.get("RepoDigests") or [image.id])[0]
        # the container's user is not the service's: it may write /out, nothing else of the job dir
        os.chmod(spec.out_dir, 0o777)
        container = self.client.containers.run(**self.container_args(spec))
        try:
            exit_code, error = self._wait(container, spec)
            log = container.logs(stdout=True, stderr=True)
            if error is None and exit_code != 0:
                error = self._memory_error(container, exit_code)
        finally:
            container.remove(force=True)
        return RunnerResult(exit_code, cap_text(log, self.log_bytes), self.image, digest,
                            error or exit_error(exit_code))

    def _over_cap(self, spec: RunSpec) -> str | None:
        if dir_size(spec.out_dir) > self.output_bytes:
            return f"output exceeds the cap of {self.output_bytes} bytes"
        return None

    def _memory_error(self, container, exit_code: int) -> str | None:
        """The error of an out-of-memory kill: the engine's ``OOMKilled``, or else a SIGKILL
        (exit code 137) the runner did not send (podman on cgroup v1 does not report OOM kills).
        """
        container.reload()
        if container.attrs.get("State", {}).get("OOMKilled"):
            return f"the PI program exceeded its memory limit of {self.memory_bytes} bytes"
        if exit_code == 128 + 9:
            return (f"the PI program was killed (SIGKILL, exit code 137), most likely past its "
                    f"memory limit of {self.memory_bytes} bytes")
        return None

    def _wait(self, container, spec: RunSpec) -> tuple[int | None, str | None]:
        """Exit code and the limit that stopped the container, if any (the output cap is checked
        while it runs and once more after it exits).
        """
        import docker.errors
        import requests

        deadline = time.monotonic() + self.timeout
        while True:
            try:
                exit_code = int(container.wait(timeout=self.poll)["StatusCode"])
                return exit_code, self._over_cap(spec)
            except (requests.exceptions.ReadTimeout, requests.exceptions.ConnectionError):
                pass
            reason = None
            if time.monotonic() > deadline:
                reason = f"timed out after {self.timeout:g} s"
            elif spec.cancel.is_set():
                reason = "stopped: the job was cancelled or its lease was lost"
            else:
                reason = self._over_cap(spec)
            if reason:
                try:
                    container.kill()
                except docker.errors.APIError:
                    pass  # exited meanwhile; removal below is forced anyway
                return None, reason
