"""Local runner: the PI program as a process of its own in the job's fresh temp dir.

Limits: wall-clock timeout, address-space limit (``RLIMIT_AS``), a cap on the bytes it writes
(outputs + log). The process runs in its own session and the whole group is killed on any limit.
It gets SIGKILL when the worker thread that started it dies (Linux ``PR_SET_PDEATHSIG``), so a
killed worker leaves no program running. Its environment is minimal (no service secrets), with
single-threaded BLAS.

Warm mode (``warm``; ``PIBENCH_PI_WARM``, on by default): when the command is this interpreter
(``python -m MODULE ...`` or
``python SCRIPT ...``), the runner keeps ``pool_size`` warm processes (``runners.zygote``), started
in the background as soon as it exists, each of which imported the ``preload`` modules once; a
program is a fork of an idle one running the command in-process, with the same isolation
(session, group kill, ``RLIMIT_AS``, environment, working dir, log; it dies with its warm process,
which dies with the runner's process). While none is idle (starting, all busy, or they cannot
start), a program runs as a fresh subprocess, as other commands always do. A run's programs
(``run_batch``) fork from one run process of a warm process, which prepared what they share,
``parallel`` (``PIBENCH_PI_PARALLEL``, default the cores) at once.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import math
import os
import queue
import resource
import select
import shlex
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from importlib import metadata
from pathlib import Path
from typing import IO, cast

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
from app.jobs.runners.forked import ForkedRun, Outcome

PR_SET_PDEATHSIG = 1  # <linux/prctl.h>
_prctl = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True).prctl
_ZYGOTE = Path(__file__).with_name("zygote.py")  # run as a script: none of the service is imported
#: the run process's own output (``prepare``'s errors), in the folder of the run's job folders
RUN_LOG = "run.log"
_PASS_ENV = ("PATH", "LANG", "LC_ALL", "PYTHONPATH", "VIRTUAL_ENV", "PIBENCH_PROTOCOLS_DIR")


def _version() -> str | None:
    try:
        return f"pibench {metadata.version('pibench')}"
    except metadata.PackageNotFoundError:
        return None


class LocalRunner(Runner):
    """Runs the PI program as a child process (or forked from a warm zygote) with address-space,
    time and output limits.
    """
    name = "local"

    def __init__(self, command: list[str], timeout: float, memory_bytes: int, output_bytes: int,
                 log_bytes: int, poll: float = 0.05, warm: bool = False,
                 preload: list[str] | tuple[str, ...] = (), pool_size: int = 1,
                 prepare: str | None = None, parallel: int = 1) -> None:
        self.command = list(command)
        self.timeout = timeout
        self.memory_bytes = memory_bytes
        self.output_bytes = output_bytes
        self.log_bytes = log_bytes
        self.poll = poll
        self.warm = warm and os.path.realpath(self.command[0]) == os.path.realpath(sys.executable)
        self.preload = list(preload)
        self.prepare = prepare
        #: warm: how many programs of a run its run process runs at once, the ones that took
        #: the most CPU seconds last time (``_cpu``, by program) first
        self.parallel = max(1, parallel)
        self._cpu: dict[str, float] = {}
        #: warm: the worker claims a run's jobs together, and they run in one warm run process
        self.batches = self.warm
        self._idle: queue.SimpleQueue[subprocess.Popen] = queue.SimpleQueue()
        self._wanted: queue.SimpleQueue[bool] = queue.SimpleQueue()  # True: start one; False: stop
        self._zygotes: list[subprocess.Popen] = []  # every warm process started
        if self.warm:
            for _ in range(max(1, pool_size)):
                self._wanted.put(True)
            # the warm processes' death signal is bound to this thread, alive as long as the process
            threading.Thread(target=self._spawn_loop, daemon=True, name="warm-pi-processes").start()

    @classmethod
    def from_settings(cls, settings: Settings) -> LocalRunner:
        """A runner with the command and limits of ``settings``."""
        return cls(settings.pi_command, settings.job_timeout, settings.job_memory_bytes,
                   settings.job_output_bytes, settings.job_log_bytes, warm=settings.pi_warm,
                   preload=settings.pi_preload, pool_size=settings.workers,
                   prepare=settings.pi_prepare, parallel=settings.pi_parallel)

    def argv(self, spec: RunSpec) -> list[str]:
        """The command line for ``spec``: the program, the input files, the output folder."""
        return [*self.command, spec.pi_program, *map(str, spec.inputs), str(spec.out_dir)]

    def run(self, spec: RunSpec) -> RunnerResult:
        """Run ``spec`` to completion, timeout, cancellation or a limit; the log goes to
        ``program.log`` beside the outputs.
        """
        zygote = self._idle_zygote()
        try:
            return self._run_one(spec, zygote)
        finally:
            if zygote is not None:
                self._release(zygote)

    def run_batch(self, specs: list[RunSpec], on_result: ResultHandler | None = None
                  ) -> list[RunnerResult]:
        """The programs of one run (inputs shared) in one run process forked from an idle warm
        process: it calls ``prepare`` with the inputs (the run's shared result, computed once),
        then forks the programs, ``parallel`` at once (those that took the most CPU time last
        time first), each with the isolation and limits of :meth:`run`; ``on_result`` gets each
        result as its program ends. A program the run
        process could not run (it died, or preparing took longer than a program may) runs alone
        afterwards; with no warm process idle each runs as :meth:`run` does.
        """
        zygote = self._idle_zygote()
        if zygote is None:
            return super().run_batch(specs, on_result)
        results: dict[int, RunnerResult] = {}

        def report(key: int, result: RunnerResult) -> None:
            results[key] = result
            if on_result is not None:
                on_result(key, result)

        try:
            self._run_warm_batch(zygote, specs, report)
            if zygote.poll() is not None:  # it died: the programs not run go to another one
                self._release(zygote)
                zygote = self._idle_zygote()
            for key, spec in enumerate(specs):
                if key not in results:
                    report(key, self._run_one(spec, zygote))
            return [results[key] for key in range(len(specs))]
        finally:
            if zygote is not None:
                self._release(zygote)

    def _run_one(self, spec: RunSpec, zygote: subprocess.Popen | None) -> RunnerResult:
        """Run ``spec`` forked from ``zygote`` (None: as a subprocess)."""
        env, log_path = self._program_env(spec)
        if zygote is not None:
            error, exit_code = self._run_warm(zygote, spec, env, log_path)
        else:
            error, exit_code = self._run_cold(spec, env, log_path)
        return self._result(spec, error, exit_code)

    def _program_env(self, spec: RunSpec) -> tuple[dict[str, str], Path]:
        """The program's environment (its job folder as home and temp dir) and its fresh log."""
        work = spec.out_dir.parent
        log_path = work / "program.log"
        log_path.write_bytes(b"")
        return dict(_base_env(), HOME=str(work), TMPDIR=str(work)), log_path

    def _result(self, spec: RunSpec, error: str | None, exit_code: int | None,
                cpu_seconds: float | None = None) -> RunnerResult:
        log = (spec.out_dir.parent / "program.log").read_bytes()
        return RunnerResult(exit_code, cap_text(log, self.log_bytes),
                            shlex.join([*self.command, spec.pi_program]), _version(),
                            error or exit_error(exit_code), cpu_seconds)

    def wait_warm(self, timeout: float) -> bool:
        """Wait until a warm process is idle (True), at most ``timeout`` s."""
        try:
            self._idle.put(self._idle.get(timeout=timeout))
            return True
        except queue.Empty:
            return False

    def close(self) -> None:
        """End the warm processes (they also end with the runner's process)."""
        self._wanted.put(False)
        for zygote in list(self._zygotes):
            if zygote.poll() is None:
                zygote.kill()
                zygote.wait()

    def _run_cold(self, spec: RunSpec, env: dict, log_path: Path) -> tuple[str | None, int | None]:
        with open(log_path, "ab") as log:
            proc = subprocess.Popen(
                self.argv(spec),
                cwd=spec.out_dir.parent,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                env=env,
                start_new_session=True,
                preexec_fn=_die_with(os.getpid()),
            )
            try:
                resource.prlimit(
                    proc.pid, resource.RLIMIT_AS, (self.memory_bytes, self.memory_bytes)
                )
            except (ProcessLookupError, ValueError, OSError):
                pass  # already exited
            error = self._watch(
                lambda wait: _running(proc, wait), lambda: _kill_group(proc), spec, log_path
            )
        return error, proc.returncode

    def _spawn_loop(self) -> None:
        """Start a warm process whenever one is wanted (at start, and to replace a dead one)."""
        while self._wanted.get():
            zygote = subprocess.Popen([sys.executable, "-P", str(_ZYGOTE), *self.preload],
                                      stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                      stderr=subprocess.DEVNULL, env=_base_env(),
                                      # unbuffered: select() on stdout then sees every reply line
                                      bufsize=0, start_new_session=True,
                                      preexec_fn=_die_with(os.getpid()))
            self._zygotes.append(zygote)
            if zygote.stdout.readline() == b"":  # it could not import the preload modules
                zygote.wait()
                return
            self._idle.put(zygote)

    def _idle_zygote(self) -> subprocess.Popen | None:
        """An idle warm process, or None when none is (then the program runs as a subprocess)."""
        while True:
            try:
                zygote = self._idle.get_nowait()
            except queue.Empty:
                return None
            if zygote.poll() is None:
                return zygote
            self._wanted.put(True)

    def _release(self, zygote: subprocess.Popen) -> None:
        if zygote.poll() is None:
            self._idle.put(zygote)
        else:
            self._wanted.put(True)

    def _run_warm(self, zygote: subprocess.Popen, spec: RunSpec, env: dict,
                  log_path: Path) -> tuple[str | None, int | None]:
        request = {"argv": self.argv(spec)[1:], "cwd": str(spec.out_dir.parent), "env": env,
                   "log": str(log_path), "memory_bytes": self.memory_bytes}
        try:
            zygote.stdin.write(json.dumps(request).encode() + b"\n")
            program = _ForkedProgram(zygote, json.loads(zygote.stdout.readline())["pid"])
        except (OSError, ValueError, KeyError):
            zygote.kill()
            zygote.wait()
            return ("the warm worker process failed before the program started (it is replaced)",
                    None)
        error = self._watch(program.running, program.kill, spec, log_path)
        if program.lost:  # reaped here, so that it is replaced at once
            zygote.kill()
            zygote.wait()
            return "the warm worker process died while the program ran (it is replaced)", None
        return error, program.returncode

    def _run_warm_batch(self, zygote: subprocess.Popen, specs: list[RunSpec],
                        report: ResultHandler) -> None:
        """Run ``specs`` in one run process of ``zygote``, ``report``-ing each program's result
        as it ends (with the CPU seconds of the run's ``prepare``); a program it did not run (it
        died before) is not reported. Watched as :meth:`_watch` does.
        """
        requests = []
        for key, spec in sorted(enumerate(specs), key=lambda item: -self._cpu.get(
                item[1].pi_program, math.inf)):  # the longest first: the run ends sooner
            env, log_path = self._program_env(spec)
            requests.append({"key": key, "argv": self.argv(spec)[1:], "env": env,
                             "cwd": str(spec.out_dir.parent), "log": str(log_path),
                             "memory_bytes": self.memory_bytes, "timeout": self.timeout})
        jobs = specs[0].out_dir.parent.parent
        request = {"requests": requests, "prepare": self.prepare, "parallel": self.parallel,
                   "inputs": [str(path) for path in specs[0].inputs],
                   "cwd": str(jobs), "env": dict(_base_env(), HOME=str(jobs), TMPDIR=str(jobs)),
                   "log": str(jobs / RUN_LOG), "memory_bytes": self.memory_bytes}
        try:
            zygote.stdin.write(json.dumps(request).encode() + b"\n")
            pid = json.loads(zygote.stdout.readline())["pid"]
            run = ForkedRun(cast(IO[bytes], zygote.stdout), lambda: _kill_pid_group(pid))
        except (OSError, ValueError, KeyError):
            zygote.kill()
            zygote.wait()
            return
        reported: set[int] = set()

        def report_ended(keys) -> None:
            for key in [key for key in keys if key not in reported]:
                reported.add(key)
                outcome = cast(Outcome, run.outcome(key, self.timeout))
                if outcome[2] is not None:
                    self._cpu[specs[key].pi_program] = outcome[2]
                report(key, replace(self._result(specs[key], *outcome),
                                    shared_cpu_seconds=run.prepare_cpu))

        # the run's shared result first, as long as one program may take
        prepare_deadline = time.monotonic() + self.timeout
        try:
            while run.running(self.poll):
                if not run.started and not run.ended and time.monotonic() > prepare_deadline:
                    run.kill()  # the programs then run alone, each within its own time
                    return
                report_ended(run.ended)
                for key, pid in list(run.started.items()):
                    log_path = specs[key].out_dir.parent / "program.log"
                    if key not in run.reasons and (
                            reason := self._stop_reason(specs[key], log_path)):
                        run.reasons[key] = reason
                        _kill_pid_group(pid)
        except BaseException:  # ``report`` failed: no program of this run outlives the call
            run.kill()
            raise
        if run.lost:
            zygote.kill()
            zygote.wait()
        report_ended(run.ended)
        report_ended(run.started)  # the run process died while they ran

    def _stop_reason(self, spec: RunSpec, log_path: Path) -> str | None:
        """Why a running program must stop now (cancelled, output past the cap), or None."""
        if spec.cancel.is_set():
            return "stopped: the job was cancelled or its lease was lost"
        if dir_size(spec.out_dir) + log_path.stat().st_size > self.output_bytes:
            return f"output exceeds the cap of {self.output_bytes} bytes"
        return None

    def _watch(self, running, kill, spec: RunSpec, log_path: Path) -> str | None:
        """Wait while ``running(wait)`` (which returns as soon as the program ends, else after
        ``wait`` s); ``kill()`` and return why on timeout, cancel or output cap.
        """
        deadline = time.monotonic() + self.timeout
        while running(self.poll):
            reason = (f"timed out after {self.timeout:g} s" if time.monotonic() > deadline
                      else self._stop_reason(spec, log_path))
            if reason:
                kill()
                return reason
        return None


class _ForkedProgram:
    """A program forked by a warm process (``runners.zygote``), which reports its exit code."""

    def __init__(self, zygote: subprocess.Popen, pid: int) -> None:
        self.zygote, self.pid = zygote, pid
        self.returncode: int | None = None
        self.lost = False  # the warm process ended before reporting
        self._done = False

    def running(self, wait: float = 0.0) -> bool:
        if not self._done and select.select([self.zygote.stdout], [], [], wait)[0]:
            line = self.zygote.stdout.readline()
            self._done = True
            if line:
                self.returncode = json.loads(line)["exit"]
            else:
                self.lost = True
        return not self._done

    def kill(self) -> None:
        _kill_pid_group(self.pid)
        while self.running(wait=1.0):
            pass


def _running(proc: subprocess.Popen, wait: float) -> bool:
    """True while ``proc`` runs, waiting up to ``wait`` s for it to end."""
    try:
        proc.wait(timeout=wait)
        return False
    except subprocess.TimeoutExpired:
        return True


def _base_env() -> dict[str, str]:
    """The programs' minimal environment (no service secrets), single-threaded BLAS."""
    env = {k: os.environ[k] for k in _PASS_ENV if k in os.environ}
    env.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1",
               PYTHONDONTWRITEBYTECODE="1", MPLBACKEND="Agg")
    return env


def _die_with(parent_pid: int):
    """``preexec_fn``: SIGKILL this child when its parent dies (also if it died already)."""

    def preexec() -> None:  # runs in the child between fork and exec: no locks, no imports
        _prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        if os.getppid() != parent_pid:
            os.kill(os.getpid(), signal.SIGKILL)

    return preexec


def _kill_group(proc: subprocess.Popen) -> None:
    _kill_pid_group(proc.pid)
    proc.wait()


def _kill_pid_group(pid: int) -> None:
    """SIGKILL the process group led by ``pid`` (and ``pid`` itself, in case it has not yet
    made its group).
    """
    for kill in (os.killpg, os.kill):
        try:
            kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
