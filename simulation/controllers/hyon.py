"""Gravity-compensating, passivity-based full-body force control (Hyon, Hale, Cheng 2007).

Paper: S.-H. Hyon, J. G. Hale, G. Cheng, "Full-body compliant human-humanoid interaction: balancing
in the presence of unknown external forces", IEEE T-RO 23(5), 2007 (``papers/hyon-2007-...``).

Conventions (world frame, z up, SI units):

- ``f_S`` (eq. 19-27) are the forces the robot *applies to* the ground at its contact points (the
  paper's "applied" forces, minus the ground reaction); the gross applied force (GAF) is
  ``f_P = sum f_S`` (eq. 20). Standing still, ``f_P = m g`` points down.
- ``J_S`` (eq. 28) is the Jacobian of the contact points *relative to the CoM* with respect to the
  joint angles, the base attitude held fixed (Pinocchio free-flyer model, world-aligned axes):
  ``J_S = J_point - J_com`` restricted to the joint columns. Gravity enters only through
  ``f_P``: ``J_S^T f_S`` with ``sum f_S = m g`` contains the generalized gravity of the joints.

This module also holds the kinematic pass shared by the whole-body controllers of this package
(:class:`SupportKinematics`): the CoM, the sole corners and sole centres and their CoM-relative
Jacobians, from one forward-kinematics pass per control step.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull

from pi_algorithms.geometry import polygon_frame
from pi_algorithms.model import SIDES
from simulation.controllers.qp import INF, InfeasibleQP, solve_qp


@dataclass(frozen=True)
class SupportState:
    """Kinematic quantities of one control step (world frame, m, m/s).

    ``corners`` (α, 3): sole corner points; ``centres`` (2, 3) and ``rotations`` (2, 3, 3): sole
    centre points and world_R_sole (z up) of the left and right foot; ``com``/``vcom`` (3,): CoM
    position and velocity. ``J_feet`` (2, 6, n): the foot frames' Jacobians over the n joint
    velocities (LOCAL_WORLD_ALIGNED, rows linear then angular), ``J_com`` (3, n) the CoM's,
    ``arms`` (2, k+1, 3): corners then centre of each sole from its foot origin (world axes).
    The CoM-relative Jacobians are computed on first use: :attr:`J_corners`, :attr:`J_centres`.
    """

    com: np.ndarray
    vcom: np.ndarray
    corners: np.ndarray
    centres: np.ndarray
    rotations: np.ndarray
    J_feet: np.ndarray
    J_com: np.ndarray
    arms: np.ndarray

    def _relative_point_jacobians(self, arms: np.ndarray) -> np.ndarray:
        """(2, p, 3, n) for arms (2, p, 3): J_point = J_lin + J_ang x r = J_lin - [r]x J_ang,
        minus the CoM Jacobian (eq. 28).
        """
        arm_skew = (arms @ _LEVI_CIVITA).reshape(*arms.shape, 3)  # (2, p, 3, 3)
        J = self.J_feet
        return J[:, None, :3] - arm_skew @ J[:, None, 3:] - self.J_com

    @cached_property
    def J_corners(self) -> np.ndarray:
        """(α, 3, n): CoM-relative translational Jacobians of the corners."""
        J = self._relative_point_jacobians(self.arms[:, :-1])
        return J.reshape(-1, 3, J.shape[-1])

    @cached_property
    def J_centres(self) -> np.ndarray:
        """(2, 6, n): CoM-relative wrench Jacobians (rows: linear, angular) of the sole centres."""
        linear = self._relative_point_jacobians(self.arms[:, -1:])[:, 0]
        return np.concatenate([linear, self.J_feet[:, 3:]], axis=1)


class SupportKinematics:
    """Forward kinematics of the two soles of a free-flyer Pinocchio model.

    ``foot_frames``: names of the left and right foot link frames; ``sole_corners`` (2, k, 3): the
    sole polygon corners in those frames (robot.yaml ``sole_shape_l/_r``) [m]. The sole frame of a
    foot has its origin at the corners' mean, z along the outward normal of the sole (pointing
    from the ground into the robot) and x along the first polygon edge.
    """

    def __init__(self, model: pin.Model, foot_frames: tuple[str, str], sole_corners: np.ndarray):
        self.model = model
        self.data = model.createData()
        self.mass = float(pin.computeTotalMass(model))
        #: gravity (3,) [m/s^2] of the model (robot.yaml ``gravity``, set by the scene)
        self.gravity = model.gravity.linear.copy()
        self.frame_ids = [model.getFrameId(name) for name in foot_frames]
        for name, fid in zip(foot_frames, self.frame_ids, strict=True):
            if fid >= model.nframes:
                raise ValueError(f"frame '{name}' is not in the model")
        self.local_corners = np.asarray(sole_corners, dtype=float)
        self.local_centres = self.local_corners.mean(axis=1)
        self.local_rotations = np.stack([_sole_rotation(c) for c in self.local_corners])
        #: (2, k+1, 3) the corners then the centre of each sole, in the foot frame
        self._local_points = np.concatenate(
            [self.local_corners, self.local_centres[:, None]], axis=1
        )

    @classmethod
    def from_robot(cls, robot) -> "SupportKinematics":
        """From a :class:`pi_algorithms.model.RobotModel` (its model, foot frames, sole
        polygons).
        """
        names = [robot.model.frames[robot.foot_frames[s]].name for s in SIDES]
        return cls(
            robot.model, (names[0], names[1]), np.stack([robot.sole_polygons[s] for s in SIDES])
        )

    @property
    def n_joints(self) -> int:
        """Number of actuated joints (nv - 6)."""
        return self.model.nv - 6

    def update(self, q: np.ndarray, v: np.ndarray) -> SupportState:
        """One kinematic pass at Pinocchio ``q`` (nq,) and ``v`` (nv,)."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        J_com_full = pin.jacobianCenterOfMass(model, data, False)
        com = data.com[0].copy()
        # getFrameJacobian also sets data.oMf of its frame (no pass over all the model's frames)
        J = np.array([pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
                      for fid in self.frame_ids])[:, :, 6:]  # (2, 6, n)
        placements = [data.oMf[fid] for fid in self.frame_ids]
        R = np.array([p.rotation for p in placements])  # (2, 3, 3) world_R_foot
        # per foot, the corners then the centre, as arms r from the foot origin (world axes)
        arms = self._local_points @ R.transpose(0, 2, 1)  # (2, k+1, 3)
        points = np.array([p.translation for p in placements])[:, None] + arms
        return SupportState(com=com, vcom=J_com_full @ v, corners=points[:, :-1].reshape(-1, 3),
                            centres=points[:, -1], rotations=R @ self.local_rotations,
                            J_feet=J, J_com=J_com_full[:, 6:], arms=arms)


