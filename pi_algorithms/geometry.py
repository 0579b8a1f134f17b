"""Rotations and planar polygons shared by the PI core and the simulator.

Rotations are 3x3 matrices ``parent_R_child`` whose columns are the child's axes in the parent
frame; where Pinocchio has the operation (``pin.skew``, ``pin.log3``, ``pin.exp3``) it is used.
Polygons are (..., k, 3) corner arrays, in order around the polygon, in metres.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def skew(r: np.ndarray) -> np.ndarray:
    """Cross-product matrix ``[r]x`` (3, 3) of ``r`` (3,): ``skew(r) @ f == np.cross(r, f)``."""
    return pin.skew(np.asarray(r, dtype=float))


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) of a rotation matrix: axis times angle, rad (``pin.log3``)."""
    return pin.log3(np.asarray(rotation, dtype=float))


def rotation_from_normal(normal: np.ndarray, x_hint: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) whose z column is the unit ``normal`` (..., 3) and whose x column is
    ``x_hint`` (..., 3) projected onto the plane normal to it (it must not be parallel to the
    normal); y = z x x. Used for contact and sole frames: z out of the surface into the robot.
    """
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    x = np.asarray(x_hint, dtype=float)
    x = x - np.sum(x * n, axis=-1, keepdims=True) * n
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(n, x), n], axis=-1)


def tangent_hint(normal: np.ndarray) -> np.ndarray:
    """A direction (..., 3) never parallel to ``normal`` (..., 3, unit): world x, or world y where
    the normal is within ~26 degrees of x.
    """
    n = np.asarray(normal, dtype=float)
    return np.where(np.abs(n[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])


def polygon_normal(corners: np.ndarray) -> np.ndarray:
    """Unit normal (..., 3) of flat polygons (..., k, 3), from the cross product of two diagonals
    (exact for planar corners, k >= 3); its sign follows the corners' order (right-hand rule).
    """
    c = np.asarray(corners, dtype=float)
    k = c.shape[-2]
    n = np.cross(c[..., k // 2, :] - c[..., 0, :], c[..., (3 * k) // 4, :] - c[..., k // 4, :])
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def polygon_frame(corners: np.ndarray, towards: np.ndarray) -> np.ndarray:
    """Rotation (3, 3) of a flat polygon (k, 3): z its normal, on the side of the point
    ``towards`` (3,), x along its first edge.
    """
    c = np.asarray(corners, dtype=float)
    n = polygon_normal(c)
    if n @ (np.asarray(towards, dtype=float) - c.mean(axis=0)) < 0:
        n = -n
    return rotation_from_normal(n, c[1] - c[0])
