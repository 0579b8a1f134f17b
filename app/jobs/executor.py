"""Execute one claimed job: inputs into a fresh job dir, run with heartbeats, collect, finish."""

from __future__ import annotations

import threading
import traceback
from pathlib import Path

import yaml
from sqlalchemy.orm import sessionmaker

from app.core.config import Settings
from app.db.models import Experiment, Run
from app.jobs.outputs import collect_outputs
from app.jobs.queue import Claim, JobOutcome
from app.jobs.runners import Runner, RunSpec
from app.jobs.workdir import job_dir, remove_orphans
from app.services.pi_core import materialize
from app.services.robots import get_robot, robot_file_keys
from app.services.runs import CONDITION_YAML, run_input_keys
from app.storage.filestore import FileStore
from pi_algorithms.errors import InputError


class Heartbeat(threading.Thread):
    """Extends the lease every ``interval`` s; sets ``cancel`` once the lease is gone."""

    def __init__(self, backend, claim: Claim, interval: float, cancel: threading.Event) -> None:
        super().__init__(daemon=True, name=f"heartbeat-{claim.job_id}")
        self.backend, self.claim, self.interval, self.cancel = backend, claim, interval, cancel
        self.done = threading.Event()

    def run(self) -> None:
        """Heartbeat until ``done`` is set; a lost lease sets ``cancel`` and stops."""
        while not self.done.wait(self.interval):
            try:
                alive = self.backend.heartbeat(self.claim)
            except Exception:  # database briefly unavailable: keep trying until the lease ends
                continue
            if not alive:
                self.cancel.set()
                return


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
            run = session.get(Run, run_id)
            robot = get_robot(session, session.get(Experiment, run.experiment_id).robot_id)
            keys = robot_file_keys(robot) + run_input_keys(run)
            condition = dict(run.condition)
        paths = materialize(self.store, keys, dest)
        (dest / CONDITION_YAML).write_text(yaml.safe_dump(condition))
        return [*paths, dest / CONDITION_YAML]

    def execute(self, claim: Claim, backend) -> bool:
        """Run the job to an outcome and hand it to ``backend.complete``; True if it was stored."""
        cancel = threading.Event()
        beat = Heartbeat(backend, claim, self.settings.heartbeat_seconds, cancel)
        beat.start()
        try:
            outcome = self._outcome(claim, cancel)
        finally:
            beat.done.set()
            beat.join()
        return backend.complete(claim, outcome)

    def _outcome(self, claim: Claim, cancel: threading.Event) -> JobOutcome:
        try:
            self.remove_orphans()
            with job_dir(self.settings.work_root, claim.job_id) as tmp:
                inputs = self.write_inputs(claim.run_id, tmp / "in")
                out_dir = tmp / "out"
                out_dir.mkdir()
                result = self.runner.run(RunSpec(claim.pi_program, inputs, out_dir, cancel))
                outcome = JobOutcome(self.runner.name, result.program, result.program_version,
                                     result.exit_code, result.log, result.error)
                if result.error is None:
                    try:
                        outcome.pis, outcome.files = collect_outputs(
                            out_dir, self.store, self.settings.max_file_bytes)
                    except InputError as exc:
                        outcome.error = f"invalid output: {exc}"
                    if outcome.error is None and not outcome.pis:
                        outcome.error = "the PI program wrote no PI file"
                return outcome
        except Exception:  # the service's own failure: keep the trace with the job
            return JobOutcome(self.runner.name, claim.pi_program, None, None,
                              traceback.format_exc(), "internal error while running the job")
