"""Lyapunov stability margin of a compliant (series-elastic) humanoid (Spyrakos-Papastavridis et
al.).

Model (paper eqs. 1-10): link angles q, motor angles theta of the compliant joints' drives, spring
torque ``tau = P (theta - q)``, joint controller ``V_m = K_m1 (q_d - theta) - K_m2 theta_dot -
K_j2 q_dot + u_gc`` (eq. 5). The equilibrium is the robot at rest in the **reference state**
(``reference_frame``): q_d, the joint torques g_d holding it there (measured, so contact forces are
included, ``tau_g = -g_d`` in the paper), ``theta_d = q_d + P^-1 g_d`` (eq. 8). The closed-loop
energy (eq. 10) with ``q~ = q - q_d``, ``theta~ = theta - theta_d`` per drive is

    V_T = 1/2 v^T M(q) v + 1/2 theta_dot^T J theta_dot
          + 1/2 sum_i [P_i (q~_i - theta~_i)^2 + V_TG K_m1,i theta~_i^2]
          + U_g(q) - U_g(q_d) - q~^T g_d                                                   [J]

the paper's ``1/2 q_E^T T_D q_E`` with each drive's own link angle (``S_m q`` of the model: both
legs' drives of one DoF see the same angle in double support); the link kinetic energy is the
whole robot's, free-flyer included. The paper's robot has no other joints; a robot that has
(REEM-C: hip yaw/roll, ankle roll, torso, arms, head, position-controlled) needs their closed-loop
energy too, or V_T is no Lyapunov function (measured: -36 mJ after a 2 N s push on the generated
REEM-C, whose full controller energy stays >= 0): ``rigid_energy`` adds, when robot.yaml gives
``rigid_kp`` and ``joint_armature``, the PD potential and the rotor kinetic energy of the rigid
joints R about the reference (joint torques g_R there)::

    V_R = 1/2 K_p |q~_R|^2 - g_R^T q~_R + 1/2 I_a |q_dot|^2 (every joint)                    [J]

Eq. 36 (``stability.cop_bound``, the one model the generator uses too) bounds the CoP:
``|X_cop - X_cop_d| <= k sqrt(V_T)``; inverted at the front/rear edges of the support polygon it
gives the trigger energies E_F, E_B. **Trigger side** (paper §IV: position and velocity of the CoP
must have equal signs): E_F while the CoP is ahead of X_cop_d and not moving backward, E_B while
behind and not moving forward; when the signs are opposite the CoP is returning towards X_cop_d (a
stabilising motion the energy cannot tell from a destabilising one) and no trigger is selected: the
margin (trigger - V_T) is undefined there. A CoP at rest (velocity 0, e.g. held on the toe edge
while the foot tips) keeps the trigger of its side.

**CoP bound check**: ``|X_cop - X_cop_d| <= k sqrt(V_T + E_0)`` with E_0 the largest |V_T| over the
settled window (the reference is an equilibrium only to within the energy the settled robot still
exchanges, e.g. with a soft floor, and the recorded files' precision), in a frame that meets the
model's premise (``flat_contact``); a frame that does not is outside the bound.

**Premise of eq. 36** (paper §II-A, Fig. 1, and eqs. 11-16): double support with both feet flat and
fixed on the floor: the feet are the model's fixed base, and X_cop = tau_a / F_z (eq. 11) is the
CoP of a foot that can hold an ankle torque, i.e. whose CoP is inside its sole. Per frame and foot
(``flat_contact``): **unloaded** (its F/T CoP undefined: normal force below the loaded threshold;
single support, airborne or fallen), **tipping** (its CoP within ``EDGE_TOLERANCE`` of its contact
polygon's boundary, or its sole tilted more than ``TILT_TOLERANCE`` from the reference: the foot
rotates about a sole edge, the paper's "CoP reaching the support polygon's limits", where balance is
lost), **sliding** (every corner of its sole moved more than ``SLIP_TOLERANCE`` horizontally from
the
reference: no point of the sole stayed put).

**Frames evaluated**: from the reference frame on, outside condition.yaml ``disturbance_windows``
(``[[t_start, t_end], ...]``, s: while an external force injects energy eq. 36 does not apply).

**Reference state** (``settled_window``): condition.yaml ``equilibrium_time`` (s, the frame nearest
to it; its settled window: the ``SETTLED_WINDOW`` s from there), else the detected settled state:
the last window of ``SETTLED_WINDOW`` s ending before the
first disturbance window (without disturbance windows: the first window of the run) in which the
CoM speed stays below ``SETTLED_COM_SPEED`` and every link and motor joint speed below
``SETTLED_JOINT_SPEED``; the reference is that window's frame of least kinetic energy (links +
motors): the state the disturbance starts from, after the settling of the start.

Motor angles are not part of the unified format: ``theta = q + tau / P`` from trq.csv (the
measured joint torque is the spring torque), ``theta_dot`` from its time derivative.
robot.yaml ``compliance:`` section: ``ingest.compliance``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pi_algorithms.ingest.compliance import Compliance
from pi_algorithms.metrics.support import signed_distance_to_hull
from pi_algorithms.stability.cop_bound import SagittalModel, drive_matrix

#: settled: a window of this length (s) ...
SETTLED_WINDOW = 0.2
#: ... in which the CoM speed (m/s) ...
SETTLED_COM_SPEED = 0.01
#: ... and every link and motor joint speed (rad/s) stay below these
SETTLED_JOINT_SPEED = 0.05
#: a foot's CoP this close (m) to its contact polygon's boundary: the foot rotates about that edge
EDGE_TOLERANCE = 0.002
#: a sole tilted by more than this (rad) from its reference orientation (2 mm over a 0.2 m sole)
#: tips
TILT_TOLERANCE = 0.01
#: every corner of a sole more than this (m) from its reference position, horizontally: it slid
SLIP_TOLERANCE = 0.005


def sagittal_model(c: Compliance) -> SagittalModel:
    """The eq. 36 drive model of the ``compliance`` section: S_m from ``dofs``, G the ankle joints'
    DoFs.
    """
    S = drive_matrix(c.dofs, len(c.joints))
    return SagittalModel(drive_matrix=S, stiffness=c.stiffness, motor_gain=c.motor_gain,
                         ankle=(S[c.ankle] > 0).any(axis=0))


def motor_state(
    q: np.ndarray, qd: np.ndarray, tau: np.ndarray, time: np.ndarray, stiffness: np.ndarray
):
    """Motor angles and rates (N, n) from link angles/rates and spring torques: theta = q + tau /
    P.
    """
    theta = q + tau / stiffness
    theta_dot = qd + np.gradient(tau, time, axis=0) / stiffness
    return theta, theta_dot


def closed_loop_energy(
    kinetic_links: np.ndarray,
    theta_dot: np.ndarray,
    q: np.ndarray,
    theta: np.ndarray,
    c: Compliance,
    q_d: np.ndarray,
    g_d: np.ndarray,
    potential: np.ndarray,
    potential_d: float,
) -> np.ndarray:
    """V_T (N,) J of eq. 10 (see the module docstring).

    ``kinetic_links`` (N,) J: 1/2 v^T M v; ``q``/``theta`` (N, n) rad; ``q_d`` (n,) rad; ``g_d``
    (n,) N m: joint torques holding q_d; ``potential`` (N,) J: U_g(q); ``potential_d`` J: U_g(q_d).
    """
    q_e, theta_e = q - q_d, theta - (q_d + g_d / c.stiffness)
    elastic = 0.5 * np.sum(c.stiffness * (q_e - theta_e) ** 2 + c.motor_gain * theta_e**2, axis=1)
    motor_kinetic = 0.5 * np.sum(c.motor_inertia * theta_dot**2, axis=1)
    gravity = potential - potential_d - q_e @ g_d
    return kinetic_links + motor_kinetic + elastic + gravity


def rigid_energy(
    q_rigid: np.ndarray,
    joint_rate: np.ndarray,
    q_rigid_d: np.ndarray,
    g_rigid_d: np.ndarray,
    kp: float,
    armature: float,
) -> np.ndarray:
    """V_R (N,) J of the module docstring: ``q_rigid`` (N, r) rad, the rigid joints' angles and
    ``q_rigid_d``/``g_rigid_d`` (r,) rad, N m at the reference; ``joint_rate`` (N, nj) rad/s every
    joint's rate; ``kp`` N m/rad, ``armature`` kg m^2.
    """
    q_e = q_rigid - q_rigid_d
    return (
        0.5 * kp * np.sum(q_e**2, axis=1)
        - q_e @ g_rigid_d
        + 0.5 * armature * np.sum(joint_rate**2, axis=1)
    )


def in_windows(time: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """Frames (N,) bool whose time (s) lies in one of ``windows`` (K, 2) s (bounds included)."""
    return ((time[:, None] >= windows[:, 0]) & (time[:, None] <= windows[:, 1])).any(axis=1)


def settled_window(
    time: np.ndarray,
    com_speed: np.ndarray,
    joint_speed: np.ndarray,
    kinetic: np.ndarray,
    before: float = np.inf,
) -> tuple[int, int] | None:
    """The detected reference (module docstring): the last window of ``SETTLED_WINDOW`` s ending by
    ``before`` s (the first window when ``before`` is inf) whose every frame has ``com_speed`` (N,)
    m/s and ``joint_speed`` (N,) rad/s (the largest link or motor speed) below the thresholds;
    returns its frame of least ``kinetic`` (N,) J and its last frame; None if there is none.
    """
    quiet = (com_speed < SETTLED_COM_SPEED) & (joint_speed < SETTLED_JOINT_SPEED)
    loud_before = np.concatenate([[0], np.cumsum(~quiet)])
    # 1 us: rounded stamps
    end = np.searchsorted(time, time + SETTLED_WINDOW + 1e-6, side="right") - 1
    complete = time[end] >= time + SETTLED_WINDOW - 1e-6
    ok = complete & (loud_before[end + 1] == loud_before[:-1]) & (time[end] <= before)
    if not ok.any():
        return None
    start = int(np.flatnonzero(ok)[-1 if np.isfinite(before) else 0])
    return start + int(np.argmin(kinetic[start:end[start] + 1])), int(end[start])


def window_end(time: np.ndarray, start: int) -> int:
    """Last frame within ``SETTLED_WINDOW`` s from frame ``start`` (a given reference's settled
    window).
    """
    return int(np.searchsorted(time, time[start] + SETTLED_WINDOW + 1e-6, side="right") - 1)


def selected_trigger(
    x_rel: np.ndarray, x_rate: np.ndarray, e_front: float, e_rear: float
) -> np.ndarray:
    """Trigger energy (N,) J per frame: ``e_front`` where the CoP (``x_rel`` m from X_cop_d) is
    ahead and not moving backward (``x_rate`` m/s), ``e_rear`` where behind and not moving forward,
    NaN otherwise.
    """
    trigger = np.full(len(x_rel), np.nan)
    trigger[(x_rel > 0) & (x_rate >= 0)] = e_front
    trigger[(x_rel < 0) & (x_rate <= 0)] = e_rear
    return trigger


@dataclass(frozen=True)
class FlatContact:
    """Per-frame (N,) bool violations of eq. 36's premise (module docstring), any foot."""

    unloaded: np.ndarray
    tipping: np.ndarray
    sliding: np.ndarray

    @property
    def violated(self) -> np.ndarray:
        """(N,) frames where any foot is unloaded, tipping or sliding."""
        return self.unloaded | self.tipping | self.sliding


