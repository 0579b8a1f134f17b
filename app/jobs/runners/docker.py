"""Docker runner: the PI programs of a job in the PI image through the Docker Engine API (Docker
or podman), all programs of one run in ONE container.

The container runs the batch entry point (``runners.zygote --batch``): it imports the libraries
once, then runs ``run_pi PI /in/... /out/<job>/out`` for each program in a forked child (own
process group, killed past ``timeout``), its log in ``/out/<job>/program.log``, and reports each
exit code. The container sees the inputs read-only at ``/in`` and writes to ``/out`` (the job
folders); no network, all capabilities dropped, ``no-new-privileges``, read-only root file system
(a small ``/tmp`` tmpfs), memory (= memory + swap), CPU and pids limits, a fixed non-root uid
(``Settings.pi_container_user``, never the caller's: a service running as root must not run PIs
as root); the programs run one after the other, so each has the limits to itself. On a cancel,
an output past the cap or the batch's own deadline it is killed (the programs already done keep
their results); it is always removed (``force=True``). The image digest is recorded with every
job. ``DOCKER_HOST`` selects the engine (e.g. ``unix:///run/podman/podman.sock`` for ``podman
system service``).
"""

from __future__ import annotations

import json
import logging
import os
import queue
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from app.core.config import Settings
from app.jobs.runners.base import (
    ResultHandler,
    Runner,
    RunnerResult,
    RunSpec,
    cap_text,
    dir_size,
    exit_error,
)
from app.jobs.runners.warm_container import MOUNT, WarmContainer, WarmContainerError

log = logging.getLogger("pibench.jobs")

#: tmpfs of the container's ``/tmp`` (matplotlib's config dir, Python's temp files)
TMPFS_BYTES = 64 * 1024 * 1024
#: the image's batch entry point (Dockerfile: a link to the installed app/jobs/runners/zygote.py)
IMAGE_ZYGOTE = "/opt/pibench/zygote.py"
#: modules the entry point imports once for all the programs of a container
PRELOAD = ("pi_algorithms.preload",)
#: what the programs of a run share, computed once in the container before they fork
#: (``$PIBENCH_PREPARE`` of the batch mode, the run requests' ``prepare`` in a warm container)
PREPARE = "pi_algorithms.preload:prepare"
#: a program's log, beside its output folder (as the local runner keeps it)
LOG = "program.log"
#: the container's own start-up and imports, on top of the programs' timeouts (s)
START_SECONDS = 60.0


def _docker_client():
    import docker

    return docker.from_env()


