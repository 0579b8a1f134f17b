"""robot.yaml ``compliance:``: joint compliance and controller gains of a series-elastic robot,
read by the Lyapunov margin (``stability.lyapunov``, Spyrakos-Papastavridis et al.)::

    compliance:
      joints: [leg_left_5_joint, leg_right_5_joint, ...]   # compliant joints (URDF names)
      stiffness: [...]        # P, N m/rad
      motor_inertia: [...]    # J (reflected), kg m^2
      kp_motor: [...]         # K_m1 (V_TG K_m1 in N m/rad)
      kd_motor: [...]         # K_m2, N m s/rad, optional (damping: not part of V_T)
      kd_link: [...]          # K_j2, N m s/rad, optional (damping: not part of V_T)
      voltage_to_torque: [...]  # V_TG, optional (1: gains at torque level)
      ankle_joints: [leg_left_5_joint, leg_right_5_joint]   # G: joints summed to the ankle torque
      equilibrium_time: 0.0   # s, optional (default: the first frame): the robot at rest there
      alpha: 0.0              # optional bound of |dg/dq| on the compliant joints, N m/rad
                              # (default: spectral norm of Pinocchio's dg/dq at q_d)

A list of numbers follows ``joints``; a single number applies to every joint. That the joints
exist in the URDF is checked when the model is built (``model.RobotModel.from_config``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pi_algorithms.errors import InputError

GAIN_KEYS = ("stiffness", "motor_inertia", "kp_motor")
OPTIONAL_GAIN_KEYS = ("kd_motor", "kd_link", "voltage_to_torque")
TIME_KEYS = ("equilibrium_time", "alpha")
KEYS = ("joints", "ankle_joints", *GAIN_KEYS, *OPTIONAL_GAIN_KEYS, *TIME_KEYS)


@dataclass(frozen=True)
class Compliance:
    """Parsed ``compliance:`` section; arrays (n,) in the order of ``joints``."""

    joints: tuple[str, ...]
    stiffness: np.ndarray
    motor_inertia: np.ndarray
    kp_motor: np.ndarray
    voltage_to_torque: np.ndarray
    ankle: np.ndarray  # bool (n,)
    equilibrium_time: float | None
    alpha: float | None

    @property
    def td_matrix(self) -> np.ndarray:
        """T_D (2n, 2n) of eq. 7 (S_m = I), N m/rad."""
        P = np.diag(self.stiffness)
        K = np.diag(self.voltage_to_torque * self.kp_motor)
        return np.block([[P, -P], [-P, K + P]])


def parse_compliance(raw, file: str | Path | None = None) -> Compliance:
    """Validate a robot.yaml ``compliance`` mapping; ``InputError`` names the key
    (``compliance.<key>`` or ``compliance.joints[i]``)."""
    if not isinstance(raw, dict):
        raise InputError("expected a mapping", file=file, key="compliance")
    unknown = sorted(set(raw) - set(KEYS))
    if unknown:
        raise InputError(f"unknown key (known: {', '.join(KEYS)})", file=file, key=f"compliance.{unknown[0]}")
    joints = raw.get("joints")
    if not isinstance(joints, list) or not joints:
        raise InputError("expected a non-empty list of joint names", file=file, key="compliance.joints")
    for i, name in enumerate(joints):
        if not isinstance(name, str) or not name or name in joints[:i]:
            raise InputError(f"expected a joint name listed once, got {name!r}", file=file,
                             key=f"compliance.joints[{i}]")
    n = len(joints)

    def numbers(key: str, default: float | None = None) -> np.ndarray | None:
        value = raw.get(key)
        if value is None:
            return None if default is None else np.full(n, float(default))
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InputError("expected numbers", file=file, key=f"compliance.{key}") from None
        arr = np.full(n, float(arr)) if arr.ndim == 0 else arr
        if arr.shape != (n,):
            raise InputError(f"expected {n} numbers (one per joint)", file=file, key=f"compliance.{key}")
        if not np.all(np.isfinite(arr) & (arr > 0)):
            raise InputError("values must be finite and > 0", file=file, key=f"compliance.{key}")
        return arr

    for key in GAIN_KEYS:
        if key not in raw:
            raise InputError("missing required key", file=file, key=f"compliance.{key}")
    for key in ("kd_motor", "kd_link"):
        numbers(key)  # validated only: damping does not enter V_T
    ankles = raw.get("ankle_joints")
    if not isinstance(ankles, list) or not ankles or any(a not in joints for a in ankles):
        raise InputError("expected a list of compliant joints", file=file, key="compliance.ankle_joints")
    scalars = {}
    for key in TIME_KEYS:
        value = raw.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not np.isfinite(value) or value < 0):
            raise InputError("expected a number >= 0", file=file, key=f"compliance.{key}")
        scalars[key] = None if value is None else float(value)
    return Compliance(
        joints=tuple(joints),
        stiffness=numbers("stiffness"),
        motor_inertia=numbers("motor_inertia"),
        kp_motor=numbers("kp_motor"),
        voltage_to_torque=numbers("voltage_to_torque", default=1.0),
        ankle=np.isin(np.asarray(joints), ankles),
        **scalars,
    )