def _levi_civita() -> np.ndarray:
    """(3, 9): ``r @ E`` is the row-major cross-product matrix [r]x, ([r]x)_ik = Σ_j ε_ijk r_j."""
    eps = np.zeros((3, 3, 3))  # indexed [j, i, k]
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        eps[j, i, k], eps[k, i, j] = 1.0, -1.0
    return eps.reshape(3, 9)


_LEVI_CIVITA = _levi_civita()


def _sole_rotation(corners: np.ndarray) -> np.ndarray:
    """foot_R_sole (3, 3) of a planar polygon given in the foot frame: z = outward normal.

    The corners of robot.yaml run around the sole; the normal is oriented towards the foot frame
    origin (the ankle), i.e. out of the ground into the robot.
    """
    return polygon_frame(corners, towards=np.zeros(3))


def hull_order(points_xy: np.ndarray) -> np.ndarray:
    """Indices of the convex-hull vertices of ``points_xy`` (k, 2), counter-clockwise."""
    return ConvexHull(np.asarray(points_xy, dtype=float)).vertices


def project_into_polygon(
    point: np.ndarray, vertices: np.ndarray, margin: float = 0.0
) -> np.ndarray:
    """Closest point (2,) to ``point`` inside the convex polygon ``vertices`` (k, 2,
    counter-clockwise) shrunk by ``margin`` [m]; the point itself when it already lies inside.

    Solved exactly as a 2-variable QP over the edge half-planes. When the shrunk polygon is empty
    (feet lifting or crossed while falling) the vertices' mean is returned.
    """
    v = np.asarray(vertices, dtype=float)
    edges = np.take(v, range(1, len(v) + 1), axis=0, mode="wrap") - v
    normals = edges[:, ::-1] * _OUTWARD  # (e_y, -e_x): outward for counter-clockwise vertices
    normals /= np.sqrt((normals * normals).sum(axis=1))[:, None]
    offsets = -(normals * v).sum(axis=1)  # n.x + b <= 0 inside (outward unit normals)
    p = np.asarray(point, dtype=float)
    if (normals @ p + offsets).max() <= -margin:
        return p.copy()
    try:  # min ½|x - p|²  s.t.  n.x <= -(b + margin)
        return solve_qp(np.eye(2), -p, normals, -(offsets + margin), np.full(len(v), -INF))
    except InfeasibleQP:
        return v.mean(axis=0)


