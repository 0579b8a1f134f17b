"""Joint-space PD with gravity compensation under torque limits (position-controlled robot).

    τ = clip( τ_g(q) + K_p (q_ref − q) + K_d (q̇_ref − q̇),  −τ_max, τ_max )

τ_g, the gravity compensation, is contact-consistent when support frames are given: with the
static equation g(q) = Sᵀ τ + Σ_k J_kᵀ f_k (g: generalized gravity, −m J_comᵀ g_world, equal to
Pinocchio's ``computeGeneralizedGravity`` and one kinematic pass cheaper together with the
Jacobians; J_k: frame Jacobians, LOCAL_WORLD_ALIGNED), the contact wrenches
f are the weighted minimum-norm solution of the 6 base rows g_b = J_bᵀ f (moments weighted by
``MOMENT_ARM``² against forces), and τ_g = g_j − J_jᵀ f. Without supports τ_g = g_j (the
free-floating joint rows: right for limbs in the air, wrong for stance legs). With
``gravity="mujoco"`` g comes from MuJoCo's ``qfrc_bias`` (gravity + Coriolis, at the state before
the last step). τ_max: the URDF effort limits (``Scene.effort_limit``). Units: rad, rad/s, N m;
gains in N m/rad and N m s/rad; joint order ``Scene.joint_names``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import pinocchio as pin
from scipy.linalg import lapack

from simulation.scene import Scene, clip_symmetric

#: length (m) that weighs contact moments against forces in the support distribution
MOMENT_ARM = 0.05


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
    """PD + gravity compensation. ``kp``/``kd``: scalars or per-joint arrays;
    ``gravity``: ``"pinocchio"`` (exact at the current state) or ``"mujoco"`` (qfrc_bias).
    """

    scene: Scene
    kp: float | np.ndarray = 1000.0
    kd: float | np.ndarray = 20.0
    gravity: str = "pinocchio"
    supports: tuple[Support, ...] = ()
    mass: float = field(init=False)

    def __post_init__(self) -> None:
        if self.gravity not in ("pinocchio", "mujoco"):
            raise ValueError(f"gravity must be 'pinocchio' or 'mujoco', not {self.gravity!r}")
        self.mass = pin.computeTotalMass(self.scene.pin_model)

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """Joint torques (N m) that balance gravity at Pinocchio configuration ``q`` on the
        ``supports`` (see module docstring).
        """
        s = self.scene
        if self.gravity == "mujoco":
            g = np.empty(s.pin_model.nv)
            g[:6] = s.data.qfrc_bias[:6]
            g[:3] = pin.Quaternion(q[3:7]).matrix().T @ g[:3]  # world -> base axes (Pinocchio)
            g[6:] = s.data.qfrc_bias[s.dof_adr]
        else:  # this pass also fills the joint Jacobians support_jacobian needs
            jcom = pin.jacobianCenterOfMass(s.pin_model, s.pin_data, q)
            g = -self.mass * jcom.T @ s.pin_model.gravity.linear
        if not self.supports:
            return g[6:]
        jac = support_jacobian(s, q, self.supports, kinematics_done=self.gravity == "pinocchio")
        weight = support_weights(self.supports)[:, None]
        jb = jac[:, :6]
        weighted = weight * jb
        # Jbᵀ W Jb is symmetric positive definite: LAPACK's Cholesky solver, called directly
        # (np.linalg.solve's wrapper costs ~6x more on a 6 x 6 system)
        f = weighted @ lapack.dposv(jb.T @ weighted, g[:6])[1]
        return g[6:] - jac[:, 6:].T @ f

    def torque(self, q_ref: np.ndarray, qd_ref: np.ndarray | None = None) -> np.ndarray:
        """Torques (N m) for joint targets ``q_ref`` (rad) and ``qd_ref`` (rad/s) at the scene's
        current state, clipped to the effort limits (not yet applied).
        """
        q, v = self.scene.robot_state()
        qd_ref = np.zeros_like(q_ref) if qd_ref is None else qd_ref
        tau = self.gravity_torque(q) + self.kp * (q_ref - q[7:]) + self.kd * (qd_ref - v[6:])
        return clip_symmetric(tau, self.scene.effort_limit)

    def control(self, q_ref: np.ndarray, qd_ref: np.ndarray | None = None) -> np.ndarray:
        """Compute and apply the torques (already within the limits); returns them (N m)."""
        tau = self.torque(q_ref, qd_ref)
        self.scene.data.ctrl[:] = tau
        return tau


@lru_cache(maxsize=64)
def support_weights(supports: tuple[Support, ...]) -> np.ndarray:
    """Inverse weights of the minimum-norm distribution: 1 for forces, MOMENT_ARM² for moments."""
    return np.concatenate([[1.0] * 3 + [MOMENT_ARM**2] * 3 if sup.wrench else [1.0] * 3
                           for sup in supports])


def support_jacobian(scene: Scene, q: np.ndarray, supports: tuple[Support, ...],
                     kinematics_done: bool = False) -> np.ndarray:
    """Stacked frame Jacobians (LOCAL_WORLD_ALIGNED; 6 rows per wrench support, 3 per point).
    ``kinematics_done``: the joint Jacobians of ``scene.pin_data`` are already those at ``q``.
    """
    model, data = scene.pin_model, scene.pin_data
    if not kinematics_done:
        pin.computeJointJacobians(model, data, q)
    out = np.empty((len(support_weights(supports)), model.nv))
    row = 0
    for sup in supports:  # getFrameJacobian also sets data.oMf of its frame (not all frames)
        jac = pin.getFrameJacobian(model, data, sup.frame, pin.LOCAL_WORLD_ALIGNED)
        if sup.wrench:
            out[row:row + 6] = jac
            row += 6
        else:  # velocity of the point: v_o + ω × r, r = R offset
            arm = data.oMf[sup.frame].rotation @ np.asarray(sup.offset)
            out[row:row + 3] = jac[:3] - pin.skew(arm) @ jac[3:]
            row += 3
    return out
