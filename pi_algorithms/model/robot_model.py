"""The Pinocchio robot model built from a validated robot.yaml (free-flyer base, feet, soles)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.robot_config import RobotConfig, load_robot_config
from pi_algorithms.metrics.support import scale_polygon

if TYPE_CHECKING:  # imported where used: ``pibench list-pis`` and ``--help`` do not load Pinocchio
    import pinocchio as pin

#: the feet (and hands): keys "l", "r" of every per-side mapping, and of the ``ftl``/``ftr`` roles
SIDES = ("l", "r")
#: a side's word in URDF link, MuJoCo geom and ground-truth column names (``leg_left_6_link``)
SIDE_NAMES = {"l": "left", "r": "right"}


@dataclass
class RobotModel:
    """Pinocchio model + what the PIs need from robot.yaml.

    Frames: world z up. ``foot_frames[side]`` is the frame id of the foot (the sole polygons
    ``sole_polygons[side]`` (K, 3), m, are in it); ``wrench_frames[side]`` the frame whose axes the
    F/T wrench of that side is expressed in (``sole_frame_*``, else the foot frame), its origin
    ``ft_sensor_height`` m above the sole. ``bos_polygons[side]``: the usable base of support of
    each sole (foot frame), equal to the sole unless ``bos_scale``/``bos_polygon_*`` reduce it.
    """

    config: RobotConfig
    model: pin.Model
    joint_names: list[str]
    joint_q_indices: np.ndarray
    joint_v_indices: np.ndarray
    foot_frames: dict[str, int]
    wrench_frames: dict[str, int]
    sole_polygons: dict[str, np.ndarray]
    bos_polygons: dict[str, np.ndarray]
    effort_limit: np.ndarray

    @classmethod
    def from_config(cls, cfg: RobotConfig | str | Path) -> "RobotModel":
        """Build from a ``RobotConfig`` (or a robot.yaml path); ``InputError`` on bad names."""
        if not isinstance(cfg, RobotConfig):
            cfg = load_robot_config(cfg)
        import pinocchio as pin

        try:
            model = pin.buildModelFromUrdf(str(cfg.urdf_path), pin.JointModelFreeFlyer())
        except (RuntimeError, ValueError) as exc:
            raise InputError(f"cannot load URDF: {exc}", file=cfg.urdf_path) from None
        names, q_idx, v_idx = [], [], []
        for jid in range(2, model.njoints):
            joint = model.joints[jid]
            if joint.nq != 1 or joint.nv != 1:
                raise InputError(
                    f"joint '{model.names[jid]}' has {joint.nq} coordinates; only 1-DoF "
                    "joints are supported",
                    file=cfg.urdf_path,
                )
            names.append(model.names[jid])
            q_idx.append(joint.idx_q)
            v_idx.append(joint.idx_v)
        v_idx = np.array(v_idx, dtype=int)
        feet = {"l": _frame_id(model, cfg, cfg.foot_l, "foot_l"),
                "r": _frame_id(model, cfg, cfg.foot_r, "foot_r")}
        wrench_names = {"l": cfg.sole_frame_l, "r": cfg.sole_frame_r}
        wrench_frames = {
            s: feet[s]
            if wrench_names[s] is None
            else _frame_id(model, cfg, wrench_names[s], f"sole_frame_{s}")
            for s in SIDES
        }
        _check_names(model, cfg, names)
        soles = {"l": cfg.sole_shape_l, "r": cfg.sole_shape_r}
        return cls(config=cfg, model=model, joint_names=names,
                   joint_q_indices=np.array(q_idx, dtype=int), joint_v_indices=v_idx,
                   foot_frames=feet, wrench_frames=wrench_frames, sole_polygons=soles,
                   bos_polygons=_usable_polygons(cfg, soles),
                   effort_limit=np.asarray(model.effortLimit)[v_idx].copy())

    @property
    def nq(self) -> int:
        """Size of the configuration vector q (free flyer: 7 + joints)."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Size of the velocity vector v (free flyer: 6 + joints)."""
        return self.model.nv

    @property
    def model_mass(self) -> float:
        """Total mass of the URDF (kg); ``config.mass`` is the one used for normalisation."""
        import pinocchio as pin

        return float(pin.computeTotalMass(self.model))

    @property
    def leg_length(self) -> float:
        """robot.yaml ``leg_length`` (m)."""
        return self.config.leg_length

    @property
    def knee_height(self) -> float | None:
        """robot.yaml ``knee_height`` (m), None when not given."""
        return self.config.knee_height

    @property
    def gravity(self) -> np.ndarray:
        """robot.yaml ``gravity`` (3,), m/s², world frame."""
        return self.config.gravity


def _frame_id(model: pin.Model, cfg: RobotConfig, name: str, key: str) -> int:
    """A joint name means its child link's body frame; otherwise ``name`` must be a frame."""
    import pinocchio as pin

    if model.existJointName(name):
        jid = model.getJointId(name)
        for fid, frame in enumerate(model.frames):
            if (frame.type == pin.FrameType.BODY and frame.parentJoint == jid
                    and model.frames[frame.parentFrame].name == name):
                return fid
    if model.existFrame(name):
        return model.getFrameId(name)
    raise InputError(f"'{name}' is neither a joint nor a frame of {cfg.urdf_path.name}",
                     file=cfg.path, key=key)


def _check_names(model: pin.Model, cfg: RobotConfig, joint_names: list[str]) -> None:
    """The optional robot.yaml keys naming joints or frames name ones of the model."""
    if cfg.torso_link is not None:
        _frame_id(model, cfg, cfg.torso_link, "torso_link")
    lists = [
        ("sts_joints", cfg.sts_joints, "joint", joint_names.__contains__),
        (
            "compliance.joints",
            cfg.compliance and cfg.compliance.joints,
            "joint",
            joint_names.__contains__,
        ),
        (
            "chair_contact.frames",
            cfg.chair_contact and cfg.chair_contact.frames,
            "frame",
            model.existFrame,
        ),
    ]
    for key, names, kind, exists in lists:
        for i, name in enumerate(names or ()):
            if not exists(name):
                raise InputError(
                    f"no {kind} '{name}' in {cfg.urdf_path.name}", file=cfg.path, key=f"{key}[{i}]"
                )
    for i, hand in enumerate(cfg.hand_contacts):
        if not model.existFrame(hand.frame):
            raise InputError(f"no frame '{hand.frame}' in {cfg.urdf_path.name}", file=cfg.path,
                             key=f"hand_contacts[{i}].frame")


def _usable_polygons(cfg: RobotConfig, soles: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Explicit ``bos_polygon_*``, else the soles scaled by ``bos_scale`` about their centroid."""
    explicit = {"l": cfg.bos_polygon_l, "r": cfg.bos_polygon_r}
    scale = 1.0 if cfg.bos_scale is None else cfg.bos_scale
    return {
        side: explicit[side] if explicit[side] is not None else scale_polygon(soles[side], scale)
        for side in SIDES
    }
