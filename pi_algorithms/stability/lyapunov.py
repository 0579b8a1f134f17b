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

robot.yaml ``compliance:`` section: ``ingest.compliance`` (parsed into ``Compliance`` when
robot.yaml is loaded).

Motor angles are not part of the unified format: ``theta = q + tau / P`` from trq.csv (the
measured joint torque is the spring torque), ``theta_dot`` from its time derivative.
"""

from __future__ import annotations

import numpy as np

from pi_algorithms.ingest.compliance import Compliance

N_MAX = 1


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
