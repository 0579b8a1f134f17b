"""Passivity-based balancing: wrench-distribution QP and GIWC potential (Abi-Farraj et al. 2019).

Paper: F. Abi-Farraj, B. Henze, C. Ott, P. Robuffo Giordano, M. A. Roa, "Torque-based balancing for
a humanoid robot performing high-force interaction tasks", IEEE RA-L 4(2), 2019
(``papers/abi-farraj-...``); the balancing framework is Henze, Roa, Ott, IJRR 2016.

Conventions (world frame, z up, SI units; the paper's signs are restated physically):

- ``F_bal`` (12,): the wrenches ``[f; τ]`` the floor applies *to* the left and right sole,
  world axes, moments about each sole centre. ``p`` (3,) per hand: the force the hand compliance
  commands the hand to apply *to the environment* (the paper's F_int, eq. 9, "commanded, not
  measured").
- CoM wrench balance (eq. 5): ``Σ Ad_k F_k = F_c − [m g; 0] + Σ Ad_h [p_h; 0]`` about the CoM, where
  ``Ad_k`` moves a wrench from sole centre k to the CoM and ``F_c`` is the compliance wrench.
- Joint torques (eq. 7): ``τ = −J̄_balᵀ F_bal + J̄_intᵀ p − D q̇`` with J̄ the CoM-relative Jacobians
  (:class:`simulation.controllers.support.SupportKinematics`, sole-centred Jacobians), applied as
  one product (:meth:`~simulation.controllers.support.SupportState.joint_torques`).
- GIWC (eqs. 8-14): the cone ξ of the total floor wrench at a fixed world point P is the face
  matrix of :mod:`pi_algorithms.stability.wrench_cone` (``A w ≤ 0``, unit rows, so ``b = 0`` and
  ``|A_i| = 1``); the quasi-static balancing wrench (eq. 12) is
  ``w(c) = −[m g; (c − P) × m g] + Σ_h [p_h; (x_h − P) × p_h]``, ``d_i = −A_i w`` (eq. 11),
  ``H = Σ 1/d_i`` (eq. 13) and ``∂H/∂c_xy = Σ_i A_i ∂w/∂c_xy / d_i²`` (eq. 14) with
  ``∂w/∂c = [0; [m g]×]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pi_algorithms.geometry import skew
from pi_algorithms.stability.wrench_cone import Contact, contact_wrench_cone, rectangle_face_matrix
from simulation.contact_sums import moment_sum
from simulation.controllers.hyon import CONTROL_PERIOD
from simulation.controllers.qp import INF, DenseQP, InfeasibleQP, QPNotSolved
from simulation.controllers.support import SupportKinematics, SupportState

#: weight of the CoM wrench balance (eq. 5) once relaxed to a penalty (infeasible QP)
RELAXED_WEIGHT = 1e4


@dataclass
class AbiFarrajGains:
    """Gains and contact-model parameters.

    ``stiffness`` [N/m]: the gradient gain k_b (eq. 15) is set so that k_b ∇²H at the start
    equals this horizontal CoM stiffness; ``damping_xy`` [N s/m]: D_c,b (eq. 15); ``kz``/``dz``
    [N/m, N s/m]: CoM height compliance (F_c,i); ``k_rot``/``d_rot`` [N m/rad, N m s/rad]: pelvis
    attitude compliance (F_c,i); ``joint_damping`` [N m s/rad]; ``friction`` μ̃ and ``cop_scale``
    (share of the sole half-sizes allowed for the CoP) of eq. 6; ``min_normal`` f_z^min [N] (eq. 6,
    the paper uses 50 N); ``moment_weight``: Q weight of the moments relative to the forces (eq. 4).
    ``hand_stiffness``/``hand_damping`` [N/m, N s/m]: Cartesian compliance of the hands.
    ``posture_kp``/``posture_kd`` [N m/rad, N m s/rad]: joint compliance of the trunk and head
    (joints named ``posture_prefixes``) to their start angles, the null-space posture task of
    Henze's framework [5]; without it the torso bows under a payload until a hip saturates.
    """

    stiffness: float = 1500.0
    damping_xy: float = 300.0
    kz: float = 5000.0
    dz: float = 500.0
    k_rot: float = 400.0
    d_rot: float = 40.0
    joint_damping: float = 2.0
    friction: float = 0.7
    cop_scale: float = 0.9
    min_normal: float = 20.0
    moment_weight: float = 50.0
    hand_stiffness: float = 2000.0
    hand_damping: float = 100.0
    posture_kp: float = 300.0
    posture_kd: float = 20.0
    posture_prefixes: tuple[str, ...] = ("torso", "head")


@dataclass
class AbiFarrajStep:
    """Diagnostics of the last step: CoM wrench F_c (6,), floor wrenches F_bal (2, 6), hand forces
    p (h, 3), GIWC potential H, margin min d_i, whether the QP equality held (False: relaxed).
    """

    F_c: np.ndarray
    F_bal: np.ndarray
    hand_forces: np.ndarray
    potential: float
    margin: float
    exact: bool


class AbiFarrajController:
    """Balancing controller of eqs. 4-7 with the CoM driven by the GIWC potential (eqs. 13-15).

    ``kinematics``: support geometry (Jacobians at the sole centres, ``pin.LOCAL_WORLD_ALIGNED``);
    ``q_ref`` (nq,): start configuration (CoM height and pelvis attitude targets; feet assumed
    static as in the paper, so the GIWC is computed once); ``hand_frames``: frame names of hands
    under Cartesian compliance, whose targets are their positions at ``q_ref`` unless set with
    :meth:`set_hand_targets`. ``control_period`` [s]: torques are computed every 2 ms (500 Hz,
    :data:`simulation.controllers.hyon.CONTROL_PERIOD`) and held in between (the paper does not
    state TORO's rate).
    """

    def __init__(self, kinematics: SupportKinematics, q_ref: np.ndarray,
                 gains: AbiFarrajGains | None = None, hand_frames: tuple[str, ...] = ()):
        if kinematics.reference != pin.LOCAL_WORLD_ALIGNED:
            raise ValueError("AbiFarrajController needs sole-centred Jacobians "
                             "(SupportKinematics(reference=pin.LOCAL_WORLD_ALIGNED))")
        self.kin = kinematics
        self.gains = g = gains or AbiFarrajGains()
        model = kinematics.model
        self.q_ref = np.asarray(q_ref, dtype=float).copy()
        s0 = kinematics.update(self.q_ref, np.zeros(model.nv))
        self.com_z = s0.com[2]
        self.R_ref = kinematics.data.oMi[1].rotation.copy()
        self._base = kinematics.data.oMi[1]  # world_M_pelvis, written in place by update()
        self._q_ref_joints = self.q_ref[7:]
        self._joint_stiffness, self._joint_damping = self._joint_gains(model)
        self.hand_ids = [model.getFrameId(n) for n in hand_frames]
        self._no_hands = (np.zeros((0, 3)), np.zeros((0, 3, kinematics.n_joints)), np.zeros((0, 3)))
        pin.updateFramePlacements(model, kinematics.data)  # update() places the soles only
        hands = [kinematics.data.oMf[i].translation for i in self.hand_ids]
        self.hand_targets = np.array(hands).reshape(-1, 3)
        self.point = s0.centres.mean(axis=0)
        # (2, 2): X, Y per foot
        half = 0.5 * np.ptp(kinematics.corners_local[:, :2], axis=2) * g.cop_scale
        contacts = [Contact.rectangle(c, R, hx, hy, g.friction)
                    for c, R, (hx, hy) in zip(s0.centres, s0.rotations, half, strict=True)]
        self.faces = contact_wrench_cone(contacts, self.point)  # eq. 8, constant for static feet
        self._foot_faces = [rectangle_face_matrix(hx, hy, g.friction) for hx, hy in half]
        self.faces /= np.linalg.norm(self.faces, axis=1)[:, None]  # unit rows: d_i = -A_i w
        mg = kinematics.mass * kinematics.gravity
        self._dw_dc = np.zeros((6, 3))  # w(c) = w(P) + ∂w/∂c (c - P), eq. 12
        self._dw_dc[3:] = skew(mg)
        self._w_point = -np.concatenate([mg, np.zeros(3)])
        self._faces_dw_dc = self.faces @ self._dw_dc[:, :2]  # eq. 14: ∂d_i/∂c_xy = -A_i ∂w/∂c_xy
        self._distances_per_com = -self.faces @ self._dw_dc  # eq. 11 of eq. 12, affine in c
        self._distances_at_origin = (-self.faces @ self._w_point
                                     - self._distances_per_com @ self.point)
        self._Q = np.diag([1.0] * 3 + [g.moment_weight] * 3 + [1.0] * 3 + [g.moment_weight] * 3)
        half_weight = -0.5 * kinematics.mass * kinematics.gravity[2]
        self._F_def = np.tile([0.0, 0.0, half_weight, 0.0, 0.0, 0.0], 2)
        self._gravity_wrench = np.concatenate([kinematics.mass * kinematics.gravity, np.zeros(3)])
        self._init_qp()
        hessian = self._potential_hessian(s0.com, np.zeros_like(self.hand_targets))
        self.k_b = g.stiffness / np.mean(np.diag(hessian))
        self.last: AbiFarrajStep | None = None
        self.control_period = CONTROL_PERIOD
        #: control updates (settling included) whose QP was infeasible with eq. 5 as an equality
        #: or cycled (solved relaxed)
        self.relaxed_updates = 0

    def _joint_gains(self, model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
        """Per-joint stiffness (n,) [N m/rad] and damping (n,) [N m s/rad] of the joint terms:
        the joint damping everywhere, plus the posture compliance on the trunk and head
        (joints named ``posture_prefixes``).
        """
        g = self.gains
        names = [model.names[j] for j in range(2, model.njoints)]
        posture = np.array([n.startswith(g.posture_prefixes) for n in names])
        return (np.where(posture, g.posture_kp, 0.0),
                g.joint_damping + np.where(posture, g.posture_kd, 0.0))

    def set_hand_targets(self, targets: np.ndarray) -> None:
        """Hand compliance set-points (h, 3) [m, world]."""
        self.hand_targets = np.asarray(targets, dtype=float).reshape(-1, 3)

    # -- GIWC potential (eqs. 11-14) ----------------------------------------------------------
    def balancing_wrench(self, com: np.ndarray, hand_pos: np.ndarray,
                         hand_forces: np.ndarray) -> np.ndarray:
        """Quasi-static floor wrench (6,) at the cone point needed to hold the robot (eq. 12)."""
        w = self._w_point + self._dw_dc @ (com - self.point)  # −[m g; (c − P) × m g]
        if len(hand_forces):
            w[:3] += hand_forces.sum(axis=0)
            w[3:] += moment_sum(hand_pos - self.point, hand_forces)
        return w

    def potential(self, w: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """H (eq. 13), its gradient over c_xy (eq. 14) and the distances d_i (eq. 11) of wrench
        w.
        """
        d = -(self.faces @ w)
        return *self._potential_terms(d)[:2], d

    def _potential_terms(self, d: np.ndarray) -> tuple[float, np.ndarray, float]:
        """H, ∂H/∂c_xy (eqs. 13-14) and the margin min d_i of the distances ``d`` (eq. 11)."""
        margin = d.min()
        if margin <= 0:
            return float("inf"), np.zeros(2), float(margin)
        inverse = 1.0 / d
        return float(inverse.sum()), (inverse * inverse) @ self._faces_dw_dc, float(margin)

    def _distances(self, com: np.ndarray, hand_pos: np.ndarray,
                   hand_forces: np.ndarray) -> np.ndarray:
        """d_i (eq. 11) of the balancing wrench (eq. 12) at CoM ``com``: without hands the affine
        map ``d(c) = d(0) + ∂d/∂c c`` (one product).
        """
        if len(hand_forces):
            return -(self.faces @ self.balancing_wrench(com, hand_pos, hand_forces))
        return self._distances_at_origin + self._distances_per_com @ com

    def _potential_hessian(self, com: np.ndarray, hand_forces: np.ndarray,
                           step: float = 1e-4) -> np.ndarray:
        hands = self.hand_targets
        cols = []
        for k in range(2):
            e = np.zeros(3)
            e[k] = step
            g_plus = self.potential(self.balancing_wrench(com + e, hands, hand_forces))[1]
            g_minus = self.potential(self.balancing_wrench(com - e, hands, hand_forces))[1]
            cols.append((g_plus - g_minus) / (2 * step))
        return np.column_stack(cols)

    # -- control step -------------------------------------------------------------------------
    def torques(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Joint torques (n,) [N m] at the Pinocchio state ``q``, ``v``."""
        g, kin = self.gains, self.kin
        s = kin.update(q, v)
        hand_pos, hand_J, hand_vel = self._hands(v)
        hand_forces = (g.hand_stiffness * (self.hand_targets - hand_pos) - g.hand_damping * hand_vel
                       if self.hand_ids else hand_pos)
        H, grad, margin = self._potential_terms(self._distances(s.com, hand_pos, hand_forces))
        (gx, gy), (_, _, cz), (vx, vy, vz) = grad.tolist(), s.com.tolist(), s.vcom.tolist()
        F_c = np.empty(6)
        F_c[:3] = (-self.k_b * gx - g.damping_xy * vx, -self.k_b * gy - g.damping_xy * vy,  # eq. 15
                   g.kz * (self.com_z - cz) - g.dz * vz)
        R = self._base.rotation
        F_c[3:] = -g.k_rot * pin.log3(R @ self.R_ref.T) - g.d_rot * (R @ v[3:6])
        F_bal, exact = self._distribute(s, F_c, hand_pos, hand_forces)
        self.relaxed_updates += not exact
        tau = s.joint_torques(F_bal @ self._stacked_wrenches)  # eq. 7
        if len(hand_forces):
            tau += hand_forces.ravel() @ hand_J.reshape(-1, hand_J.shape[-1])
        tau += self._joint_stiffness * (self._q_ref_joints - q[7:]) - self._joint_damping * v[6:]
        self.last = AbiFarrajStep(F_c=F_c, F_bal=F_bal.reshape(2, 6), hand_forces=hand_forces,
                                  potential=H, margin=margin, exact=exact)
        return tau

    def diagnostics(self) -> dict[str, int]:
        """condition.yaml keys of the run: ``qp_relaxed_updates`` (see :attr:`relaxed_updates`)."""
        return {"qp_relaxed_updates": self.relaxed_updates}

    def logged(self) -> dict[str, float]:
        """Per-step values for the ground truth: GIWC potential H (eq. 13) and margin min d_i."""
        return {"giwc_potential": self.last.potential, "giwc_margin": self.last.margin}

    def _hands(self, v: np.ndarray):
        """Hand positions (h, 3), CoM-relative translational Jacobians (h, 3, n), velocities (h,
        3).
        """
        if not self.hand_ids:
            return self._no_hands
        model, data = self.kin.model, self.kin.data
        J = np.array([pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
                      for fid in self.hand_ids])  # (h, 3, nv); also places the hand frames (oMf)
        pos = np.array([data.oMf[fid].translation for fid in self.hand_ids])
        # data.Jcom: filled by SupportKinematics.update of this step
        return pos, J[:, :, 6:] - data.Jcom[:, 6:], J @ v

    def _init_qp(self) -> None:
        """Constraint rows of eqs. 5-6 with their constant entries, bounds, and the two solvers
        (exact: eq. 5 as equality; relaxed: eq. 5 as a penalty), which keep their workspaces.
        Per foot the 17 inequality rows are the local ones (16 cone rows, f_z >= f_min) turned
        into world axes each update (:meth:`_distribute`); the changing entries are written
        through views into the exact QP's matrix.
        """
        A = np.zeros((6 + 34, 12))  # eq. 5 (6 rows), per foot 16 cone rows + f_z >= f_min
        A[:3, 0:3] = A[:3, 6:9] = np.eye(3)  # Σ forces
        A[3:6, 3:6] = A[3:6, 9:12] = np.eye(3)  # Σ moments + arms x forces
        lower = np.zeros(40)
        lower[[6 + 16, 6 + 33]] = self.gains.min_normal
        cost = -self._Q @ self._F_def  # ½ (F − F_def)ᵀ Q (F − F_def) up to a constant (eq. 4)
        self._qp = DenseQP(self._Q, cost, A, np.full(40, INF), lower, n_eq=6)
        self._relaxed = DenseQP(self._Q, cost, A[6:], np.full(34, INF), lower[6:])
        A = self._qp.A
        # moment rows 3:6, force columns of foot k: [d_k]x, d_k = sole centre - CoM; its six
        # non-zero entries are d_k @ _arm_signs at these flat indices of A
        rows, cols, self._arm_signs = _skew_pattern()
        self._arm_entries = (3 + rows) * 12 + cols + 6 * np.arange(2)[:, None]  # (2, 6)
        self._A_flat = A.reshape(-1)
        # (2, 2, 3, 17): per foot the transposed sole-frame rows of eq. 6 (-A w >= 0) and n.f >=
        # f_min, force then moment columns; the world rows are R_k times them
        normal = np.array([[0.0, 0.0, 1.0, 0.0, 0.0, 0.0]])
        self._rows_local_T = np.stack([np.vstack([-faces, normal]).T.reshape(2, 3, 17)
                                       for faces in self._foot_faces])
        # the same layout as a view of A's diagonal blocks (rows 6 + 17 k + r, columns 6 k + c)
        item = A.itemsize
        self._A_feet_T = np.lib.stride_tricks.as_strided(
            A[6:], shape=(2, 2, 3, 17), strides=((17 * 12 + 6) * item, 3 * item, item, 12 * item))
        #: (12, 15): the QP's F_bal to the stacked vector of SupportState.joint_torques, eq. 7:
        #: −F_bal on the soles, Σ f on the CoM
        force_sum = np.vstack([np.eye(3), np.zeros((3, 3))] * 2)
        self._stacked_wrenches = np.hstack([-np.eye(12), force_sum])

    def _distribute(self, s: SupportState, F_c: np.ndarray, hand_pos: np.ndarray,
                    hand_forces: np.ndarray) -> tuple[np.ndarray, bool]:
        """Wrench distribution QP (eqs. 4-6): only the configuration-dependent blocks of the
        constraint matrix are written; relaxes eq. 5 to a heavy penalty when infeasible (or when
        DAQP's active set cycles on it: the 60 N table push of ``generate all --full``).
        """
        qp = self._qp
        target = qp.upper[:6]
        np.subtract(F_c, self._gravity_wrench, out=target)
        if len(hand_forces):
            target[:3] += hand_forces.sum(axis=0)
            target[3:] += moment_sum(hand_pos - s.com, hand_forces)
        self._A_flat[self._arm_entries] = (s.centres - s.com) @ self._arm_signs
        # eq. 6 in world axes: (rows_local blockdiag(R_kᵀ, R_kᵀ))ᵀ = R_k rows_localᵀ
        np.matmul(s.placements[:, None, :3, :3], self._rows_local_T, out=self._A_feet_T)
        try:
            return qp.solve(), True
        except (InfeasibleQP, QPNotSolved):
            relaxed, A_eq, w = self._relaxed, qp.A[:6], RELAXED_WEIGHT
            relaxed.A[...] = qp.A[6:]
            x = relaxed.solve(H=self._Q + w * A_eq.T @ A_eq,
                              f=-self._Q @ self._F_def - w * A_eq.T @ target)
            return x, False


def _skew_pattern() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The non-zero entries of a cross-product matrix [d]x: their rows and columns (6,),
    row-major, and the (3, 6) matrix S with ``d @ S`` = their values.
    """
    probe = skew(np.array([1.0, 2.0, 3.0]))  # ±(k + 1) where [d]x holds ±d_k
    rows, cols = np.nonzero(probe)
    entries = probe[rows, cols]
    signs = np.zeros((3, 6))
    signs[np.abs(entries).astype(int) - 1, np.arange(6)] = np.sign(entries)
    return rows, cols, signs
