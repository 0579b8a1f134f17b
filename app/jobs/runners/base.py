"""The runner contract and helpers shared by the local and docker runners."""

from __future__ import annotations

import stat
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

#: ``on_result(index, result)`` of :meth:`Runner.run_batch`
ResultHandler = Callable[[int, "RunnerResult"], None]


@dataclass(frozen=True)
class RunSpec:
    """One PI program on one run: ``inputs`` all lie in one folder, ``out_dir`` is empty."""

    pi_program: str
    inputs: list[Path]
    out_dir: Path
    #: set by the worker when the job is cancelled or its lease is lost: stop now
    cancel: threading.Event


@dataclass(frozen=True)
class RunnerResult:
    """What running a PI program gave: exit code (None: killed), log tail, program and version,
    error (None: exit 0 within the limits).
    """
    exit_code: int | None
    log: str
    program: str  # exact command (local) or image (docker)
    program_version: str | None  # package version (local) or image digest (docker)
    error: str | None  # None: exit 0 within the limits
    cpu_seconds: float | None = None  # the program's own, where the runner measures it
    #: a batch's shared preparation before its programs (local warm runner), the same in each
    shared_cpu_seconds: float | None = None


class Runner(ABC):
    """Runs a PI program on a job's inputs with time, memory and output limits."""
    name: str
    #: True: the worker claims every queued job of a run at once and runs them by ``run_batch``
    batches = False

    @abstractmethod
    def run(self, spec: RunSpec) -> RunnerResult:
        """Run the program to completion, timeout, cancellation or a limit; never raises for
        failures of the program itself.
        """

    def run_batch(self, specs: list[RunSpec], on_result: ResultHandler | None = None
                  ) -> list[RunnerResult]:
        """Run several programs on the same inputs (their out dirs made by :func:`out_dir`);
        a result per spec, in order. ``on_result(index, result)`` is called, in this thread, for
        each program whose result the runner knows before the batch ends (here: every one, as it
        ends), so that the caller can take its outputs while the others run.
        """
        results = []
        for index, spec in enumerate(specs):
            results.append(self.run(spec))
            if on_result is not None:
                on_result(index, results[-1])
        return results

    def close(self) -> None:  # noqa: B027 - optional: a runner that keeps nothing has nothing to do
        """Release what the runner keeps between jobs (warm processes, engine connections)."""


def out_dir(jobs_dir: Path, name: str) -> Path:
    """A fresh program output folder ``jobs_dir/<name>/out``; the program's log and temp files
    go beside it, in ``jobs_dir/<name>``.
    """
    path = jobs_dir / name / "out"
    path.mkdir(parents=True)
    return path


def dir_size(path: Path) -> int:
    """Total bytes of the regular files below ``path``; a file the running program renames or
    removes between the listing and its ``stat`` (an atomic write's temp file) counts 0.
    """
    return sum(_file_bytes(p) for p in path.rglob("*"))


def _file_bytes(path: Path) -> int:
    try:
        info = path.lstat()
    except FileNotFoundError:
        return 0
    return info.st_size if stat.S_ISREG(info.st_mode) else 0


def cap_text(data: bytes, limit: int) -> str:
    """``data`` as text, keeping the head and tail when it exceeds ``limit`` bytes."""
    if len(data) > limit:
        half = limit // 2
        data = data[:half] + f"\n[... {len(data) - limit} bytes cut ...]\n".encode() + data[-half:]
    return data.decode("utf-8", errors="replace")


def exit_error(exit_code: int | None) -> str | None:
    """The error message for a program's exit code (0: none)."""
    if exit_code == 0:
        return None
    if exit_code == 2:
        return "the PI program rejected its input (exit code 2, see the log)"
    if exit_code is not None and exit_code < 0:
        return f"the PI program was killed by signal {-exit_code}"
    return f"the PI program failed with exit code {exit_code}"
