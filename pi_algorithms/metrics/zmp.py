"""Zero moment point (zero tangential moment point of a wrench on a plane).

All vectors are in world coordinates (m, N, N·m), one row per frame.
"""

from __future__ import annotations

import numpy as np


def zero_tangential_moment_point(force: np.ndarray, moment_about_origin: np.ndarray,
                                 plane_point: np.ndarray, plane_normal: np.ndarray,
                                 min_normal_force: float = 1e-9) -> np.ndarray:
    """Point p of the plane (P, n) about which the wrench (f, τ_O) has no tangential moment.

    p = P + n × τ_P / (n·f),  τ_P = τ_O − P × f   (n normalized here).

    The moment about p is then n (τ_P·f)/(n·f), parallel to n. For a contact wrench this is the
    centre of pressure / ZMP on that plane.

    Args:
        force: (N, 3) total force f, N.
        moment_about_origin: (N, 3) its moment τ_O about the world origin, N·m.
        plane_point: (3,) or (N, 3) a point P of the plane, m.
        plane_normal: (3,) or (N, 3) plane normal n (any length > 0), pointing to the side the
            force pushes toward (up for a ground reaction).
        min_normal_force: rows with n·f ≤ this (no support force) are NaN, N.

    Returns:
        (N, 3) points in world coordinates, m; NaN rows where undefined.
    """
    force = np.asarray(force, dtype=float)
    point = np.asarray(plane_point, dtype=float)
    normal = np.asarray(plane_normal, dtype=float)
    normal = normal / np.linalg.norm(normal, axis=-1, keepdims=True)
    moment_p = np.asarray(moment_about_origin, dtype=float) - np.cross(point, force)
    normal_force = np.sum(normal * force, axis=-1, keepdims=True)
    supported = normal_force > min_normal_force
    safe = np.where(supported, normal_force, 1.0)
    zmp = point + np.cross(normal, moment_p) / safe
    return np.where(supported, zmp, np.nan)


def zmp_on_plane(
    com: np.ndarray,
    com_acc: np.ndarray,
    ang_mom_rate: np.ndarray,
    mass: float,
    gravity: np.ndarray,
    plane_point: np.ndarray,
    plane_normal: np.ndarray,
    min_normal_force: float = 1e-9,
    external_wrench: np.ndarray | None = None,
) -> np.ndarray:
    """ZMP from whole-body dynamics (gravito-inertial wrench) on the plane (P, n).

    The total contact force is f = m (c̈ − g) and its moment about the world origin
    τ_O = c × f + L̇ (REFERENCE.md §4); the ZMP is their zero tangential moment point. For a
    horizontal plane at height z_P: z_x = c_x − ((c_z − z_P) f_x + L̇_y)/f_z,
    z_y = c_y − ((c_z − z_P) f_y − L̇_x)/f_z. With an external wrench [f_e; τ_e,O] (pushes, hand
    contacts, payloads: what the environment applies besides the contacts of the plane) the
    contact wrench is the gravito-inertial one minus it: f = m (c̈ − g) − f_e,
    τ_O = c × m (c̈ − g) + L̇ − τ_e,O.

    Args:
        com: (N, 3) CoM position c, m.
        com_acc: (N, 3) CoM acceleration c̈, m/s².
        ang_mom_rate: (N, 3) rate of the angular momentum about the CoM L̇ (world axes), N·m.
        mass: total mass m, kg.
        gravity: (3,) gravity vector g, m/s² (e.g. [0, 0, -9.81]).
        plane_point: (3,) or (N, 3) a point P of the plane, m (as in
            :func:`zero_tangential_moment_point`).
        plane_normal: (3,) or (N, 3) plane normal n, pointing to the side the robot stands on.
        min_normal_force: rows with n·f ≤ this are NaN, N.
        external_wrench: (N, 6) [f_e; τ_e,O] the total external wrench on the robot (world axes,
            moment about the world origin; N, N·m), or None.

    Returns:
        (N, 3) ZMP in world coordinates, m; NaN rows where n·f ≤ min_normal_force (free fall).
    """
    com = np.asarray(com, dtype=float)
    force = mass * (np.asarray(com_acc, dtype=float) - np.asarray(gravity, dtype=float))
    moment = np.cross(com, force) + np.asarray(ang_mom_rate, dtype=float)
    if external_wrench is not None:
        force = force - external_wrench[:, :3]
        moment = moment - external_wrench[:, 3:]
    return zero_tangential_moment_point(force, moment, plane_point, plane_normal, min_normal_force)
