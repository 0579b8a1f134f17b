"""Floating-base coordinates of the unified format -> Pinocchio free-flyer q, v, a.

The 6 base columns are a translation p (world, m) and Euler angles (rad) in a rotation order
``abc`` (REEM-C: ``zyx``), R_world_base = R_a(θa) R_b(θb) R_c(θc), all intrinsic. Their time
derivatives in vel.csv / acc.csv are Euler-angle rates, not angular velocities.

Free-flyer velocity (Pinocchio, base frame): v = [Rᵀ ṗ, ω] with
    w2 = R_bᵀ e_a θ̇a + e_b θ̇b,    ω = R_cᵀ w2 + e_c θ̇c.
Free-flyer acceleration (spatial, as Pinocchio and RBDL use):
    ẇ2 = R_bᵀ e_a θ̈a + e_b θ̈b + w2 × e_b θ̇b,    ω̇ = R_cᵀ ẇ2 + e_c θ̈c + ω × e_c θ̇c,
    a = [Rᵀ p̈ − ω × (Rᵀ ṗ), ω̇].
"""

from __future__ import annotations

import numpy as np

_AXES = {"x": 0, "y": 1, "z": 2}


def axis_rotation(axis: str, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) about the unit axis ``axis`` by ``angle`` (N,) rad."""
    angle = np.asarray(angle, dtype=float).reshape(-1)
    i = _AXES[axis]
    j, k = (i + 1) % 3, (i + 2) % 3
    cos, sin = np.cos(angle), np.sin(angle)
    rot = np.zeros((len(angle), 3, 3))
    rot[:, i, i] = 1.0
    rot[:, j, j], rot[:, j, k] = cos, -sin
    rot[:, k, j], rot[:, k, k] = sin, cos
    return rot


def base_rotation(angles: np.ndarray, order: str) -> np.ndarray:
    """R_world_base (N, 3, 3) = R_a R_b R_c from Euler angles (N, 3) given in ``order``
    (intrinsic).
    """
    angles = np.asarray(angles, dtype=float).reshape(-1, 3)
    a, b, c = (axis_rotation(axis, angles[:, k]) for k, axis in enumerate(order.lower()))
    return a @ b @ c


def base_configuration(base: np.ndarray, order: str) -> np.ndarray:
    """Free-flyer q (N, 7) = [p, quaternion xyzw] from base columns (N, 6): the Hamilton product
    q_a q_b q_c of the three axis quaternions.
    """
    quat = None
    for k, axis in enumerate(order.lower()):
        half = 0.5 * base[:, 3 + k]
        factor = np.zeros((len(base), 4))
        factor[:, _AXES[axis]], factor[:, 3] = np.sin(half), np.cos(half)
        quat = factor if quat is None else _quaternion_product(quat, factor)
    return np.hstack([base[:, :3], quat])


def _quaternion_product(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton products p q of stacks (N, 4) of quaternions xyzw."""
    pv, pw, qv, qw = p[:, :3], p[:, 3:], q[:, :3], q[:, 3:]
    return np.hstack(
        [pw * qv + qw * pv + np.cross(pv, qv), pw * qw - np.sum(pv * qv, axis=1, keepdims=True)]
    )


def _unit(axis: str) -> np.ndarray:
    e = np.zeros(3)
    e[_AXES[axis]] = 1.0
    return e


def _rotate_t(rot: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """Rᵀ v for stacks (N, 3, 3), (N, 3)."""
    return np.einsum("nji,nj->ni", rot, vec)


def base_velocity_acceleration(base_pos: np.ndarray, base_vel: np.ndarray, base_acc: np.ndarray,
                               order: str) -> tuple[np.ndarray, np.ndarray]:
    """Free-flyer v (N, 6) and spatial a (N, 6) (base frame, linear then angular).

    ``base_pos``, ``base_vel``, ``base_acc``: (N, 6) base columns of pos/vel/acc.csv
    (m, m/s, m/s²; rad, rad/s, rad/s²).
    """
    a_ax, b_ax, c_ax = order
    e_a, e_b, e_c = _unit(a_ax), _unit(b_ax), _unit(c_ax)
    rot_b = axis_rotation(b_ax, base_pos[:, 4])
    rot_c = axis_rotation(c_ax, base_pos[:, 5])
    rot = base_rotation(base_pos[:, 3:6], order)
    da, db, dc = base_vel[:, 3:4], base_vel[:, 4:5], base_vel[:, 5:6]
    dda, ddb, ddc = base_acc[:, 3:4], base_acc[:, 4:5], base_acc[:, 5:6]

    rb_t_ea = rot_b.transpose(0, 2, 1) @ e_a                     # R_bᵀ e_a, (N, 3)
    w2 = rb_t_ea * da + e_b * db
    omega = _rotate_t(rot_c, w2) + e_c * dc
    dw2 = rb_t_ea * dda + e_b * ddb + np.cross(w2, e_b * db)
    domega = _rotate_t(rot_c, dw2) + e_c * ddc + np.cross(omega, e_c * dc)

    lin_vel = _rotate_t(rot, base_vel[:, :3])
    lin_acc = _rotate_t(rot, base_acc[:, :3]) - np.cross(omega, lin_vel)
    return np.hstack([lin_vel, omega]), np.hstack([lin_acc, domega])


def velocity_derivative(time: np.ndarray, base_velocity: np.ndarray) -> np.ndarray | None:
    """The time derivative (N, 6) of the free-flyer base velocity ``base_velocity`` (N, 6) at
    ``time`` (N,) s by central differences (``np.gradient``; one-sided at the ends), None when the
    base does not move (the velocity is constant) or there are at most 2 frames.
    """
    if len(time) <= 2 or not np.ptp(base_velocity, axis=0).max() > 0:
        return None
    return np.gradient(base_velocity, time, axis=0)
