"""The kinematic pass shared by the whole-body balancing controllers (Hyon 2007, Abi-Farraj 2019).

One pass per control update of a free-flyer Pinocchio model gives the CoM, its velocity, the
placements of the two soles and one stacked Jacobian (15, n) over the n joint velocities: the
two sole frames' (6 rows each, linear then angular) and the CoM's (3 rows). Torques follow from
contact wrenches with one product (:meth:`SupportState.joint_torques`), never from per-point
Jacobians.

Conventions (world frame, z up, SI units). A *sole frame* has its origin at the mean of the sole
polygon's corners (robot.yaml ``sole_shape_l/_r``), z along the sole's outward normal (from the
ground into the robot) and x along the polygon's first edge; it is added to a copy of the model
as an operational frame of the foot link. The Jacobians' reference (``reference``):

- ``pin.LOCAL_WORLD_ALIGNED`` (Abi-Farraj): linear rows = velocity of the sole centre, so a
  wrench ``[f; m]`` maps with the moment ``m`` about the sole centre;
- ``pin.WORLD`` (Hyon): linear rows = velocity of the foot point at the world origin, so the
  moment is about the world origin.

Contact Jacobians relative to the CoM (Hyon's J_S, eq. 28; Henze's J̄, Abi-Farraj eq. 7), the
base attitude held fixed: ``J_point − J_com``. With them gravity enters only through the total
contact force. :meth:`SupportState.joint_torques` applies exactly these, summed per foot:
``τ = Σ_k J_kᵀ [f_k; m_k] − J_comᵀ Σ_k f_k``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from pi_algorithms.geometry import polygon_frame
from pi_algorithms.model import SIDES

#: rows of the stacked Jacobian: left sole (0:6), right sole (6:12), CoM (12:15)
COM_ROWS = slice(12, 15)


@dataclass
class SupportState:
    """Kinematic quantities of one control update (world frame, m, m/s).

    ``com``/``vcom`` (3,): CoM position and velocity; ``placements`` (2, 4, 4): world_M_sole of
    the left and right sole (homogeneous; rotation ``[:, :3, :3]``, centre ``[:, :3, 3]``);
    ``J`` (15, n): the stacked Jacobian of the module docstring (in the kinematics'
    ``reference``, joint columns only); ``corners_local`` (2, 4, k): the sole corners as
    homogeneous columns (x, y, 0, 1) in their sole frames; ``reference``: ``pin.WORLD`` or
    ``pin.LOCAL_WORLD_ALIGNED``.
    """

    com: np.ndarray
    vcom: np.ndarray
    placements: np.ndarray
    J: np.ndarray
    corners_local: np.ndarray
    reference: pin.ReferenceFrame

    @property
    def centres(self) -> np.ndarray:
        """(2, 3) sole centres."""
        return self.placements[:, :3, 3]

    @property
    def rotations(self) -> np.ndarray:
        """(2, 3, 3) world_R_sole."""
        return self.placements[:, :3, :3]

    def corner_points(self) -> np.ndarray:
        """(2, 4, k) world corners as homogeneous columns (x, y, z, 1), per sole."""
        return self.placements @ self.corners_local

    @property
    def corners(self) -> np.ndarray:
        """(α, 3) world corners, the left sole's then the right's."""
        return self.corner_points()[:, :3].transpose(0, 2, 1).reshape(-1, 3)

    def joint_torques(self, stacked) -> np.ndarray:
        """τ (n,) [N m] of ``stacked`` (15,) = [f_l; m_l; f_r; m_r; f_com]: the sole wrenches
        mapped by the sole Jacobians, ``f_com`` by the CoM's; CoM-relative contact wrenches
        (the module docstring) give ``f_com = −Σ f``. Any sequence of floats.
        """
        return np.dot(stacked, self.J)

    def _moment_origins(self) -> np.ndarray:
        """(2, 3): the points the sole Jacobians' moments refer to."""
        return self.centres if self.reference == pin.LOCAL_WORLD_ALIGNED else np.zeros((2, 3))

    def _relative_point_jacobians(self, points: np.ndarray) -> np.ndarray:
        """(2, p, 3, n) CoM-relative translational Jacobians of ``points`` (2, p, 3) fixed to the
        soles: J_point = J_lin − [r]x J_ang − J_com, r from the moments' origin (eq. 28).
        """
        arms = points - self._moment_origins()[:, None]
        J = self.J[:12].reshape(2, 6, -1)
        return J[:, None, :3] - _skew_matrices(arms) @ J[:, None, 3:] - self.J[COM_ROWS]

    @cached_property
    def J_corners(self) -> np.ndarray:
        """(α, 3, n): CoM-relative translational Jacobians of the corners (Hyon's J_S)."""
        points = self.corner_points()[:, :3].transpose(0, 2, 1)
        return self._relative_point_jacobians(points).reshape(-1, 3, self.J.shape[1])

    @cached_property
    def J_centres(self) -> np.ndarray:
        """(2, 6, n): CoM-relative wrench Jacobians (rows: linear, angular) of the sole centres."""
        linear = self._relative_point_jacobians(self.centres[:, None])[:, 0]
        return np.concatenate([linear, self.J[:12].reshape(2, 6, -1)[:, 3:]], axis=1)


