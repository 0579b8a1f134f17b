"""Execute claimed jobs (one, or every job of a run for a batching runner): inputs into a fresh
job dir, run with heartbeats, collect, finish each in a short transaction.
"""

from __future__ import annotations

import logging
import threading
import time
import traceback
from pathlib import Path

import yaml
from sqlalchemy.orm import sessionmaker

from app.core.config import Settings
from app.db.models import Experiment, Robot, Run
from app.jobs.outputs import collect_outputs
from app.jobs.queue import Claim, JobOutcome
from app.jobs.runners import Runner, RunnerResult, RunSpec
from app.jobs.runners.base import out_dir
from app.storage.filestore import FileStore
from app.storage.names import CONDITION_YAML
from app.storage.workdir import job_dir, remove_orphans
from pi_algorithms.errors import InputError

log = logging.getLogger("pibench.jobs")


class Timeline:
    """Milliseconds since the start of one execution at which its steps ended, for its log line:
    ``inputs 12 ms, balance ran 310 ms stored 350 ms, ...``.
    """

    def __init__(self) -> None:
        self.steps: list[str] = []
        self._start = time.perf_counter()

    def mark(self, step: str) -> None:
        """``step`` ended now."""
        self.steps.append(f"{step} {(time.perf_counter() - self._start) * 1000:.0f} ms")

    def __str__(self) -> str:
        return ", ".join(self.steps)


def cpu_of(claims: list[Claim], results: dict[int, RunnerResult]) -> str:
    """`` (CPU s: prepare 0.41, balance 0.30, ...)`` where the runner measured them, else ``""``."""
    parts = [f"{claim.pi_program} {results[key].cpu_seconds:.2f}"
             for key, claim in enumerate(claims)
             if key in results and results[key].cpu_seconds is not None]
    shared = next((r.shared_cpu_seconds for r in results.values()
                   if r.shared_cpu_seconds is not None), None)
    if shared is not None:
        parts.insert(0, f"prepare {shared:.2f}")
    return f" (CPU s: {', '.join(parts)})" if parts else ""


class Heartbeat(threading.Thread):
    """Extends the leases of ``claims`` every ``interval`` s, in a thread of its own (the
    programs run in other processes); sets a claim's ``cancels`` event once its lease is gone.
    """

    def __init__(self, backend, claims: list[Claim], interval: float,
                 cancels: list[threading.Event]) -> None:
        super().__init__(daemon=True, name=f"heartbeat-{claims[0].job_id}")
        self.backend, self.claims, self.interval, self.cancels = backend, claims, interval, cancels
        self.done = threading.Event()
        self._released: set[int] = set()  # job ids whose outcome is being stored

    def release(self, claim: Claim) -> None:
        """No more heartbeats for ``claim`` (its outcome is stored now)."""
        self._released.add(claim.job_id)

    def run(self) -> None:
        """Heartbeat until ``done`` is set; a lost lease sets its claim's cancel event."""
        live = list(zip(self.claims, self.cancels, strict=True))
        while live and not self.done.wait(self.interval):
            for claim, cancel in list(live):
                if claim.job_id in self._released:
                    live.remove((claim, cancel))
                    continue
                try:
                    alive = self.backend.heartbeat(claim)
                except Exception:  # database briefly unavailable: keep trying until the lease ends
                    continue
                if not alive:
                    cancel.set()
                    live.remove((claim, cancel))


class _Execution:
    """The state of one ``JobExecutor.execute``: its claims, each one's runner result and whether
    its outcome was stored (by key, the claim's index), and its timeline.
    """

    def __init__(self, claims: list[Claim], backend, beat: Heartbeat) -> None:
        self.claims, self.backend, self.beat = claims, backend, beat
        self.results: dict[int, RunnerResult] = {}
        self.stored: dict[int, bool] = {}
        self.timeline = Timeline()

    def complete(self, key: int, outcome: JobOutcome) -> None:
        """Store the outcome of claim ``key`` (its heartbeats end first)."""
        self.beat.release(self.claims[key])
        self.stored[key] = self.backend.complete(self.claims[key], outcome)
        self.timeline.mark("stored")


