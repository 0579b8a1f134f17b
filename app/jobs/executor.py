"""Execute claimed jobs (one, or every job of a run for a batching runner): inputs into a fresh
job dir, run with heartbeats, collect, finish each in a short transaction.
"""

from __future__ import annotations

import threading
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
        cancels = [threading.Event() for _ in claims]
        beat = Heartbeat(backend, claims, self.settings.heartbeat_seconds, cancels)
        beat.start()
        try:
            outcomes = self._outcomes(claims, cancels)
        finally:
            beat.done.set()
            beat.join()
        stored = [backend.complete(c, o) for c, o in zip(claims, outcomes, strict=True)]
        return all(stored)

    def _outcomes(self, claims: list[Claim], cancels: list[threading.Event]) -> list[JobOutcome]:
        try:
            self.remove_orphans()
            with job_dir(self.settings.work_root, claims[0].job_id) as tmp:
                inputs = self.write_inputs(claims[0].run_id, tmp / "in")
                jobs = tmp / "jobs"
                specs = [RunSpec(c.pi_program, inputs, out_dir(jobs, f"job{c.job_id}"), cancel)
                         for c, cancel in zip(claims, cancels, strict=True)]
                results = self.runner.run_batch(specs)
                return [self._outcome(s, r) for s, r in zip(specs, results, strict=True)]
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
