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
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest.yaml_keys import KeyReader

GAIN_KEYS = ("stiffness", "motor_inertia", "kp_motor")
OPTIONAL_GAIN_KEYS = ("kd_motor", "kd_link", "voltage_to_torque")
#: optional numbers >= 0 describing the robot's other joints (module docstring)
RIGID_KEYS = ("rigid_kp", "joint_armature")
KEYS = ("joints", "ankle_joints", "dofs", "alpha", *GAIN_KEYS, *OPTIONAL_GAIN_KEYS, *RIGID_KEYS)
#: ``alpha`` value asking for the gravity Hessian of the model instead of a number
ALPHA_FROM_MODEL = "model"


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
    if not isinstance(raw, dict):
        raise InputError("expected a mapping", file=file, key="compliance")
    get = KeyReader(file, raw, prefix="compliance.")
    if "equilibrium_time" in raw:
        raise get.fail(
            "equilibrium_time",
            "moved to condition.yaml (equilibrium_time: a time of the run, s); "
            "without it the settled state is detected",
        )
    unknown = sorted(set(raw) - set(KEYS))
    if unknown:
        raise get.fail(unknown[0], f"unknown key (known: {', '.join(KEYS)})")
    for key in ("joints", *GAIN_KEYS, "ankle_joints"):
        if key not in raw:
            raise get.fail(key, "missing required key")
    if "alpha" not in raw:
        raise get.fail(
            "alpha",
            "missing required key: a bound of the gravity Hessian |dg/dq| of the model "
            f"(N m/rad, eq. 4), or '{ALPHA_FROM_MODEL}' to compute it from the URDF",
        )
    joints = get.names("joints")
    ankles = get.names("ankle_joints")
    if any(a not in joints for a in ankles):
        raise get.fail("ankle_joints", "expected a list of compliant joints")
    n = len(joints)

    def per_joint(key: str, default: float | None = None) -> np.ndarray | None:
        """(n,) values > 0 of a list following ``joints`` or one number for all; ``default`` if
        absent.
        """
        value = raw.get(key)
        if value is None:
            return None if default is None else np.full(n, float(default))
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise get.fail(key, "expected numbers") from None
        arr = np.full(n, float(arr)) if arr.ndim == 0 else arr
        if arr.shape != (n,):
            raise get.fail(key, f"expected {n} numbers (one per joint)")
        if not np.all(np.isfinite(arr) & (arr > 0)):
            raise get.fail(key, "values must be finite and > 0")
        return arr

    for key in ("kd_motor", "kd_link"):
        per_joint(key)  # validated only: damping does not enter V_T
    alpha = None if raw["alpha"] == ALPHA_FROM_MODEL else get.number("alpha")
    if alpha is not None and alpha < 0:
        raise get.fail("alpha", f"expected a number >= 0 or '{ALPHA_FROM_MODEL}'")
    rigid = {key: get.number(key) if key in raw else None for key in RIGID_KEYS}
    for key, value in rigid.items():
        if value is not None and value < 0:
            raise get.fail(key, "expected a number >= 0")
    return Compliance(
        joints=joints,
        stiffness=per_joint("stiffness"),
        motor_inertia=per_joint("motor_inertia"),
        kp_motor=per_joint("kp_motor"),
        voltage_to_torque=per_joint("voltage_to_torque", default=1.0),
        ankle=np.isin(np.asarray(joints), ankles),
        dofs=_dofs(get, raw, joints),
        alpha=alpha,
        **rigid,
    )


def _dofs(get: KeyReader, raw: dict, joints: tuple[str, ...]) -> tuple[tuple[int, ...], ...]:
    """``dofs`` as drive indices per DoF (default: one DoF per joint); each joint listed exactly
    once.
    """
    if "dofs" not in raw:
        return tuple((i,) for i in range(len(joints)))
    groups = raw["dofs"]
    if not isinstance(groups, list) or not groups:
        raise get.fail("dofs", "expected a list of lists of compliant joints")
    dofs = tuple(_group(get, group, f"dofs[{j}]", joints) for j, group in enumerate(groups))
    listed = [i for dof in dofs for i in dof]
    if sorted(listed) != list(range(len(joints))):
        raise get.fail("dofs", "every compliant joint must be in exactly one DoF")
    return dofs


def _group(get: KeyReader, group, key: str, joints: tuple[str, ...]) -> tuple[int, ...]:
    if not isinstance(group, list) or not group or any(name not in joints for name in group):
        raise get.fail(key, f"expected a non-empty list of compliant joints, got {group!r}")
    return tuple(joints.index(name) for name in group)