def distribute_gaf(points_xy: np.ndarray, cop: np.ndarray, f_P: np.ndarray) -> np.ndarray:
    """Optimal distribution of the gross applied force over contact points (eqs. 21-27).

    ``points_xy`` (α, 2) contact point coordinates [m], ``cop`` (2,) the desired CoP [m] (inside
    their convex hull), ``f_P`` (3,) the desired GAF [N]. Returns ``f_S`` (α, 3) [N]: the
    minimum-L2-norm forces with ``sum f_S = f_P`` (eq. 20) and ``sum r_xy f_zS = cop f_zP`` (eq.
    19), the tangential forces distributed with the same CoP weighting (eqs. 23-26).

    Each is a right pseudo-inverse ``A^# b = Aᵀ (A Aᵀ)⁻¹ b`` (eqs. 22, 25, 26) with
    A_z = [x; y; 1] (eq. 21), A_x = [x; 1] (eq. 23), A_y = [y; 1] (eq. 24). The Gram matrices of
    A_x and A_y are sub-matrices of that of A_z; the three small systems are solved in closed
    form (Cramer's rule) and ``f_S = A_zᵀ Λ`` is one product, Λ (3, 3) holding the multipliers
    of f_x, f_y, f_z column by column.
    """
    A_z = np.ones((3, len(points_xy)))
    A_z[:2] = np.asarray(points_xy, dtype=float).T  # eq. 21
    (sxx, sxy, sx), (_, syy, sy), (_, _, n) = (A_z @ A_z.T).tolist()
    cx, cy = float(cop[0]), float(cop[1])
    fx, fy, fz = (float(f) for f in f_P)
    lam_x = _solve2(sxx, sx, n, cx * fx, fx)  # eq. 25
    lam_y = _solve2(syy, sy, n, cy * fy, fy)  # eq. 26
    lam_z = _solve3(((sxx, sxy, sx), (sxy, syy, sy), (sx, sy, n)), (cx * fz, cy * fz, fz))  # eq. 22
    multipliers = np.array([[lam_x[0], 0.0, lam_z[0]], [0.0, lam_y[0], lam_z[1]],
                            [lam_x[1], lam_y[1], lam_z[2]]])
    return A_z.T @ multipliers


def _solve2(a: float, b: float, d: float, r0: float, r1: float) -> tuple[float, float]:
    """Solution of the symmetric system [[a, b], [b, d]] x = (r0, r1)."""
    det = a * d - b * b
    return (d * r0 - b * r1) / det, (a * r1 - b * r0) / det


def _solve3(m, r) -> tuple[float, float, float]:
    """Solution of the 3x3 system m x = r by Cramer's rule (m, r: nested tuples of floats)."""
    def det(c0, c1, c2):
        return (c0[0] * (c1[1] * c2[2] - c1[2] * c2[1]) - c1[0] * (c0[1] * c2[2] - c0[2] * c2[1])
                + c2[0] * (c0[1] * c1[2] - c0[2] * c1[1]))
    cols = tuple(zip(*m, strict=True))
    full = det(*cols)
    return tuple(det(*(r if j == i else cols[j] for j in range(3))) / full for i in range(3))


_OUTWARD = np.array([1.0, -1.0])
#: whole-body control period of the balancing controllers [s] (500 Hz, zero-order hold)
CONTROL_PERIOD = 0.002


