"""robot.yaml ``compliance:``: joint compliance and controller gains of a series-elastic robot,
read by the Lyapunov margin (``stability.lyapunov``, Spyrakos-Papastavridis et al.).

For example::

    compliance:
      joints: [leg_left_5_joint, leg_right_5_joint, ...]   # compliant joints (URDF names)
      stiffness: [...]        # P, N m/rad
      motor_inertia: [...]    # J (reflected), kg m^2
      kp_motor: [...]         # K_m1 (V_TG K_m1 in N m/rad)
      kd_motor: [...]         # K_m2, N m s/rad, optional (damping: not part of V_T)
      kd_link: [...]          # K_j2, N m s/rad, optional (damping: not part of V_T)
      voltage_to_torque: [...]  # V_TG, optional (1: gains at torque level)
      ankle_joints: [leg_left_5_joint, leg_right_5_joint]   # G: the ankle DoF's drives
      # optional: the model DoFs (eq. 36's S_m)
      dofs: [[leg_left_5_joint, leg_right_5_joint], ...]
      # required: bound of the gravity Hessian |dg/dq| of the model, N m/rad,
      # or "model": computed from the URDF (stability.cop_bound.sagittal_alpha)
      alpha: 876.0
      rigid_kp: 600.0         # optional: PD gain holding each other actuated joint, N m/rad
      joint_armature: 0.05    # optional: rotor inertia on every joint's link side, kg m^2

A list of numbers follows ``joints``; a single number applies to every joint. ``dofs`` groups the
compliant joints (each exactly once) into the DoFs of the paper's sagittal model, the drives acting
on one DoF (both legs' ankle, knee, hip in double support); default: one DoF per joint. That the
joints exist in the URDF is checked when the model is built (``model.RobotModel.from_config``).
``rigid_kp`` and ``joint_armature`` describe the rest of the controlled robot, whose closed-loop
energy eq. 10 must contain for V_T to be a Lyapunov function (V_T >= 0) of a robot that has more
joints than the paper's sagittal model; without them those terms are left out (the status says so).
The reference (equilibrium) state is a run's: condition.yaml ``equilibrium_time`` or the detected
settled state (``stability.lyapunov``), not a robot.yaml key.

The section is validated by the pydantic model ``ComplianceYaml`` (``pi_algorithms.yaml_model``;
unknown keys are errors naming the closest known one), then the joint lists are checked against
each other.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, field_validator

from pi_algorithms.errors import InputError
from pi_algorithms.yaml_model import Names, Positive, YamlModel, check_distinct, parse

#: ``alpha`` value asking for the gravity Hessian of the model instead of a number
ALPHA_FROM_MODEL = "model"
#: a list of values > 0 following ``joints``, or one value for every joint
PerJoint = Positive | list[Positive]


class ComplianceYaml(YamlModel):
    """robot.yaml ``compliance:`` as written (see the module docstring)."""

    joints: Names
    stiffness: PerJoint
    motor_inertia: PerJoint
    kp_motor: PerJoint
    ankle_joints: Names
    alpha: Annotated[float, Field(ge=0, allow_inf_nan=False)] | Literal["model"]
    kd_motor: PerJoint | None = None  # validated only: damping does not enter V_T
    kd_link: PerJoint | None = None
    voltage_to_torque: PerJoint = 1.0
    dofs: Annotated[list[Names], Field(min_length=1)] | None = None
    rigid_kp: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None
    joint_armature: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None
    #: not a robot.yaml key any more: refused with where it went
    equilibrium_time: None = Field(None, exclude=True)

    @field_validator("equilibrium_time", mode="before")
    @classmethod
    def _moved(cls, value):
        raise ValueError(
            "moved to condition.yaml (equilibrium_time: a time of the run, s); without it the "
            "settled state is detected"
        )


@dataclass(frozen=True)
class Compliance:
    """Parsed ``compliance:`` section; arrays (n,) in the order of ``joints``; ``dofs``: per model
    DoF the indices of its drives (joints); ``alpha`` N m/rad, None for ``alpha: model``;
    ``rigid_kp`` N m/rad and ``joint_armature`` kg m^2, None when not given.
    """

    joints: tuple[str, ...]
    stiffness: np.ndarray
    motor_inertia: np.ndarray
    kp_motor: np.ndarray
    voltage_to_torque: np.ndarray
    ankle: np.ndarray  # bool (n,)
    dofs: tuple[tuple[int, ...], ...]
    alpha: float | None
    rigid_kp: float | None = None
    joint_armature: float | None = None

    @property
    def motor_gain(self) -> np.ndarray:
        """V_TG K_m1 (n,), N m/rad."""
        return self.voltage_to_torque * self.kp_motor


def parse_compliance(raw, file: str | Path | None = None) -> Compliance:
    """Validate a robot.yaml ``compliance`` mapping; ``InputError`` names the key
    (``compliance.<key>`` or ``compliance.joints[i]``).
    """
    return compliance_config(parse(ComplianceYaml, raw, file, prefix="compliance"), file)


def compliance_config(section: ComplianceYaml, file: str | Path | None) -> Compliance:
    """The validated section as arrays, its joint lists checked against each other."""
    joints = check_distinct(section.joints, "compliance.joints", file)
    if any(a not in joints for a in section.ankle_joints):
        raise InputError(
            "expected a list of compliant joints", file=file, key="compliance.ankle_joints"
        )
    n = len(joints)

    def per_joint(key: str) -> np.ndarray:
        """(n,) values of a list following ``joints`` or of one number for all."""
        value = getattr(section, key)
        arr = np.full(n, float(value)) if isinstance(value, float) else np.array(value, dtype=float)
        if arr.shape != (n,):
            raise InputError(
                f"expected {n} numbers (one per joint)", file=file, key=f"compliance.{key}"
            )
        return arr

    for key in ("kd_motor", "kd_link"):
        if getattr(section, key) is not None:
            per_joint(key)
    return Compliance(
        joints=joints,
        stiffness=per_joint("stiffness"),
        motor_inertia=per_joint("motor_inertia"),
        kp_motor=per_joint("kp_motor"),
        voltage_to_torque=per_joint("voltage_to_torque"),
        ankle=np.isin(np.asarray(joints), section.ankle_joints),
        dofs=_dofs(section.dofs, joints, file),
        alpha=None if section.alpha == ALPHA_FROM_MODEL else section.alpha,
        rigid_kp=section.rigid_kp,
        joint_armature=section.joint_armature,
    )


def _dofs(
    groups: list[list[str]] | None, joints: tuple[str, ...], file
) -> tuple[tuple[int, ...], ...]:
    """``dofs`` as drive indices per DoF (default: one DoF per joint); each joint listed exactly
    once.
    """
    if groups is None:
        return tuple((i,) for i in range(len(joints)))
    for j, group in enumerate(groups):
        if any(name not in joints for name in group):
            raise InputError(
                f"expected a non-empty list of compliant joints, got {group!r}",
                file=file,
                key=f"compliance.dofs[{j}]",
            )
    dofs = tuple(tuple(joints.index(name) for name in group) for group in groups)
    if sorted(i for dof in dofs for i in dof) != list(range(len(joints))):
        raise InputError(
            "every compliant joint must be in exactly one DoF", file=file, key="compliance.dofs"
        )
    return dofs
