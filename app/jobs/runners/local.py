"""Local runner: the PI program as a subprocess in the job's fresh temp dir.

Limits: wall-clock timeout, address-space limit (``RLIMIT_AS``), a cap on the bytes it writes
(outputs + log). The process runs in its own session and the whole group is killed on any limit.
It gets SIGKILL when the worker thread that started it dies (Linux ``PR_SET_PDEATHSIG``), so a
killed worker leaves no program running. Its environment is minimal (no service secrets), with
single-threaded BLAS.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import resource
import shlex
import signal
import subprocess
import time
from importlib import metadata
from pathlib import Path

from app.core.config import Settings
from app.jobs.runners.base import Runner, RunnerResult, RunSpec, cap_text, dir_size, exit_error

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_prctl = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True).prctl
_PASS_ENV = ("PATH", "LANG", "LC_ALL", "PYTHONPATH", "VIRTUAL_ENV", "PIBENCH_PROTOCOLS_DIR")


def _version() -> str | None:
    try:
        return f"pibench {metadata.version('pibench')}"
    except metadata.PackageNotFoundError:
        return None


class LocalRunner(Runner):
    name = "local"

    def __init__(self, command: list[str], timeout: float, memory_bytes: int, output_bytes: int,
                 log_bytes: int, poll: float = 0.05) -> None:
        self.command = list(command)
        self.timeout = timeout
        self.memory_bytes = memory_bytes
        self.output_bytes = output_bytes
        self.log_bytes = log_bytes
        self.poll = poll

    @classmethod
    def from_settings(cls, settings: Settings) -> LocalRunner:
        return cls(settings.pi_command, settings.job_timeout, settings.job_memory_bytes,
                   settings.job_output_bytes, settings.job_log_bytes)

    def argv(self, spec: RunSpec) -> list[str]:
        return [*self.command, spec.pi_program, *map(str, spec.inputs), str(spec.out_dir)]

    def run(self, spec: RunSpec) -> RunnerResult:
        work = spec.out_dir.parent
        log_path = work / "program.log"
        env = {k: os.environ[k] for k in _PASS_ENV if k in os.environ}
        env.update(HOME=str(work), TMPDIR=str(work), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1",
                   MKL_NUM_THREADS="1", PYTHONDONTWRITEBYTECODE="1", MPLBACKEND="Agg")
        with open(log_path, "wb") as log:
            proc = subprocess.Popen(self.argv(spec), cwd=work, stdin=subprocess.DEVNULL, stdout=log,
                                    stderr=subprocess.STDOUT, env=env, start_new_session=True,
                                    preexec_fn=_die_with(os.getpid()))
            try:
                resource.prlimit(proc.pid, resource.RLIMIT_AS, (self.memory_bytes, self.memory_bytes))
            except (ProcessLookupError, ValueError, OSError):
                pass  # already exited
            error = self._watch(proc, spec, log_path)
        exit_code = proc.returncode
        return RunnerResult(exit_code, cap_text(log_path.read_bytes(), self.log_bytes),
                            shlex.join([*self.command, spec.pi_program]), _version(),
                            error or exit_error(exit_code))

    def _watch(self, proc: subprocess.Popen, spec: RunSpec, log_path: Path) -> str | None:
        """Wait for the process; kill its group and return why on timeout, cancel or output cap."""
        deadline = time.monotonic() + self.timeout
        while proc.poll() is None:
            reason = None
            if time.monotonic() > deadline:
                reason = f"timed out after {self.timeout:g} s"
            elif spec.cancel.is_set():
                reason = "stopped: the job was cancelled or its lease was lost"
            elif dir_size(spec.out_dir) + log_path.stat().st_size > self.output_bytes:
                reason = f"output exceeds the cap of {self.output_bytes} bytes"
            if reason:
                _kill_group(proc)
                return reason
            time.sleep(self.poll)
        return None


def _die_with(parent_pid: int):
    """``preexec_fn``: SIGKILL this child when its parent dies (also if it died already)."""

    def preexec() -> None:  # runs in the child between fork and exec: no locks, no imports
        _prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        if os.getppid() != parent_pid:
            os.kill(os.getpid(), signal.SIGKILL)

    return preexec


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    proc.wait()