class DockerRunner(Runner):
    """Runs the PI program in a container of the PI image: no network, read-only root, memory, CPU,
    PID and output limits.
    """
    name = "docker"
    batches = True

    def __init__(self, image: str, timeout: float, memory_bytes: int, cpus: float, pids: int,
                 output_bytes: int, log_bytes: int, user: str = "10001:10001",
                 client_factory: Callable[[], Any] = _docker_client, poll: float = 0.2,
                 warm_root: Path | None = None) -> None:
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
        #: warm containers (``runners.warm_container``), their exchange folders below this root;
        #: None, or a service running as the containers' own uid: one container per run
        self.warm_root = warm_root if os.geteuid() != int(user.split(":")[0]) else None
        self._warm_idle: queue.SimpleQueue[WarmContainer] = queue.SimpleQueue()
        self._warm_all: list[WarmContainer] = []

    @classmethod
    def from_settings(cls, settings: Settings, **kwargs: Any) -> DockerRunner:
        """A runner with the image and limits of ``settings``."""
        kwargs.setdefault("warm_root", settings.work_root if settings.pi_warm else None)
        return cls(settings.pi_image, settings.job_timeout, settings.job_memory_bytes,
                   settings.job_cpus, settings.job_pids, settings.job_output_bytes,
                   settings.job_log_bytes, settings.pi_container_user, **kwargs)

    @property
    def client(self):
        """One Engine API client per runner (its HTTP connection pool is reused across jobs)."""
        if self._client is None:
            self._client = self.client_factory()
        return self._client

    def close(self) -> None:
        """End the warm containers; close the Engine API client (made again on the next job)."""
        while self._warm_all:
            self._warm_all.pop().close()
        if self._client is not None:
            self._client.close()
            self._client = None

    def container_args(self, specs: list[RunSpec]) -> dict[str, Any]:
        """The exact keyword arguments of ``client.containers.run`` for the programs ``specs``
        (one job each, inputs shared) in one container.
        """
        in_dir, jobs_dir = specs[0].inputs[0].parent, _jobs_dir(specs)
        return {
            **self._hardened(["--batch", json.dumps(self.batch_requests(specs))]),
            "volumes": {str(in_dir): {"bind": "/in", "mode": "ro"},
                        str(jobs_dir): {"bind": "/out", "mode": "rw"}},
            "working_dir": "/out",
            "labels": {"pibench.pi_program": ",".join(spec.pi_program for spec in specs)},
        }

    def _hardened(self, mode: list[str]) -> dict[str, Any]:
        """The container arguments of both modes: the entry point in ``mode``, no network, no
        capabilities, read-only root, the limits, the fixed user.
        """
        return {
            "image": self.image,
            "command": ["python", "-P", IMAGE_ZYGOTE, *mode, *PRELOAD],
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
            "environment": {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "HOME": "/tmp",
                            "PIBENCH_PREPARE": PREPARE},
            "detach": True,
        }

    def batch_requests(self, specs: list[RunSpec]) -> list[dict[str, Any]]:
        """The entry point's requests (``runners.zygote`` batch mode), container paths: each
        program ``run_pi PI /in/... /out/<job>/out`` in ``/out/<job>``, its log there.
        """
        requests = self._requests(specs, "/in", [f"/out/{s.out_dir.parent.name}" for s in specs])
        requests[0]["inputs"] = [f"/in/{p.name}" for p in specs[0].inputs]  # $PIBENCH_PREPARE's
        return requests

    def _requests(self, specs: list[RunSpec], in_dir: str, jobs: list[str]) -> list[dict]:
        """Each program ``run_pi PI <in_dir>/... <job>/out`` in its container folder ``job``."""
        return [{"key": key, "argv": ["run_pi", spec.pi_program,
                                      *[f"{in_dir}/{p.name}" for p in spec.inputs], f"{job}/out"],
                 "cwd": job, "log": f"{job}/{LOG}", "env": None, "memory_bytes": None,
                 "timeout": self.timeout}
                for key, (spec, job) in enumerate(zip(specs, jobs, strict=True))]

    def run(self, spec: RunSpec) -> RunnerResult:
        """Run one program: a container of its own (see :meth:`run_batch`)."""
        return self.run_batch([spec])[0]

    def run_batch(self, specs: list[RunSpec], on_result: ResultHandler | None = None
                  ) -> list[RunnerResult]:
        """Every program of ``specs`` in one container, one after the other (libraries imported
        once); a result per spec, in order, all known when the container is done (``on_result``
        is not called).
        """
        import docker.errors

        try:
            image = self.client.images.get(self.image)
        except docker.errors.ImageNotFound:
            missing = RunnerResult(None, "", self.image, None, f"image {self.image!r} not found")
            return [missing] * len(specs)
        digest = (image.attrs.get("RepoDigests") or [image.id])[0]
        warm = self._warm_container() if self.warm_root is not None else None
        if warm is not None:
            return self._run_warm(warm, specs)
        # the container's user is not the service's: it may write the job folders, nothing else
        for spec in specs:
            for path in (spec.out_dir.parent.parent, spec.out_dir.parent, spec.out_dir):
                os.chmod(path, 0o777)
        container = self.client.containers.run(**self.container_args(specs))
        try:
            exit_code, stopped = self._wait(container, specs)
            replies = _replies(container.logs(stdout=True, stderr=False))
            container_log = container.logs(stdout=False, stderr=True)
            failed = exit_code not in (0, None)
            memory = self._memory_error(container, exit_code) if failed and exit_code else None
        finally:
            container.remove(force=True)
        results = []
        for key, spec in enumerate(specs):
            code, error = self._program_outcome(key, spec, replies.get(key), stopped, memory,
                                                exit_code)
            log = _read(spec.out_dir.parent / LOG) + (container_log if error else b"")
            results.append(RunnerResult(code, cap_text(log, self.log_bytes), self.image, digest,
                                        error))
        return results

    def _warm_container(self) -> WarmContainer | None:
        """An idle warm container, or a new one; None when none can start (then, and from then
        on, one container per run).
        """
        try:
            return self._warm_idle.get_nowait()
        except queue.Empty:
            pass
        if self.warm_root is None:
            return None
        try:
            warm = WarmContainer(self.client, self.image, self._hardened(["--fifos", MOUNT]),
                                 self.warm_root, START_SECONDS)
        except WarmContainerError as exc:
            log.warning("one PI container per run from now on: %s", exc)
            self.warm_root = None
            return None
        self._warm_all.append(warm)
        return warm

    def _run_warm(self, warm: WarmContainer, specs: list[RunSpec]) -> list[RunnerResult]:
        """Every program of ``specs`` in the warm container, one after the other (see
        ``runners.warm_container``); a result per spec, in order.
        """
        batch = warm.make_batch(specs)
        inside = f"{MOUNT}/{batch.name}"
        try:
            requests = self._requests(specs, f"{inside}/in",
                                      [f"{inside}/jobs/job{key}" for key in range(len(specs))])
            run = warm.request(batch, requests, PREPARE)
            deadline = time.monotonic() + self.timeout * (len(specs) + 1)
            stopped: tuple[int | None, str] | None = None
            while run.running(self.poll) and stopped is None:
                stopped = self._warm_stop(warm, batch, specs, deadline)
            if stopped is not None:
                run.kill()
            for key, spec in enumerate(specs):
                warm.take_outputs(batch, key, spec, LOG)
            run_log = _read(batch / "run.log")
        finally:
            warm.remove_batch(batch)
        if run.lost or stopped is not None:
            self._warm_all.remove(warm)
            warm.close()
        else:
            self._warm_idle.put(warm)
        results = []
        for key, spec in enumerate(specs):
            code, error = self._program_outcome(key, spec, run.ended.get(key), stopped, None, None)
            log_bytes = _read(spec.out_dir.parent / LOG) + (run_log if error else b"")
            results.append(RunnerResult(code, cap_text(log_bytes, self.log_bytes), self.image,
                                        warm.digest, error, (run.ended.get(key) or {}).get("cpu"),
                                        run.prepare_cpu))
        return results

    def _warm_stop(self, warm: WarmContainer, batch: Path, specs: list[RunSpec],
                   deadline: float) -> tuple[int | None, str] | None:
        """Why the warm container must be stopped now: ``(index of the job, reason)``, or None."""
        if time.monotonic() > deadline:
            return None, f"timed out after {self.timeout * (len(specs) + 1):g} s (the batch of " \
                         f"{len(specs)} program(s) in the warm container)"
        for key, spec in enumerate(specs):
            if spec.cancel.is_set():
                return key, "stopped: the job was cancelled or its lease was lost"
            if warm.job_bytes(batch, key) > self.output_bytes:
                return key, f"output exceeds the cap of {self.output_bytes} bytes"
        return None

    def _program_outcome(self, key: int, spec: RunSpec, reply: dict | None, stopped: tuple | None,
                         memory: str | None, container_exit: int | None
                         ) -> tuple[int | None, str | None]:
        """Exit code and error of program ``key``: its reply, or why the container ended first."""
        if reply is not None:
            code = reply["exit"]
            if reply["timed_out"]:
                return code, f"timed out after {self.timeout:g} s"
            over = self._over_cap(spec)
            if over:
                return code, over
            if code == -9:  # a SIGKILL the entry point did not send: the container's memory limit
                return code, memory or self._memory_message(killed=True)
            return code, exit_error(code)
        if stopped is not None:
            culprit, reason = stopped
            if culprit in (None, key):
                return None, reason
            return None, f"not run: the container was stopped because of another job ({reason})"
        if memory:
            return container_exit, memory
        return container_exit, (f"the PI container ended before this program reported "
                                f"(exit code {container_exit}, see the log)")

    def _over_cap(self, spec: RunSpec) -> str | None:
        if dir_size(spec.out_dir.parent) > self.output_bytes:
            return f"output exceeds the cap of {self.output_bytes} bytes"
        return None

    def _memory_message(self, killed: bool) -> str:
        if killed:
            return (f"the PI program was killed (SIGKILL, exit code 137), most likely past its "
                    f"memory limit of {self.memory_bytes} bytes")
        return f"the PI program exceeded its memory limit of {self.memory_bytes} bytes"

    def _memory_error(self, container, exit_code: int) -> str | None:
        """The error of an out-of-memory kill: the engine's ``OOMKilled``, or else a SIGKILL
        (exit code 137) the runner did not send (podman on cgroup v1 does not report OOM kills).
        """
        container.reload()
        if container.attrs.get("State", {}).get("OOMKilled"):
            return self._memory_message(killed=False)
        if exit_code == 128 + 9:
            return self._memory_message(killed=True)
        return None

    def _wait(self, container, specs: list[RunSpec]) -> tuple[int | None, tuple | None]:
        """The container's exit code, or None and ``(index of the job that caused it or None,
        reason)`` when the runner stopped it: past the whole batch's time, a job cancelled, an
        output past the cap (checked while it runs).
        """
        import docker.errors
        import requests

        limit = self.timeout * len(specs) + START_SECONDS
        deadline = time.monotonic() + limit
        while True:
            try:
                return int(container.wait(timeout=self.poll)["StatusCode"]), None
            except (requests.exceptions.ReadTimeout, requests.exceptions.ConnectionError):
                pass
            stopped: tuple[int | None, str] | None = None
            if time.monotonic() > deadline:
                stopped = (None, f"timed out after {limit:g} s (the container of {len(specs)} "
                                 "program(s))")
            for key, spec in enumerate(specs):
                if stopped is not None:
                    break
                if spec.cancel.is_set():
                    stopped = (key, "stopped: the job was cancelled or its lease was lost")
                elif reason := self._over_cap(spec):
                    stopped = (key, reason)
            if stopped:
                try:
                    container.kill()
                except docker.errors.APIError:
                    pass  # exited meanwhile; removal below is forced anyway
                return None, stopped


def _jobs_dir(specs: list[RunSpec]) -> Path:
    """The folder holding every spec's job folder (``<job>/out`` and ``<job>/program.log``)."""
    parents = {spec.out_dir.parent.parent for spec in specs}
    if len(parents) != 1 or len({spec.out_dir.parent.name for spec in specs}) != len(specs):
        raise ValueError("the programs of one container need distinct job folders in one folder")
    return parents.pop()


def _replies(stdout: bytes) -> dict[int, dict]:
    """The entry point's reply lines by request key (a line that is not one is ignored)."""
    replies = {}
    for line in stdout.decode("utf-8", errors="replace").splitlines():
        try:
            reply = json.loads(line)
            replies[int(reply["key"])] = reply
        except (ValueError, KeyError, TypeError):
            continue
    return replies


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except FileNotFoundError:
        return b""