@dataclass
class HyonGains:
    """Gains of the CoP-constrained balancer (eq. 29) and the damping injection (eq. 15).

    ``kp``/``kd`` (3,): CoM stiffness [N/m] and damping [N s/m] along x, y, z (the paper uses
    (100, 50) horizontally and (5000, 500) vertically on the 94 kg CB robot).
    ``damping`` [N m s/rad]: joint-wise damping D of eq. 15, the same for every joint (the paper
    uses 2 on the legs and 8 on the torso; a joint-space posture spring added to ζ was tried and
    makes standing worse, so the null-space posture is left free, as in the paper).
    ``cop_margin`` [m]: the desired CoP is kept this far inside the support hull (eq. 31-32).
    ``min_normal`` [N]: lower bound of the desired normal force (text after eq. 29).
    """

    kp: tuple[float, float, float] = (1500.0, 1500.0, 5000.0)
    kd: tuple[float, float, float] = (300.0, 300.0, 500.0)
    damping: float = 2.0
    cop_margin: float = 0.015
    min_normal: float = 50.0


@dataclass
class HyonStep:
    """Diagnostics of the last control step: desired GRF sum (3,) [N], desired CoP (2,) [m],
    distributed contact forces f_S (α, 3) [N] (applied by the robot), torques (n,) [N m].
    """

    grf: np.ndarray
    cop: np.ndarray
    f_S: np.ndarray
    tau: np.ndarray


class HyonController:
    """τ = J_S^T f_S + ζ (eq. 28) with f_S from the CoP-constrained balancer (eqs. 29-32, 22-27).

    ``control_period`` [s]: torques are computed every 2 ms (500 Hz) and held in between (the
    paper does not give the rate of CB's whole-body loop, only its 5 kHz joint torque servos).

    ``kinematics``: the support geometry; ``q_ref`` (nq,): the reference configuration whose CoM
    (ground projection and height) is the balance target r̄_C; ``ground_z`` [m]: floor height.
    The support hull's vertex order is taken at ``q_ref`` (feet flat, both in contact).
    """

    def __init__(
        self,
        kinematics: SupportKinematics,
        q_ref: np.ndarray,
        gains: HyonGains | None = None,
        ground_z: float = 0.0,
    ):
        self.kin = kinematics
        self.gains = gains or HyonGains()
        self.q_ref = np.asarray(q_ref, dtype=float).copy()
        self.com_ref = pin.centerOfMass(kinematics.model, kinematics.data, self.q_ref).copy()
        self.ground_z = float(ground_z)
        start = kinematics.update(self.q_ref, np.zeros(kinematics.model.nv))
        self._hull = hull_order(start.corners[:, :2])
        self._weight = -kinematics.mass * kinematics.gravity
        self._kp, self._kd = (
            np.asarray(self.gains.kp, dtype=float),
            np.asarray(self.gains.kd, dtype=float),
        )
        self.last: HyonStep | None = None
        self.control_period = CONTROL_PERIOD

    def desired_grf(self, com: np.ndarray, vcom: np.ndarray) -> np.ndarray:
        """Desired total ground reaction [N]: G-comp plus the CoM PD law (eq. 29, f_P = -GRF)."""
        g = self.gains
        grf = self._weight + self._kp * (self.com_ref - com) - self._kd * vcom
        grf[2] = max(grf[2], g.min_normal)
        return grf

    def torques(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint torques (n,) [N m] at Pinocchio state ``q``, ``v``."""
        s = self.kin.update(q, v)
        grf = self.desired_grf(s.com, s.vcom)
        height = s.com[2] - self.ground_z
        # eq. 31 (ZMP with dL = 0), restricted to the support hull (eq. 32): the modified GAF keeps
        # its moment about the CoM zero, so its horizontal part follows the clamped CoP.
        zmp = s.com[:2] - height * grf[:2] / grf[2]
        cop = project_into_polygon(zmp, s.corners[self._hull, :2], self.gains.cop_margin)
        grf[:2] = (s.com[:2] - cop) * grf[2] / height
        f_S = distribute_gaf(s.corners[:, :2], cop, -grf)
        zeta = -self.gains.damping * v[6:]  # eq. 15
        tau = f_S.ravel() @ s.J_corners.reshape(-1, len(zeta)) + zeta  # eq. 28
        self.last = HyonStep(grf=grf, cop=cop, f_S=f_S, tau=tau)
        return tau
