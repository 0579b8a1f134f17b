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


class Laps:
    """Wall seconds of the consecutive phases of one execution, for its timeline log line."""

    def __init__(self) -> None:
        self.phases: list[str] = []
        self._last = time.perf_counter()

    def lap(self, phase: str, detail: str = "") -> None:
        """End ``phase`` now: it took the time since the previous lap (or the start)."""
        now = time.perf_counter()
        self.phases.append((f"{phase} {(now - self._last) * 1000:.0f} ms{detail}"))
        self._last = now

    def __str__(self) -> str:
        return ", ".join(self.phases)


def cpu_of(claims: list[Claim], results: list[RunnerResult]) -> str:
    """`` (CPU s: prepare 0.41, balance 0.30, ...)`` where the runner measured them, else ``""``."""
    parts = [f"{claim.pi_program} {result.cpu_seconds:.2f}"
             for claim, result in zip(claims, results, strict=True)
             if result.cpu_seconds is not None]
    shared = results[0].shared_cpu_seconds if results else None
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

    def run(self) -> None:
        """Heartbeat until ``done`` is set; a lost lease sets its claim's cancel event."""
        live = list(zip(self.claims, self.cancels, strict=True))
        while live and not self.done.wait(self.interval):
            for claim, cancel in list(live):
                try:
                    alive = self.backend.heartbeat(claim)
                except Exception:  # database briefly unavailable: keep trying until the lease ends
                    continue
                if not alive:
                    cancel.set()
                    live.remove((claim, cancel))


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
        beside them, and hand each to ``backend.complete`` (one short write each); True if all
        were stored.
        """
        claims = [claims] if isinstance(claims, Claim) else claims
        laps = Laps()
        cancels = [threading.Event() for _ in claims]
        beat = Heartbeat(backend, claims, self.settings.heartbeat_seconds, cancels)
        beat.start()
        try:
            outcomes = self._outcomes(claims, cancels, laps)
        finally:
            beat.done.set()
            beat.join()
        stored = [backend.complete(c, o) for c, o in zip(claims, outcomes, strict=True)]
        laps.lap("stored")
        log.info("run %s, jobs %s (%s), %s runner: %s", claims[0].run_id,
                 ",".join(str(c.job_id) for c in claims), ",".join(c.pi_program for c in claims),
                 self.runner.name, laps)
        return all(stored)

    def _outcomes(self, claims: list[Claim], cancels: list[threading.Event],
                  laps: Laps) -> list[JobOutcome]:
        try:
            self.remove_orphans()
            with job_dir(self.settings.work_root, claims[0].job_id) as tmp:
                inputs = self.write_inputs(claims[0].run_id, tmp / "in")
                jobs = tmp / "jobs"
                specs = [RunSpec(c.pi_program, inputs, out_dir(jobs, f"job{c.job_id}"), cancel)
                         for c, cancel in zip(claims, cancels, strict=True)]
                laps.lap("inputs")
                results = self.runner.run_batch(specs)
                laps.lap("programs", cpu_of(claims, results))
                outcomes = [self._outcome(s, r) for s, r in zip(specs, results, strict=True)]
                laps.lap("outputs")
                return outcomes
        except Exception:  # the service's own failure: keep the trace with the jobs
            trace = traceback.format_exc()
            return [JobOutcome(self.runner.name, claim.pi_program, None, None, trace,
                               "internal error while running the job") for claim in claims]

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
