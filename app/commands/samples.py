"""The bundled sample: the REEM-C robot and one experiment per protocol of its real trials.

Each trial folder of ``sample_data/reemc_sts`` holds a ``condition.yaml`` whose ``protocol`` key
(a protocol id or alias) says which experiment it belongs to; the condition itself comes from that
file (uploaded with the trial). They belong to the local admin's lab and are published. A later
start finds the experiments by name and adds nothing.
"""

from __future__ import annotations

from contextlib import ExitStack
from pathlib import Path

import yaml
from sqlalchemy import select

from app.core.errors import Conflict
from app.db.models import Experiment, Protocol, Robot
from app.runtime import Runtime
from app.services.access import Principal, system_principal
from app.services.experiments import create_experiment
from app.services.protocols import parsed_protocol
from app.services.robots import create_robot
from app.services.runs import create_run
from app.storage.names import CONDITION_YAML
from pi_algorithms.bundled import SAMPLES, bundled_path
from pi_algorithms.errors import InputError

SAMPLE_DIR = bundled_path(SAMPLES, "reemc_sts")
SAMPLE_ROBOT = "reemc"


def experiment_name(protocol_id: str) -> str:
    """Name of the bundled sample experiment of ``protocol_id``."""
    return f"REEM-C {protocol_id} (bundled sample)"


def sample_trials(sample_dir: Path = SAMPLE_DIR) -> dict[str, list[Path]]:
    """``{protocol value of condition.yaml: [trial folders]}``, trials sorted by name."""
    trials: dict[str, list[Path]] = {}
    for condition in sorted(sample_dir.glob(f"*/{CONDITION_YAML}")):
        doc = yaml.safe_load(condition.read_text()) or {}
        protocol = doc.get("protocol") if isinstance(doc, dict) else None
        if not isinstance(protocol, str):
            raise InputError("the sample's condition.yaml must name its protocol",
                             file=str(condition), key="protocol")
        trials.setdefault(protocol, []).append(condition.parent)
    return trials


def sample_owner(runtime: Runtime) -> Principal:
    """The caller the bundled samples are created as: the local admin."""
    admin = runtime.local_admin
    if admin is None:
        raise RuntimeError("the bundled samples need the local admin (made by Runtime.create)")
    return system_principal(admin.lab_id, admin.user_id)


def load_sample_robot(runtime: Runtime) -> Robot:
    """The sample REEM-C robot (uploaded once; found again on later starts by its name, or by its
    files when it was renamed: the upload's 409 names it).
    """
    with runtime.sessions() as session:
        robot = session.scalar(select(Robot).where(Robot.name == SAMPLE_ROBOT).order_by(Robot.id))
        if robot is not None:
            return robot
        with (
            open(SAMPLE_DIR / "robot.yaml", "rb") as y,
            open(SAMPLE_DIR / "reemc_identified.urdf", "rb") as u,
        ):
            try:
                return create_robot(session, runtime.store, runtime.settings,
                                    sample_owner(runtime), ("robot.yaml", y),
                                    ("reemc_identified.urdf", u), [], published=True)
            except Conflict as same_files:
                return session.get(Robot, same_files.detail["robot_id"])


def load_sample_experiments(runtime: Runtime) -> list[Experiment]:
    """One experiment per protocol named by the trials' condition.yaml, with those trials as
    runs (jobs queued on creation); existing sample experiments are returned as they are.
    """
    robot = load_sample_robot(runtime)
    experiments = []
    with runtime.sessions() as session:
        by_name = {name: row.id for row in session.scalars(select(Protocol))
                   for name in parsed_protocol(row).names()}
        for protocol, trials in sample_trials().items():
            if protocol not in by_name:
                raise InputError(f"sample trials name an unknown protocol {protocol!r}",
                                 file=str(trials[0] / CONDITION_YAML), key="protocol")
            name = experiment_name(by_name[protocol])
            found = session.scalar(select(Experiment).where(Experiment.name == name))
            experiments.append(found or _create(runtime, session, by_name[protocol], robot.id,
                                                name, trials))
    return experiments


def _create(runtime: Runtime, session, protocol_id: str, robot_id: int, name: str,
            trials: list[Path]) -> Experiment:
    owner = sample_owner(runtime)
    experiment = create_experiment(
        session,
        owner,
        protocol_id,
        robot_id,
        name,
        {"sample": True, "source": "sample_data/reemc_sts"},
        published=True,
    )
    for trial in trials:
        with ExitStack() as stack:
            uploads = [(p.name, stack.enter_context(open(p, "rb")))
                       for p in sorted([*trial.glob("*.csv"), trial / CONDITION_YAML])]
            run = create_run(session, runtime.store, runtime.settings, owner, experiment.id,
                             uploads, {"trial": trial.name})
        runtime.backend.enqueue([job.id for job in run.jobs])
    return experiment