class JobExecutor:
    """Runs one claimed job: inputs from the file store into a work folder, the PI program through
    the runner, outputs back into the store, outcome to the backend.
    """
    def __init__(self, sessions: sessionmaker, store: FileStore, settings: Settings,
                 runner: Runner) -> None:
        self.sessions, self.store, self.settings, self.runner = sessions, store, settings, runner

    def remove_orphans(self) -> list[Path]:
        """Remove the temp dirs that killed workers of this host left behind."""
        return remove_orphans(self.settings.work_root)

    def write_inputs(self, run_id: int, dest: Path) -> list[Path]:
        """The run's files, the robot's files and ``condition.yaml`` in ``dest``."""
        with self.sessions() as session:
            run = session.get_one(Run, run_id)
            robot = session.get_one(Robot, session.get_one(Experiment, run.experiment_id).robot_id)
            keys = robot.file_keys() + run.input_keys()
            condition = dict(run.condition)
        paths = self.store.materialize(keys, dest)
        (dest / CONDITION_YAML).write_text(yaml.safe_dump(condition))
        return [*paths, dest / CONDITION_YAML]

    def claim(self, backend, worker_id: str, job_id: int | None = None) -> list[Claim]:
        """The next job(s) for this executor's runner: one job, or every queued job of its run
        for a runner that runs them together (``Runner.batches``); [] when none is queued.
        """
        if self.runner.batches:
            return backend.claim_run(worker_id, job_id)
        claim = backend.claim(worker_id, job_id)
        return [] if claim is None else [claim]

    def execute(self, claims: Claim | list[Claim], backend) -> bool:
        """Run the jobs (of one run) to their outcomes outside any database transaction, heartbeats
        beside them, and hand each to ``backend.complete`` (one short write each) as soon as its
        program ended and its outputs are read, while the others may still run; True if all were
        stored.
        """
        claims = [claims] if isinstance(claims, Claim) else claims
        cancels = [threading.Event() for _ in claims]
        beat = Heartbeat(backend, claims, self.settings.heartbeat_seconds, cancels)
        execution = _Execution(claims, backend, beat)
        beat.start()
        try:
            self._run(execution, cancels)
        finally:
            beat.done.set()
            beat.join()
        log.info("run %s, jobs %s (%s), %s runner: %s%s", claims[0].run_id,
                 ",".join(str(c.job_id) for c in claims), ",".join(c.pi_program for c in claims),
                 self.runner.name, execution.timeline, cpu_of(claims, execution.results))
        return len(execution.stored) == len(claims) and all(execution.stored.values())

    def _run(self, execution: _Execution, cancels: list[threading.Event]) -> None:
        """Write the inputs, run the programs and complete each job as its program ends; on the
        service's own failure, every job not completed yet gets the trace.
        """
        claims = execution.claims
        try:
            self.remove_orphans()
            with job_dir(self.settings.work_root, claims[0].job_id) as tmp:
                inputs = self.write_inputs(claims[0].run_id, tmp / "in")
                jobs = tmp / "jobs"
                specs = [RunSpec(c.pi_program, inputs, out_dir(jobs, f"job{c.job_id}"), cancel)
                         for c, cancel in zip(claims, cancels, strict=True)]
                execution.timeline.mark("inputs")

                def finish(key: int, result: RunnerResult) -> None:
                    execution.results[key] = result
                    execution.timeline.mark(f"{claims[key].pi_program} ran")
                    execution.complete(key, self._outcome(specs[key], result))

                for key, result in enumerate(self.runner.run_batch(specs, finish)):
                    if key not in execution.results:  # a runner that tells them at the end
                        finish(key, result)
        except Exception:  # the service's own failure: keep the trace with the jobs
            trace = traceback.format_exc()
            for key, claim in enumerate(claims):
                if key not in execution.stored:
                    execution.complete(key, JobOutcome(self.runner.name, claim.pi_program, None,
                                                       None, trace,
                                                       "internal error while running the job"))

    def _outcome(self, spec: RunSpec, result: RunnerResult) -> JobOutcome:
        """The job's outcome: the runner's result, and on success the PI values and output files."""
        outcome = JobOutcome(self.runner.name, result.program, result.program_version,
                             result.exit_code, result.log, result.error)
        if result.error is None:
            try:
                outcome.pis, outcome.files = collect_outputs(spec.out_dir, self.store,
                                                             self.settings.max_file_bytes)
            except InputError as exc:
                outcome.error = f"invalid output: {exc}"
            if outcome.error is None and not outcome.pis:
                outcome.error = "the PI program wrote no PI file"
        return outcome