class SupportKinematics:
    """Forward kinematics of the two soles of a free-flyer Pinocchio model (module docstring).

    ``foot_frames``: names of the left and right foot link frames; ``sole_corners`` (2, k, 3): the
    sole polygon corners in those frames [m]; ``reference``: the Jacobians' reference
    (``pin.LOCAL_WORLD_ALIGNED`` or ``pin.WORLD``). ``model`` is copied (the sole frames are added
    to the copy); ``data`` is the copy's, filled by :meth:`update`.
    """

    def __init__(self, model: pin.Model, foot_frames: tuple[str, str], sole_corners: np.ndarray,
                 reference: pin.ReferenceFrame = pin.LOCAL_WORLD_ALIGNED):
        if reference not in (pin.LOCAL_WORLD_ALIGNED, pin.WORLD):
            raise ValueError(f"reference must be LOCAL_WORLD_ALIGNED or WORLD, not {reference}")
        self.reference = reference
        self.model = pin.Model(model)
        self.mass = float(pin.computeTotalMass(model))
        #: gravity (3,) [m/s^2] of the model (robot.yaml ``gravity``, set by the scene)
        self.gravity = model.gravity.linear.copy()
        local = np.asarray(sole_corners, dtype=float)
        foot_M_sole = [pin.SE3(polygon_frame(c, towards=np.zeros(3)), c.mean(axis=0))
                       for c in local]
        self.sole_ids = [self._add_sole_frame(name, M)
                         for name, M in zip(foot_frames, foot_M_sole, strict=True)]
        self.data = self.model.createData()
        #: (2, 4, k) the corners in their sole frames, homogeneous columns (x, y, 0, 1)
        self.corners_local = np.stack([
            M.inverse().homogeneous @ np.vstack([c.T, np.ones(len(c))])
            for M, c in zip(foot_M_sole, local, strict=True)])
        self.corners_local[:, 2] = 0.0  # planar soles: exactly in the sole plane
        # views into self.data (Pinocchio writes them in place): the CoM and world_M_sole
        self._com = self.data.com[0]
        self._world_soles = [self.data.oMf[fid] for fid in self.sole_ids]

    def _add_sole_frame(self, foot: str, foot_M_sole: pin.SE3) -> int:
        """Add the sole frame of the frame ``foot`` to the model; its frame id."""
        fid = self.model.getFrameId(foot)
        if fid >= self.model.nframes:
            raise ValueError(f"frame '{foot}' is not in the model")
        parent = self.model.frames[fid]
        return self.model.addFrame(pin.Frame(f"{foot}_sole", parent.parentJoint, fid,
                                             parent.placement * foot_M_sole,
                                             pin.FrameType.OP_FRAME))

    @classmethod
    def from_robot(cls, robot, reference: pin.ReferenceFrame = pin.LOCAL_WORLD_ALIGNED
                   ) -> "SupportKinematics":
        """From a :class:`pi_algorithms.model.RobotModel` (its model, foot frames, sole
        polygons).
        """
        names = [robot.model.frames[robot.foot_frames[s]].name for s in SIDES]
        return cls(robot.model, (names[0], names[1]),
                   np.stack([robot.sole_polygons[s] for s in SIDES]), reference)

    @property
    def n_joints(self) -> int:
        """Number of actuated joints (nv - 6)."""
        return self.model.nv - 6

    def update(self, q: np.ndarray, v: np.ndarray) -> SupportState:
        """One kinematic pass at Pinocchio ``q`` (nq,) and ``v`` (nv,): the CoM Jacobian's pass
        (forward kinematics, the joint Jacobians ``data.J``, ``data.com[0]``), then the two sole
        frames' Jacobians (each also places its frame, ``data.oMf``; no pass over all frames).
        """
        model, data, ref = self.model, self.data, self.reference
        left, right = self.sole_ids
        J_com = pin.jacobianCenterOfMass(model, data, q)  # also the joint Jacobians data.J
        J = np.concatenate((pin.getFrameJacobian(model, data, left, ref),
                            pin.getFrameJacobian(model, data, right, ref), J_com))
        sole_left, sole_right = self._world_soles
        placements = np.array((sole_left.homogeneous, sole_right.homogeneous))
        return SupportState(com=self._com.copy(), vcom=J_com @ v, placements=placements,
                            J=J[:, 6:], corners_local=self.corners_local, reference=ref)


def _levi_civita() -> np.ndarray:
    """(3, 9): ``r @ E`` is the row-major cross-product matrix [r]x, ([r]x)_ik = Σ_j ε_ijk r_j."""
    eps = np.zeros((3, 3, 3))  # indexed [j, i, k]
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        eps[j, i, k], eps[k, i, j] = 1.0, -1.0
    return eps.reshape(3, 9)


_SKEW_BASIS = _levi_civita()


def _skew_matrices(r: np.ndarray) -> np.ndarray:
    """Cross-product matrices (..., 3, 3) of vectors r (..., 3), in one product."""
    return (r @ _SKEW_BASIS).reshape(*r.shape, 3)
