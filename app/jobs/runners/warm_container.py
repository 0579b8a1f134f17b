"""A long-lived PI container that runs the docker runner's batches (``DockerRunner(warm=True)``):
the container's start and its imports (seconds each) are paid once, not once per run.

The container has the hardening of the one-container-per-run mode (no network, all capabilities
dropped, ``no-new-privileges``, read-only root, a small ``/tmp`` tmpfs, memory, CPU and pids
limits, the fixed non-root uid) and sees one folder of the service, its exchange folder, at
``/x``. Its main process (PID 1, ``runners.zygote --fifos /x``) imported the libraries once and
reads run requests from the FIFO ``/x/requests``, replies on ``/x/replies``; each run is a
forked run process that prepares the run's shared result and forks its programs one after the
other (as the local runner's warm processes do).

For each batch the runner makes ``/x/b<n>``: ``in/`` with the run's input files (hard links,
or copies), owned by the service and not writable by the container's user, and one
``jobs/job<k>/`` per program that it may write (its ``out/``, its log). Untrusted input never
chooses a path: the runner names every folder, and takes the outputs back by opening
``out/`` without following a link. Between two batches the container's main process kills
every other process of the container and empties ``/tmp``, and the batch folder is removed,
so nothing of one run reaches the next; the main process is not dumpable (its programs cannot
trace it). The read-only inputs rest on file permissions: a service running as the container's
own uid gets the one-container-per-run mode instead. A cancel, an output past the cap or a
batch past its time kills the container (the next batch starts another); so does the runner's
``close``.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import select
import shutil
import time
import uuid
from pathlib import Path
from typing import Any

from app.jobs.runners.base import RunSpec, dir_size
from app.jobs.runners.forked import ForkedRun
from app.storage.workdir import LOCK, remove_orphans

#: the container's view of the exchange folder
MOUNT = "/x"
#: the label of warm containers (its value: the image)
LABEL = "pibench.warm"


class WarmContainerError(RuntimeError):
    """The warm container could not start or serve (the runner then runs one container per run)."""


class WarmContainer:
    """One running PI container with its exchange folder (``root/warm-<id>``) and FIFOs."""

    def __init__(self, client, image: str, container_args: dict[str, Any], root: Path,
                 start_seconds: float) -> None:
        remove_orphans(root, "warm-*")  # those of killed runners (their containers ended)
        self.folder = root / f"warm-{uuid.uuid4().hex[:12]}"
        self.folder.mkdir(parents=True)
        self.folder.chmod(0o755)
        # held while this runner lives: the folder is an orphan once the lock can be taken
        self._lock = os.open(self.folder / LOCK, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
        fcntl.flock(self._lock, fcntl.LOCK_EX)
        for fifo in ("requests", "replies"):
            os.mkfifo(self.folder / fifo, 0o600)
        # the container's user reads the requests and writes the replies, nothing else of these
        os.chmod(self.folder / "requests", 0o644)
        os.chmod(self.folder / "replies", 0o622)
        self._replies = os.fdopen(os.open(self.folder / "replies", os.O_RDONLY | os.O_NONBLOCK),
                                  "rb", buffering=0)
        self._batches = 0
        # removed when it ends by itself too (its runner's process was killed: EOF on requests)
        args = {**container_args, "volumes": {str(self.folder): {"bind": MOUNT, "mode": "rw"}},
                "labels": {LABEL: image}, "auto_remove": True}
        self.container = client.containers.run(**args)
        try:
            self._requests = self._open_requests(time.monotonic() + start_seconds)
            os.set_blocking(self._replies.fileno(), True)  # EOF once the container is gone
            if json.loads(self._replies.readline() or b"{}").get("ready") is not True:
                raise WarmContainerError("the warm PI container did not report ready")
        except BaseException:
            self.close()
            raise
        image_attrs = client.images.get(image).attrs
        self.digest = (image_attrs.get("RepoDigests") or [image_attrs.get("Id")])[0]

    def _open_requests(self, deadline: float):
        """The write end of the requests FIFO, once the container opened its read end; then wait
        for its first reply line (the ready line).
        """
        while True:
            try:
                fd = os.open(self.folder / "requests", os.O_WRONLY | os.O_NONBLOCK)
                break
            except OSError as exc:
                if exc.errno != errno.ENXIO:
                    raise
            self._check_alive(deadline)
            time.sleep(0.05)
        os.set_blocking(fd, True)
        while not select.select([self._replies], [], [], 0.2)[0]:
            self._check_alive(deadline)
        return os.fdopen(fd, "wb", buffering=0)

    def _check_alive(self, deadline: float) -> None:
        if time.monotonic() > deadline:
            raise WarmContainerError("the warm PI container did not start in time")
        self.container.reload()
        if self.container.status in ("exited", "dead", "removing"):
            raise WarmContainerError("the warm PI container ended while starting (an image "
                                     "without the warm entry point?)")

    def make_batch(self, specs: list[RunSpec]) -> Path:
        """A fresh batch folder: the inputs (read-only to the container), a job folder each."""
        self._batches += 1
        batch = self.folder / f"b{self._batches}"
        (batch / "jobs").mkdir(parents=True)
        (batch / "in").mkdir()
        for path in specs[0].inputs:
            try:
                os.link(path, batch / "in" / path.name)
            except OSError:
                shutil.copyfile(path, batch / "in" / path.name)
        for key in range(len(specs)):
            job = batch / "jobs" / f"job{key}"
            (job / "out").mkdir(parents=True)
            for folder in (job, job / "out"):
                folder.chmod(0o777)
        run_log = batch / "run.log"
        run_log.touch()
        run_log.chmod(0o666)
        for folder in (batch, batch / "in", batch / "jobs"):
            folder.chmod(0o755)
        return batch

    def request(self, batch: Path, requests: list[dict], prepare: str | None) -> ForkedRun:
        """Send the run request of ``batch`` (container paths); its reply reader."""
        inside = f"{MOUNT}/{batch.name}"
        request = {"requests": requests, "prepare": prepare,
                   "inputs": [f"{inside}/in/{p.name}" for p in sorted((batch / "in").iterdir())],
                   "cwd": inside, "env": None, "log": f"{inside}/run.log", "memory_bytes": None}
        self._requests.write(json.dumps(request).encode() + b"\n")
        run = ForkedRun(self._replies, self.kill)
        if json.loads(self._replies.readline() or b"{}").get("pid") is None:
            raise WarmContainerError("the warm PI container did not fork the run")
        return run

    def job_bytes(self, batch: Path, key: int) -> int:
        """Bytes job ``key`` of ``batch`` wrote (outputs and log)."""
        return dir_size(batch / "jobs" / f"job{key}")

    @staticmethod
    def take_outputs(batch: Path, key: int, spec: RunSpec, log_name: str) -> None:
        """Move what job ``key`` wrote into ``spec.out_dir`` (its log beside it), never through a
        link the program may have put in place of its folders.
        """
        job = batch / "jobs" / f"job{key}"
        try:
            out = os.open(job / "out", os.O_RDONLY | os.O_DIRECTORY | os.O_NOFOLLOW)
        except OSError:
            return  # replaced by a link, or removed: no outputs
        try:
            for name in os.listdir(out):
                os.replace(name, spec.out_dir / name, src_dir_fd=out)
        finally:
            os.close(out)
        try:
            log = os.open(job / log_name, os.O_RDONLY | os.O_NOFOLLOW)
        except OSError:
            return
        with os.fdopen(log, "rb") as src, open(spec.out_dir.parent / log_name, "wb") as dest:
            shutil.copyfileobj(src, dest)

    @staticmethod
    def remove_batch(batch: Path) -> None:
        """Remove the batch folder (inputs, what the programs left)."""
        shutil.rmtree(batch, ignore_errors=True)

    def kill(self) -> None:
        """Stop the container now (the engine then removes it)."""
        try:
            self.container.kill()
        except Exception:  # ended meanwhile
            pass

    def remove(self, timeout: float = 30.0) -> None:
        """Kill the container and wait until the engine removed it."""
        try:
            self.container.remove(force=True)
        except Exception:  # removal already under way (auto_remove), or done
            pass
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                self.container.reload()
            except Exception:  # gone
                return
            time.sleep(0.1)

    def close(self) -> None:
        """End and remove the container, remove the exchange folder."""
        requests = getattr(self, "_requests", None)
        if requests is not None:
            requests.close()
        self.remove()
        self._replies.close()
        shutil.rmtree(self.folder, ignore_errors=True)
        os.close(self._lock)
