"""The bundled sample: the REEM-C robot and an sit-to-stand experiment with its two real trials."""

from __future__ import annotations

from contextlib import ExitStack

from sqlalchemy import select

from app.core.config import REPO_ROOT
from app.db.models import Experiment, Robot
from app.runtime import Runtime
from app.services.experiments import create_experiment
from app.services.robots import create_robot
from app.services.runs import create_run

SAMPLE_DIR = REPO_ROOT / "sample_data" / "reemc_sts"
SAMPLE_PROTOCOL = "sts_chair_height"
SAMPLE_EXPERIMENT = "REEM-C sit-to-stand (bundled sample)"
#: the bundled trials; their condition labels are illustrative (the recordings carry none)
SAMPLE_RUNS = {"477_104": {"chair_height_pct": 100, "foot_position_pct": 25, "repetition": 1},
               "498_125": {"chair_height_pct": 100, "foot_position_pct": 25, "repetition": 2}}


def load_sample_robot(runtime: Runtime) -> Robot:
    """The sample REEM-C robot (uploaded once; found again on later starts)."""
    with runtime.sessions() as session:
        robot = session.scalar(select(Robot).where(Robot.name == "reemc").order_by(Robot.id))
        if robot is not None:
            return robot
        with open(SAMPLE_DIR / "robot.yaml", "rb") as y, open(SAMPLE_DIR / "reemc_identified.urdf", "rb") as u:
            return create_robot(session, runtime.store, runtime.settings, ("robot.yaml", y),
                                ("reemc_identified.urdf", u), [])


def load_sample_experiment(runtime: Runtime) -> Experiment:
    """The sample sit-to-stand experiment with both trials as runs (jobs queued on creation)."""
    robot = load_sample_robot(runtime)
    with runtime.sessions() as session:
        found = session.scalar(select(Experiment).where(Experiment.name == SAMPLE_EXPERIMENT))
        if found is not None:
            return found
        experiment = create_experiment(session, SAMPLE_PROTOCOL, robot.id, SAMPLE_EXPERIMENT,
                                       {"sample": True, "source": "sample_data/reemc_sts"})
        for trial, condition in SAMPLE_RUNS.items():
            with ExitStack() as stack:
                uploads = [(p.name, stack.enter_context(open(p, "rb")))
                           for p in sorted((SAMPLE_DIR / trial).glob("*.csv"))]
                run = create_run(session, runtime.store, runtime.settings, experiment.id, uploads,
                                 dict(condition, trial=trial))
            runtime.backend.enqueue([job.id for job in run.jobs])
        return experiment

