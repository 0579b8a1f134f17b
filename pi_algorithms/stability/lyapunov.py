"""Lyapunov stability margin of a compliant (series-elastic) humanoid (Spyrakos-Papastavridis et al.).

Model (paper eqs. 1-10, one drive per compliant joint, S_m = I, n_max = 1): link angles q, motor
angles theta, spring torque ``tau = P (theta - q)``, joint controller
``V_m = K_m1 (q_d - theta) - K_m2 theta_dot - K_j2 q_dot + u_gc``. The equilibrium is the robot at
rest at ``equilibrium_time``: q_d, the joint torques g_d holding it there (measured, so contact
forces are included, ``tau_g = -g_d`` in the paper), ``theta_d = q_d + P^-1 g_d`` (eq. 8). With
``T_D = [[P, -P], [-P, V_TG K_m1 + P]]`` and ``q_E = [q - q_d; theta - theta_d]`` the closed-loop
energy (eq. 10) is

    V_T = 1/2 v^T M(q) v + 1/2 theta_dot^T J theta_dot + 1/2 q_E^T T_D q_E
          + U_g(q) - U_g(q_d) - (q - q_d)^T g_d                                          [J]

(the link kinetic energy is the whole robot's, free-flyer included; rigid joints add no term). Eq. 36 bounds the CoP:
``|X_cop - X_cop_d| <= K sqrt(V_T)``, ``K = sqrt(2 (n_max + 1)) |G P| / (sqrt(delta) m g)``,
``delta = lambda_min(T_D) - alpha > 0``, ``alpha`` a bound of ``|dg/dq|``, ``G`` selecting the
ankle torque (the sum over the ankle joints, so ``|G P| = sqrt(sum P_ankle^2)``). Inverted at the
front/rear BoS edges it gives the trigger energies ``E_F``, ``E_B`` (``E = (dX / K)^2``); the
margin is the trigger energy on the side of the CoP minus V_T.

robot.yaml ``compliance:`` section (lists follow ``joints``; gains at torque level when
``voltage_to_torque`` is omitted, i.e. V_TG = 1)::

    compliance:
      joints: [leg_left_5_joint, leg_right_5_joint, ...]   # compliant joints
      stiffness: [...]        # P, N m/rad
      motor_inertia: [...]    # J (reflected), kg m^2
      kp_motor: [...]         # K_m1 (V_TG K_m1 in N m/rad)
      kd_motor: [...]         # K_m2, optional
      kd_link: [...]          # K_j2, optional
      voltage_to_torque: [...]  # V_TG, optional (1)
      ankle_joints: [leg_left_5_joint, leg_right_5_joint]   # G: joints summed to the ankle torque
      equilibrium_time: 0.0   # s, optional (default: the first frame): the robot at rest there
      alpha: 0.0              # optional bound of |dg/dq| on the compliant joints, N m/rad
                              # (default: spectral norm of Pinocchio's dg/dq at q_d)

Motor angles are not part of the unified format: ``theta = q + tau / P`` from trq.csv (the
measured joint torque is the spring torque), ``theta_dot`` from its time derivative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pi_algorithms.errors import InputError

N_MAX = 1


@dataclass(frozen=True)
class Compliance:
    """Parsed ``compliance:`` section; arrays (n,) in the order of ``joints``."""

    joints: tuple[str, ...]
    stiffness: np.ndarray
    motor_inertia: np.ndarray
    kp_motor: np.ndarray
    voltage_to_torque: np.ndarray
    ankle: np.ndarray  # bool (n,)
    equilibrium_time: float | None
    alpha: float | None

    @property
    def td_matrix(self) -> np.ndarray:
        """T_D (2n, 2n) of eq. 7 (S_m = I), N m/rad."""
        P = np.diag(self.stiffness)
        K = np.diag(self.voltage_to_torque * self.kp_motor)
        return np.block([[P, -P], [-P, K + P]])


def parse_compliance(raw, joint_names: list[str], file=None) -> Compliance:
    """Validate a robot.yaml ``compliance`` mapping; InputError names the key."""
    if not isinstance(raw, dict):
        raise InputError("expected a mapping", file=file, key="compliance")
    joints = raw.get("joints")
    if not isinstance(joints, list) or not joints:
        raise InputError("expected a non-empty list of joint names", file=file, key="compliance.joints")
    for i, name in enumerate(joints):
        if name not in joint_names:
            raise InputError(f"unknown joint '{name}'", file=file, key=f"compliance.joints[{i}]")
    n = len(joints)

    def numbers(key: str, default: float | None = None, positive: bool = False) -> np.ndarray | None:
        value = raw.get(key)
        if value is None:
            return None if default is None else np.full(n, float(default))
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InputError("expected numbers", file=file, key=f"compliance.{key}") from None
        arr = np.broadcast_to(arr, (n,)).copy() if arr.ndim == 0 else arr
        if arr.shape != (n,):
            raise InputError(f"expected {n} numbers (one per joint)", file=file, key=f"compliance.{key}")
        if positive and np.any(arr <= 0):
            raise InputError("values must be > 0", file=file, key=f"compliance.{key}")
        return arr

    for key in ("stiffness", "motor_inertia", "kp_motor"):
        if key not in raw:
            raise InputError("missing required key", file=file, key=f"compliance.{key}")
    ankles = raw.get("ankle_joints")
    if not isinstance(ankles, list) or not ankles or any(a not in joints for a in ankles):
        raise InputError("expected a list of compliant joints", file=file, key="compliance.ankle_joints")
    for key in ("alpha", "equilibrium_time"):
        value = raw.get(key)
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float)) or value < 0):
            raise InputError("expected a number >= 0", file=file, key=f"compliance.{key}")
    return Compliance(
        joints=tuple(joints),
        stiffness=numbers("stiffness", positive=True),
        motor_inertia=numbers("motor_inertia", positive=True),
        kp_motor=numbers("kp_motor", positive=True),
        voltage_to_torque=numbers("voltage_to_torque", default=1.0, positive=True),
        ankle=np.isin(np.asarray(joints), ankles),
        equilibrium_time=None if raw.get("equilibrium_time") is None else float(raw["equilibrium_time"]),
        alpha=None if raw.get("alpha") is None else float(raw["alpha"]),
    )


def motor_state(q: np.ndarray, qd: np.ndarray, tau: np.ndarray, time: np.ndarray, stiffness: np.ndarray):
    """Motor angles and rates (N, n) from link angles/rates and spring torques: theta = q + tau / P."""
    theta = q + tau / stiffness
    theta_dot = qd + np.gradient(tau, time, axis=0) / stiffness
    return theta, theta_dot


def closed_loop_energy(kinetic_links: np.ndarray, theta_dot: np.ndarray, q: np.ndarray, theta: np.ndarray,
                       c: Compliance, q_d: np.ndarray, g_d: np.ndarray, potential: np.ndarray,
                       potential_d: float) -> np.ndarray:
    """V_T (N,) J of eq. 10 (see the module docstring).

    ``kinetic_links`` (N,) J: 1/2 v^T M v; ``q``/``theta`` (N, n) rad; ``q_d`` (n,) rad; ``g_d``
    (n,) N m: joint torques holding q_d; ``potential`` (N,) J: U_g(q); ``potential_d`` J: U_g(q_d).
    """
    theta_d = q_d + g_d / c.stiffness
    q_e = np.hstack([q - q_d, theta - theta_d])
    elastic = 0.5 * np.einsum("ni,ij,nj->n", q_e, c.td_matrix, q_e)
    motor_kinetic = 0.5 * np.sum(c.motor_inertia * theta_dot**2, axis=1)
    gravity = potential - potential_d - (q - q_d) @ g_d
    return kinetic_links + motor_kinetic + elastic + gravity


def cop_bound_coefficient(c: Compliance, alpha: float, mass: float, g: float) -> float:
    """K of eq. 36 (m / sqrt(J)); NaN when delta = lambda_min(T_D) - alpha <= 0 (no guarantee)."""
    delta = float(np.linalg.eigvalsh(c.td_matrix).min()) - alpha
    if delta <= 0:
        return np.nan
    gp = float(np.linalg.norm(c.stiffness[c.ankle]))
    return np.sqrt(2.0 * (N_MAX + 1)) * gp / (np.sqrt(delta) * mass * g)


def trigger_energy(edge_offset: float, k: float) -> float:
    """Energy (J) at which the eq. 36 bound reaches a BoS edge ``edge_offset`` m from X_cop_d."""
    return float((edge_offset / k) ** 2)


def energy_margin(v_t: np.ndarray, x_cop: np.ndarray, x_cop_d: float, e_front: float, e_rear: float) -> np.ndarray:
    """Trigger energy on the side of the CoP (front when x_cop >= x_cop_d) minus V_T, J (N,)."""
    return np.where(x_cop >= x_cop_d, e_front, e_rear) - v_t
