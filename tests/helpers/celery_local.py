"""Local ``celery worker`` processes for development, the tests and the throughput benchmark.

``LocalWorkers(env, log_dir)`` starts named workers (``--concurrency 1``, one process group
each), waits until they are ready, tells which worker holds a job lease, kills one with its
whole process tree (the PI programs run in sessions of their own) and stops them all.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import redis

from app.core.config import Settings
from app.jobs.celery_app import CelerySettings


def settings_env(settings: Settings, celery_settings: CelerySettings) -> dict[str, str]:
    """``PIBENCH_*`` / ``PIBENCH_CELERY_*`` variables that give a worker exactly these settings."""
    env = {}
    for prefix, model in (("PIBENCH_", settings), ("PIBENCH_CELERY_", celery_settings)):
        for key, value in model.model_dump().items():
            if value is not None:
                env[f"{prefix}{key.upper()}"] = (
                    json.dumps(value) if isinstance(value, list) else str(value)
                )
    return env


def descendants(pid: int) -> list[int]:
    """All live descendants of ``pid`` (read from /proc)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        children.setdefault(ppid, []).append(int(stat.parent.name))
    found, todo = [], [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def forget_queue(broker_url: str, queue: str) -> None:
    """Delete a Redis queue with its bindings and the unacknowledged messages left for it."""
    broker = redis.Redis.from_url(broker_url)
    try:
        broker.delete(queue, *broker.scan_iter(f"_kombu.binding*.{queue}"))
        for tag, payload in broker.hgetall("unacked").items():
            if json.loads(payload)[-1] == queue:
                broker.hdel("unacked", tag)
                broker.zrem("unacked_index", tag)
    finally:
        broker.close()


class LocalWorkers:
    """Named ``celery -A app.jobs.celery_app worker`` processes with their logs in ``log_dir``."""

    def __init__(self, env: dict[str, str], log_dir: Path) -> None:
        self.env, self.log_dir = env, Path(log_dir)
        self.procs: dict[str, subprocess.Popen] = {}

    def start(self, name: str) -> None:
        """Start the Celery worker ``name``, its output into ``<log_dir>/<name>.log``."""
        with open(self.log_dir / f"{name}.log", "wb") as log:
            self.procs[name] = subprocess.Popen(
                [sys.executable, "-m", "celery", "-A", "app.jobs.celery_app", "worker",
                 "--concurrency", "1", "--hostname", f"{name}@%h", "--without-gossip",
                 "--without-mingle", "--without-heartbeat", "--loglevel", "INFO"],
                env=self.env, cwd=self.log_dir, stdout=log, stderr=subprocess.STDOUT,
                start_new_session=True)

    def log(self, name: str) -> str:
        """The output of worker ``name`` so far."""
        return (self.log_dir / f"{name}.log").read_text(errors="replace")

    def wait_ready(self, timeout: float = 60.0) -> None:
        """Block until every worker logged ``ready``; raise if one exits or the time is up."""
        deadline = time.monotonic() + timeout
        for name, proc in self.procs.items():
            while " ready." not in self.log(name):
                if proc.poll() is not None:
                    raise RuntimeError(f"worker {name} exited:\n{self.log(name)}")
                if time.monotonic() > deadline:
                    raise TimeoutError(f"worker {name} not ready:\n{self.log(name)}")
                time.sleep(0.1)

    def owner_of(self, lease_owner: str) -> str:
        """The worker whose pool process holds a lease (tokens are ``host:pid:celery/...``)."""
        pid = int(lease_owner.split("/")[0].split(":")[1])
        for name, proc in self.procs.items():
            if pid == proc.pid or pid in descendants(proc.pid):
                return name
        raise LookupError(f"no worker holds {lease_owner}")

    def kill(self, name: str) -> None:
        """SIGKILL a worker and everything it started."""
        proc = self.procs[name]
        for pid in [proc.pid, *descendants(proc.pid)]:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        proc.wait(timeout=10)

    def stop(self, timeout: float = 15.0) -> None:
        """Warm shutdown (SIGTERM) of every worker; kill those still running after ``timeout``."""
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + timeout
        for name, proc in self.procs.items():
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self.kill(name)
