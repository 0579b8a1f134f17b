"""Push-recovery PIs of one run, as pure functions over arrays (world frame, SI units).

- **CoM excursion**: the largest horizontal distance (m) of the CoM from where it was at the push.
- **recovery time**: from the push start until the horizontal CoM speed stays below
  ``REST_SPEED`` (0.05 m/s) to the end of the run, which must last ``REST_HOLD`` (0.2 s) more; NaN
  when the robot never comes to rest.
- **recovered**: no fall (the CoM stays above ``FALL_HEIGHT_RATIO`` (0.8) of its height at the
  push and the base tilts less than ``FALL_TILT`` (0.6 rad), as the simulation's fall criterion)
  and the recovery time is defined.

The max survived impulse per controller is the protocol score (``protocols/push_recovery.yaml``).
"""

from __future__ import annotations

import numpy as np

REST_SPEED = 0.05  # m/s
REST_HOLD = 0.2  # s
FALL_HEIGHT_RATIO = 0.8
FALL_TILT = 0.6  # rad


def base_tilt(quaternion_xyzw: np.ndarray) -> np.ndarray:
    """Angle (N,) rad between the base z axis and the world z axis, from (N, 4) quaternions xyzw."""
    x, y = quaternion_xyzw[:, 0], quaternion_xyzw[:, 1]
    norm2 = np.sum(quaternion_xyzw**2, axis=1)
    return np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y) / norm2, -1.0, 1.0))


def _frame_at(time: np.ndarray, t: float) -> int:
    """Index of the first frame at or after ``t`` (s), clipped to the run."""
    return int(np.clip(np.searchsorted(time, t), 0, len(time) - 1))


def com_excursion(time: np.ndarray, com: np.ndarray, push_time: float) -> float:
    """Max horizontal distance (m) of the CoM (N, 3) from its position at ``push_time`` (s)."""
    k = _frame_at(time, push_time)
    return float(np.max(np.linalg.norm(com[k:, :2] - com[k, :2], axis=1)))


def recovery_time(
    time: np.ndarray, com_vel: np.ndarray, push_time: float, push_duration: float = 0.0
) -> float:
    """Time (s) from the push start until the horizontal CoM speed (from (N, 3) m/s) stays at
    rest.
    """
    moving = (np.linalg.norm(com_vel[:, :2], axis=1) >= REST_SPEED) | (
        time < push_time + push_duration
    )
    i = int(np.flatnonzero(moving)[-1]) + 1 if moving.any() else 0
    if i >= len(time) or time[-1] - time[i] < REST_HOLD:
        return np.nan
    return float(time[i] - push_time)


def fell(time: np.ndarray, com: np.ndarray, tilt: np.ndarray, push_time: float) -> bool:
    """True when, from ``push_time`` (s) on, the CoM (N, 3) m drops below FALL_HEIGHT_RATIO of its
    height at the push or the base ``tilt`` (N,) rad exceeds FALL_TILT.
    """
    k = _frame_at(time, push_time)
    return bool(np.min(com[k:, 2]) < FALL_HEIGHT_RATIO * com[k, 2] or np.max(tilt[k:]) > FALL_TILT)
