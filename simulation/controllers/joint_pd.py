"""Joint-space PD with gravity compensation under torque limits (position-controlled robot).

    τ = clip( τ_g(q) + K_p (q_ref − q) + K_d (q̇_ref − q̇),  −τ_max, τ_max )

Rates: the PD is a joint servo inside the MuJoCo actuators (``Scene.set_servo``), evaluated at
every physics step in C; every ``control_period`` (:data:`CONTROL_PERIOD`, 500 Hz) the controller
sets the servo commands ``τ_g + K_p q_ref + K_d q̇_ref`` (feed-forward and set-points, held in
between), i.e. a position-controlled robot's servo loop under a 500 Hz set-point stream.

τ_g, the gravity compensation, is contact-consistent when support frames are given: with the
static equation g(q) = Sᵀ τ + Σ_k J_kᵀ f_k (g: generalized gravity, −m J_comᵀ g_world; J_k: the
supports' Jacobians in world axes, 6 rows per flat foot at its frame origin, 3 per point
contact), the contact wrenches f are the weighted minimum-norm solution of the 6 base rows
g_b = J_bᵀ f (moments weighted by ``MOMENT_ARM``² against forces), and τ_g = g_j − J_jᵀ f.
Without supports τ_g = g_j (the free-floating joint rows: right for limbs in the air, wrong for
stance legs). Everything is evaluated on MuJoCo's data at the scene's current state (its CoM
and point Jacobians in MuJoCo's velocity coordinates: the base rows differ from Pinocchio's by an
invertible map, which leaves f and τ_g unchanged; tests compare with Pinocchio). τ_max: the URDF
effort limits (``Scene.effort_limit``), enforced by the actuators. Units: rad, rad/s, N m; gains
in N m/rad and N m s/rad; joint order ``Scene.joint_names``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import mujoco
import numpy as np
from scipy.linalg import lapack

from simulation.scene import Scene

#: length (m) that weighs contact moments against forces in the support distribution
MOMENT_ARM = 0.05
#: period of the set-point and feed-forward updates [s] (500 Hz; the servo runs every step)
CONTROL_PERIOD = 0.002
_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Support:
    """A contact of the gravity distribution: a Pinocchio frame id and whether it transmits a
    full wrench (``wrench=True``, a flat foot, at the frame origin) or a force only (a point
    contact at ``offset``, m, in the frame; e.g. the thigh on the chair).
    """

    frame: int
    wrench: bool = True
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass
class JointPD:
    """PD + gravity compensation. ``kp``/``kd``: scalars or per-joint arrays (the servo gains
    of the scene's actuators, set here); ``supports``: the contacts of the gravity distribution
    (may be changed between updates); ``control_period`` [s].

    An update (:meth:`control`, or :meth:`apply` with precomputed :meth:`servo_targets`) reads
    MuJoCo's kinematics of the current state: call it inside ``Scene.control_step`` (between
    ``mj_step1`` and ``mj_step2``) or after ``Scene.set_state``; after a plain ``mj_step`` they
    are one step old.
    """

    scene: Scene
    kp: float | np.ndarray = 1000.0
    kd: float | np.ndarray = 20.0
    supports: tuple[Support, ...] = ()
    control_period: float = CONTROL_PERIOD
    _weight: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        s = self.scene
        n = len(s.joint_names)
        self.kp = np.broadcast_to(np.asarray(self.kp, dtype=float), n).copy()
        self.kd = np.broadcast_to(np.asarray(self.kd, dtype=float), n).copy()
        s.set_servo(self.kp, self.kd)
        #: the robot's weight [N, world]
        self._weight = -s.robot_mass * s.model.opt.gravity
        self._minus_weight = -self._weight
        #: MuJoCo velocity columns of the robot's joints, Pinocchio order (a slice when in order)
        contiguous = np.array_equal(s.dof_adr, np.arange(6, 6 + n))
        self._joints = slice(6, 6 + n) if contiguous else s.dof_adr
        #: per supports tuple, the preallocated arrays of its distribution (_Distribution)
        self._distributions: dict[tuple[Support, ...], _Distribution] = {}
        self._current: tuple[tuple[Support, ...] | None, _Distribution | None] = (None, None)
        self._points: dict[Support, tuple[int, np.ndarray]] = {}
        self._point = np.empty(3), np.empty(9)  # mj_local2Global's outputs

    def gravity_torque(self) -> np.ndarray:
        """Joint torques (N m) that balance gravity at MuJoCo's current kinematics on the
        ``supports`` (module docstring): τ_g = [J_com; J_k]_jᵀ [−m g; −f].
        """
        s = self.scene
        m, d = s.model, s.data
        dist = self._distribution()
        mujoco.mj_jacSubtreeCom(m, d, dist.com, s.root_body)
        if self.supports:
            point, rot = self._point
            for body, local, linear, angular in dist.points:
                mujoco.mj_local2Global(d, point, rot, local, _IDENTITY, body, 0)
                mujoco.mj_jac(m, d, linear, angular, point, body)
            weighted = np.multiply(dist.weights, dist.base, out=dist.weighted)  # W Jb
            # −f = W Jb (Jbᵀ W Jb)⁻¹ (−g_b), −g_b = −Jc_bᵀ m g: Jbᵀ W Jb is symmetric positive
            # definite, LAPACK's Cholesky solver called directly (np.linalg.solve's wrapper
            # costs ~6x more on a 6 x 6 system); np.dot: the fewest temporaries on these sizes
            minus_g_base = np.dot(self._minus_weight, dist.com_base)
            np.dot(weighted, lapack.dposv(np.dot(dist.base.T, weighted), minus_g_base)[1],
                   out=dist.force)
        return np.dot(dist.rhs, dist.jac[:, self._joints])

    def _distribution(self) -> "_Distribution":
        """The arrays of the current ``supports`` (looked up when the tuple changes: hashing the
        supports costs more than the update).
        """
        supports, dist = self._current
        if supports is not self.supports:
            if self.supports not in self._distributions:
                self._distributions[self.supports] = _Distribution(self, self.supports)
            dist = self._distributions[self.supports]
            self._current = (self.supports, dist)
        return dist

    def support_jacobian(self) -> np.ndarray:
        """Stacked Jacobians (rows, MuJoCo nv) of the ``supports`` at MuJoCo's current
        kinematics, world axes: 3 linear and 3 angular rows at a wrench support's frame origin,
        3 linear rows at a point support (as :meth:`gravity_torque` uses them).
        """
        self.gravity_torque()
        return self._distribution().jac[3:].copy()

    def _support_point(self, support: Support) -> tuple[int, np.ndarray]:
        """MuJoCo body of a support's frame and the contact point in that body's frame (m): the
        frame origin (wrench) or its ``offset`` (point). The bodies' frames are the URDF link
        frames, Pinocchio's joint frames.
        """
        if support not in self._points:
            s = self.scene
            frame = s.pin_model.frames[support.frame]
            body = (s.root_body if frame.parentJoint == 1
                    else s.model.joint(s.pin_model.names[frame.parentJoint]).bodyid[0])
            local = frame.placement.act(np.asarray(support.offset, dtype=float))
            self._points[support] = int(body), local
        return self._points[support]

    def servo_targets(self, q_ref: np.ndarray, qd_ref: np.ndarray | None = None) -> np.ndarray:
        """``K_p q_ref + K_d q̇_ref`` (N m) for joint targets ``q_ref`` (rad) and ``qd_ref``
        (rad/s, default 0), one (n,) or a whole (N, n) reference at once.
        """
        targets = self.kp * q_ref
        return targets if qd_ref is None else targets + self.kd * qd_ref

    def apply(self, targets: np.ndarray) -> None:
        """Set the servo commands ``τ_g + targets`` (:meth:`servo_targets`); the actuators apply
        the PD at every physics step until the next update.
        """
        np.add(self.gravity_torque(), targets, out=self.scene.data.ctrl)

    def control(self, q_ref: np.ndarray, qd_ref: np.ndarray | None = None) -> None:
        """:meth:`apply` the servo targets of ``q_ref`` (rad), ``qd_ref`` (rad/s, default 0)."""
        self.apply(self.servo_targets(q_ref, qd_ref))


class _Distribution:
    """Preallocated arrays of the gravity distribution over one supports tuple: ``jac`` (rows,
    MuJoCo nv) = [CoM Jacobian (3 rows); the supports' Jacobians], its views ``com``,
    ``com_base`` (CoM, base columns) and ``base`` (supports, base columns); ``rhs`` = [weight;
    −f] with the view ``force`` (−f); ``weights`` (rows, 1) and ``weighted`` (W ``base``, the
    update's buffer); ``points``: per support its body,
    contact point in the body frame and the views of its linear and angular (None: a point
    contact) Jacobian rows.
    """

    def __init__(self, pd: JointPD, supports: tuple[Support, ...]):
        rows = len(support_weights(supports)) if supports else 0
        self.jac = np.zeros((3 + rows, pd.scene.model.nv))
        self.com, self.com_base, self.base = self.jac[:3], self.jac[:3, :6], self.jac[3:, :6]
        self.rhs = np.zeros(3 + rows)
        self.rhs[:3] = pd._weight
        self.force = self.rhs[3:]
        self.weights = support_weights(supports)[:, None] if supports else np.zeros((0, 1))
        self.weighted = np.empty_like(self.base)  # W Jb
        self.points = []
        row = 3
        for sup in supports:
            body, local = pd._support_point(sup)
            angular = self.jac[row + 3:row + 6] if sup.wrench else None
            self.points.append((body, local, self.jac[row:row + 3], angular))
            row += 6 if sup.wrench else 3


@lru_cache(maxsize=64)
def support_weights(supports: tuple[Support, ...]) -> np.ndarray:
    """Inverse weights of the minimum-norm distribution: 1 for forces, MOMENT_ARM² for moments."""
    return np.concatenate([[1.0] * 3 + [MOMENT_ARM**2] * 3 if sup.wrench else [1.0] * 3
                           for sup in supports])