def flat_contact(
    corners: dict[str, np.ndarray], cops: dict[str, np.ndarray], reference: int
) -> FlatContact:
    """The premise check of the module docstring: ``corners[side]`` (N, K, 3) m, world: the foot's
    contact polygon (ordered around it); ``cops[side]`` (N, 2) m, world: its F/T CoP (NaN when
    unloaded); ``reference``: the reference frame.
    """
    n = len(next(iter(corners.values())))
    unloaded, tipping, sliding = np.zeros(n, bool), np.zeros(n, bool), np.zeros(n, bool)
    for side, c in corners.items():
        # Newell: the polygon's plane normal
        normal = np.cross(c, np.roll(c, -1, axis=1)).sum(axis=1)
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        tilt = np.arccos(np.clip(normal @ normal[reference], -1.0, 1.0))
        unloaded |= np.isnan(cops[side]).any(axis=1)
        edge = signed_distance_to_hull(cops[side], c[:, :, :2])
        tipping |= (edge < EDGE_TOLERANCE) | (tilt > TILT_TOLERANCE)  # NaN (unloaded): not tipping
        moved = np.linalg.norm(c[:, :, :2] - c[reference, :, :2], axis=2)
        sliding |= moved.min(axis=1) > SLIP_TOLERANCE
    return FlatContact(unloaded=unloaded, tipping=tipping, sliding=sliding)
