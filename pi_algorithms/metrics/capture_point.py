"""Instantaneous capture point of the linear inverted pendulum."""

from __future__ import annotations

import numpy as np


def capture_point(com: np.ndarray, com_vel: np.ndarray, gravity_norm: float,
                  ground_height: float | np.ndarray,
                  direction: np.ndarray | None = None) -> np.ndarray:
    """Capture point ξ = c_xy + ċ_xy / ω with ω = √(g / (c_z − z_ground)) (world axes, z up).

    Uses the full horizontal CoM velocity. Only to reproduce the original EUROBENCH tool
    (REFERENCE.md §3, defect 9) give ``direction``: then only the velocity component along it is
    used, ξ = c_xy + (ċ·u) u / ω (the tool used the FPE step direction,
    :func:`pi_algorithms.metrics.fpe.step_direction`).

    Args:
        com: (N, 3) CoM position, m.
        com_vel: (N, 3) CoM velocity, m/s.
        gravity_norm: g, m/s².
        ground_height: z of the ground, scalar or (N,), m.
        direction: optional (N, 2) unit vectors u.

    Returns:
        (N, 2) capture point (x, y), m; NaN where the CoM is not above the ground.
    """
    com = np.asarray(com, dtype=float)
    height = com[:, 2] - np.asarray(ground_height, dtype=float)
    above = height > 0
    omega = np.sqrt(gravity_norm / np.where(above, height, 1.0))
    vel = np.asarray(com_vel, dtype=float)[:, :2]
    if direction is not None:
        u = np.asarray(direction, dtype=float)
        vel = np.sum(vel * u, axis=1, keepdims=True) * u
    cp = com[:, :2] + vel / omega[:, None]
    return np.where(above[:, None], cp, np.nan)
