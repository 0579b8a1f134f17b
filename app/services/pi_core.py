"""The PI core seen from the service: robot/run validation with the core's own readers.

Every ``InputError`` becomes an ``Invalid`` (HTTP 422) carrying its file/row/column/key.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from app.core.errors import Invalid
from app.services.urdf import check_urdf
from pi_algorithms.errors import InputError
from pi_algorithms.ingest import read_run
from pi_algorithms.ingest.robot_config import load_robot_config
from pi_algorithms.model.robot_model import RobotModel
from pi_algorithms.registry import classify_inputs


def invalid_from(exc: InputError) -> Invalid:
    """The service's 422 ``Invalid`` for a PI core ``InputError`` (keeps file, row, column, key)."""
    return Invalid(str(exc), **{k: v for k, v in exc.to_dict().items() if k != "message"})


def robot_facts(robot_yaml: Path, urdf: Path) -> dict[str, Any]:
    """Load ``robot.yaml`` + the ``urdf`` file as the PI core does; facts: mass (kg), dof, joints,
    feet.
    """
    try:
        cfg = load_robot_config(robot_yaml, urdf_path=urdf)
        model = RobotModel.from_config(cfg)
    except InputError as exc:
        raise invalid_from(exc) from None
    return model_facts(cfg, model)


def check_robot(
    robot_yaml: Path, urdf: Path, mesh_names: list[str], max_links: int
) -> dict[str, Any]:
    """Run in a parse worker (``app.services.isolation``): the URDF checked by ``check_urdf``, then
    the robot loaded as the PI core does; its facts.
    """
    check_urdf(urdf.read_bytes(), urdf.name, mesh_names, max_links)
    return robot_facts(robot_yaml, urdf)


def model_facts(cfg, model) -> dict[str, Any]:
    """JSON-ready facts of a loaded robot: masses in kg, lengths in m, frame names."""
    frame = lambda fid: model.model.frames[fid].name  # noqa: E731
    return {
        "robotname": cfg.robotname,
        "mass_model": model.model_mass,
        "mass_nominal": float(cfg.mass),
        "dof": int(model.nv),
        "actuated_joints": len(model.joint_names),
        "joints": list(model.joint_names),
        "foot_frames": {
            "left": frame(model.foot_frames["l"]),
            "right": frame(model.foot_frames["r"]),
        },
        "wrench_frames": {
            "left": frame(model.wrench_frames["l"]),
            "right": frame(model.wrench_frames["r"]),
        },
        "leg_length": float(cfg.leg_length),
        "knee_height": None if cfg.knee_height is None else float(cfg.knee_height),
    }


def validate_run(robot_yaml: Path, urdf: Path, run_dir: Path) -> None:
    """Run in a parse worker: check the files' roles as PI programs will (by name), then read the
    run with the core's reader.
    """
    try:
        classify_inputs(sorted(run_dir.iterdir()))
        read_run(run_dir, RobotModel.from_config(load_robot_config(robot_yaml, urdf_path=urdf)))
    except InputError as exc:
        raise invalid_from(exc) from None
