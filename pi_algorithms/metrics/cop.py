"""Centre of pressure from foot force-torque sensors.

A wrench row is [f_x, f_y, f_z, τ_x, τ_y, τ_z] (N, N·m): the force the ground exerts on the foot
through the sensor and its moment about the sensor origin, in the frame named by each function.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pi_algorithms.metrics.zmp import zero_tangential_moment_point


def cop_in_sensor_frame(wrench: np.ndarray, sensor_height: float,
                        min_normal_force: float = 1e-9) -> np.ndarray:
    """CoP of one foot in the sensor frame, on the sole plane z = −d (d = sensor height).

    p_x = (−τ_y − d f_x)/f_z,  p_y = (τ_x − d f_y)/f_z   (sensor z axis normal to the sole, up).

    Args:
        wrench: (N, 6) wrench in the sensor frame.
        sensor_height: d, height of the sensor origin above the sole, m.
        min_normal_force: rows with f_z ≤ this (foot unloaded) are NaN, N.

    Returns:
        (N, 2) CoP (x, y) in the sensor frame, m.
    """
    wrench = np.asarray(wrench, dtype=float)
    fx, fy, fz, tx, ty = (wrench[:, i] for i in range(5))
    loaded = fz > min_normal_force
    fz = np.where(loaded, fz, 1.0)
    cop = np.stack([(-ty - sensor_height * fx) / fz, (tx - sensor_height * fy) / fz], axis=1)
    return np.where(loaded[:, None], cop, np.nan)


def wrench_to_world(wrench_local: np.ndarray, rotation: np.ndarray,
                    position: np.ndarray) -> np.ndarray:
    """Express sensor-frame wrenches in world axes, moment about the world origin.

    f_W = R f,  τ_O = R τ + p × f_W.

    Args:
        wrench_local: (N, 6) wrench in the sensor frame (moment about the sensor origin).
        rotation: (N, 3, 3) or (3, 3) world_R_sensor.
        position: (N, 3) or (3,) sensor origin in the world, m.

    Returns:
        (N, 6) [f_W, τ_O] in world coordinates.
    """
    wrench_local = np.asarray(wrench_local, dtype=float)
    rotation = np.asarray(rotation, dtype=float)
    force = np.einsum("...ij,...j->...i", rotation, wrench_local[:, :3])
    moment = np.einsum("...ij,...j->...i", rotation, wrench_local[:, 3:])
    moment = moment + np.cross(np.asarray(position, dtype=float), force)
    return np.concatenate([force, moment], axis=1)


def cop_of_wrenches(world_wrenches: Sequence[np.ndarray], plane_point: np.ndarray,
                    plane_normal: np.ndarray, min_normal_force: float = 1e-9) -> np.ndarray:
    """Combined CoP of several contacts on the plane (P, n): sum the world wrenches (moments
    about the world origin), then the zero tangential moment point of the sum. Exact also when
    the soles are not coplanar or not parallel to the plane.

    Args:
        world_wrenches: list of (N, 6) wrenches [f_W, τ_O] (see :func:`wrench_to_world`).
        plane_point: (3,) or (N, 3) a point P of the plane, world, m.
        plane_normal: (3,) or (N, 3) plane normal n, world (any length > 0).
        min_normal_force: rows with n·Σf ≤ this are NaN, N.

    Returns:
        (N, 3) CoP in world coordinates, m.
    """
    total = np.sum([np.asarray(w, dtype=float) for w in world_wrenches], axis=0)
    return zero_tangential_moment_point(total[:, :3], total[:, 3:], plane_point, plane_normal,
                                        min_normal_force)
