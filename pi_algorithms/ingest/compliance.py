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
from pi_algorithms.ingest.yaml_keys import KeyReader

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
    get = KeyReader(file, raw, prefix="compliance.")
    unknown = sorted(set(raw) - set(KEYS))
    if unknown:
        raise get.fail(unknown[0], f"unknown key (known: {', '.join(KEYS)})")
    for key in ("joints", *GAIN_KEYS, "ankle_joints"):
        if key not in raw:
            raise get.fail(key, "missing required key")
    joints = get.names("joints")
    ankles = get.names("ankle_joints")
    if any(a not in joints for a in ankles):
        raise get.fail("ankle_joints", "expected a list of compliant joints")
    n = len(joints)

    def per_joint(key: str, default: float | None = None) -> np.ndarray | None:
        """(n,) values > 0 of a list following ``joints`` or one number for all; ``default`` if absent."""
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
    scalars = {key: None if raw.get(key) is None else get.number(key) for key in TIME_KEYS}
    negative = [key for key, value in scalars.items() if value is not None and value < 0]
    if negative:
        raise get.fail(negative[0], "expected a number >= 0")
    return Compliance(
        joints=joints,
        stiffness=per_joint("stiffness"),
        motor_inertia=per_joint("motor_inertia"),
        kp_motor=per_joint("kp_motor"),
        voltage_to_torque=per_joint("voltage_to_torque", default=1.0),
        ankle=np.isin(np.asarray(joints), ankles),
        **scalars,
    )
