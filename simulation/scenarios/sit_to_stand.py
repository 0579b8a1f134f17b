"""Sit-to-stand from an instrumented chair (Aller et al. 2022, papers/aller-2022-...).

Setting (paper §2.2, Fig. 3): the sitting contact p_s on the thigh rests on a horizontal cylinder
at height d(p_s, p_g) (``chair_height_pct`` % of the knee height); the ankle is d(p_g, p_a)
(``foot_position_pct`` % of the knee height) in front of it. Protocols: P1 lowers the chair from
120 % in 5 % steps (ankle 25 %), P2 moves the ankles from 25 % in 5 % steps (chair 120 %); three
repetitions per level; the score is the last level where every repetition succeeds.

Motion (paper §3: a two-phase OCP; here a parametric trajectory with the same phases, timed by
Table 1 per level, tracked by joint PD + contact-consistent gravity compensation under the URDF
torque limits, ``simulation.controllers.joint_pd``):

- seated posture: feet flat at the origin, thigh point ``THIGH_CONTACT`` on the cylinder, trunk
  as at the start of the real REEM-C trials (solved by least squares on Pinocchio kinematics);
- phase 1 (T1, on the chair): lean forward with the hips (torso and arms as in the real trials,
  ``LEAN``) until the
  static CoM is ``COM_SEAT_OFF`` (m) from the ankle, the lower CoP bound of the paper's OCP
  (−1.5 cm); supports for the gravity compensation: feet + thighs;
- phase 2 (T2, off the chair): knees, ankles, torso and arms follow minimum-jerk profiles to the
  real trials' final standing posture while the hip angle is solved at each knot so that the static
  CoM moves from ``COM_SEAT_OFF`` to its standing position (quasi-static balance); supports: feet.

Nothing in the plan checks torques: at low chairs / far ankles the hip pitch (55.7 N m) saturates
and the trunk folds forward, the CoP runs to the toes and the robot falls — the failure is the
simulator's. Success: after T1 + T2 + ``HOLD`` s the base is within 5 cm of its standing height,
its orientation within 0.25 rad of the standing one, both feet carry ≥ 10 % of the weight, the
chair nothing, and nothing but the soles touched the floor.
"""

from __future__ import annotations

import argparse
import shutil
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Callable

import numpy as np
import pinocchio as pin
import yaml
from scipy.interpolate import CubicSpline
from scipy.optimize import brentq, least_squares
from scipy.spatial import ConvexHull
from tqdm import tqdm

from pi_algorithms.bundled import SAMPLES, bundled_path
from pi_algorithms.model import SIDE_NAMES, SIDES
from simulation.controllers.joint_pd import JointPD, Support
from simulation.dataset_writer import RunRecorder, copy_robot_files
from simulation.failures import report_failure
from simulation.parallel import Runner, add_run_arguments
from simulation.scenarios.push_recovery import control_steps
from simulation.scene import Chair, Scene, SceneOptions

HELP = "sit-to-stand from a chair of decreasing height (P1) or increasing foot distance (P2)"
DEFAULT_ROBOT = bundled_path(SAMPLES, "reemc_sts", "robot.yaml")

#: Table 1 of the paper: (protocol, level %) -> (T1, T2) s; levels beyond use the last row. The
#: rows P1 115, 110 and 105 % are printed with T1 and T2 swapped (T1 > T2 only there; the real 115 %
#: trial 477_104 rises in T2 = 1.29 s, docs/protocols.md §7): used here in the corrected order
TABLE1 = {
    "P1": {120: (0.35, 1.19), 115: (0.39, 1.20), 110: (0.41, 1.22), 105: (0.95, 1.28),
           100: (0.90, 1.31)},
    "P2": {25: (0.35, 1.19), 30: (0.41, 1.25), 35: (0.52, 1.26), 40: (0.40, 1.47)},
}
FIRST_LEVEL = {"P1": 120, "P2": 25}
STEP_PCT = {"P1": -5, "P2": 5}
BASE_CHAIR_PCT, BASE_FOOT_PCT = 120, 25

#: REEM-C sagittal joints ({s} = left/right) and postures of the real trials (sample_data 477_104)
HIP, KNEE, ANKLE = "leg_{s}_3_joint", "leg_{s}_4_joint", "leg_{s}_5_joint"
THIGH_LINK = "leg_{s}_3_link"
SEATED_UPPER = {"torso_2_joint": 0.1, "arm_{s}_1_joint": 0.23, "arm_{s}_2_joint": 0.13,
                "arm_{s}_4_joint": 1.0}
SEATED_BASE_PITCH = 0.131
STANDING = {"torso_2_joint": 0.0, "arm_{s}_1_joint": 0.05, "arm_{s}_2_joint": 0.13,
            "arm_{s}_4_joint": 0.88, HIP: -0.32, KNEE: 0.66, ANKLE: -0.32}
#: lean direction per unit of lean (rad), as in the real trials: hips flex while the torso
#: straightens against the pelvis and the arms swing back (477_104: torso_2 0.1 -> 0.0, arm_1 0.23
#: -> -0.28, arm_4 1.0 -> 0.88 rad), which keeps the torso pitch torque (REEM-C limit 44.64 N m) at
#: the seated 29 N m instead of 38-45 N m for a torso pitching forward with the arms reaching
#: forward
LEAN = {HIP: -1.0, "torso_2_joint": -0.4, "arm_{s}_1_joint": -1.0, "arm_{s}_4_joint": -0.4}
#: sitting contact in the thigh link frame (m): 0.11 m from the hip along the thigh, 0.09 m
#: behind its axis (thigh capsule 0.06 + chair radius 0.03); fits both real trials' seated poses
THIGH_CONTACT = np.array([0.11, 0.09, 0.0])
COM_SEAT_OFF = -0.015
#: the seated joint reference puts the sitting contact this far (m) below the real cylinder, so
#: that the stiff position-controlled legs press the thighs onto the chair (seated REEM-C trials:
#: the chair carries ~70 % of the weight) instead of standing on the feet alone
SEAT_PRELOAD = 0.004
#: seated time recorded before the motion starts, standing time recorded after it (s); before the
#: recording the robot settles on chair and floor for CONTACT_SETTLE s (Scene.settle)
SETTLE, HOLD = 0.5, 1.0
CONTACT_SETTLE = 0.3
#: joint PD gains (N m/rad, N m s/rad) of joints whose effort limit is at least GAIN_EFFORT (N m);
#: weaker joints (arms beyond the shoulder, wrists, head) get gains scaled by limit / GAIN_EFFORT
KP, KD = 1500.0, 30.0
GAIN_EFFORT = 40.0


@dataclass(frozen=True)
class Level:
    """One ladder level: percentages of the knee height and the metric values (m, s)."""

    protocol: str
    chair_height_pct: int
    foot_position_pct: int
    chair_height: float
    ankle_distance: float
    t1: float
    t2: float

    @property
    def pct(self) -> int:
        """The ladder level in percent: chair height (P1) or foot position (P2)."""
        return self.chair_height_pct if self.protocol == "P1" else self.foot_position_pct


def ladder(protocol: str, knee_height: float, n_levels: int) -> list[Level]:
    """The first ``n_levels`` levels of P1 or P2 (timing from Table 1, last row beyond it)."""
    table = TABLE1[protocol]
    levels = []
    for k in range(n_levels):
        pct = FIRST_LEVEL[protocol] + k * STEP_PCT[protocol]
        chair = pct if protocol == "P1" else BASE_CHAIR_PCT
        foot = pct if protocol == "P2" else BASE_FOOT_PCT
        t1, t2 = table[pct] if pct in table else list(table.values())[-1]
        levels.append(Level(protocol, chair, foot, chair / 100 * knee_height,
                            foot / 100 * knee_height, t1, t2))
    return levels


def _min_jerk(u: np.ndarray | float):
    """Minimum-jerk blend s(u) = 10u³ − 15u⁴ + 6u⁵ and ds/du, u in [0, 1]."""
    u = np.clip(u, 0.0, 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4


class SitToStandPlan:
    """Joint references of one trial (see module docstring); times from the motion start (s)."""

    def __init__(self, scene: Scene, chair_height: float, ankle_distance: float,
                 t1: float, t2: float, com_seat_off: float = COM_SEAT_OFF, knots: int = 41,
                 seat_preload: float = SEAT_PRELOAD):
        self.scene, self.t1, self.t2 = scene, t1, t2
        self.model = scene.pin_model
        self.data = self.model.createData()
        self.index = {n: 7 + i for i, n in enumerate(scene.joint_names)}
        self.sole = scene.robot.wrench_frames["l"]
        self.thigh = self.model.getFrameId(THIGH_LINK.format(s="left"))
        radius = scene.chair.radius if scene.chair else 0.0
        self.q_init = self._seated(-ankle_distance, chair_height - radius)
        self.q_seated_ref = self._seated(-ankle_distance, chair_height - radius - seat_preload)
        self.q_lean = self._lean(com_seat_off)
        self.q_stand = self._standing()
        self._rise = self._rise_spline(com_seat_off, knots)

    # -- postures (Pinocchio q) ---------------------------------------------------------------
    def _set(self, q: np.ndarray, values: dict) -> np.ndarray:
        q = q.copy()
        for pattern, value in values.items():
            for side in SIDE_NAMES.values():
                q[self.index[pattern.format(s=side)]] = value
        return q

    def _get(self, q: np.ndarray, pattern: str) -> float:
        return float(q[self.index[pattern.format(s="left")]])

    def _place(self, q: np.ndarray, frame: int, placement: pin.SE3) -> np.ndarray:
        """Q with the base moved so that ``frame`` is at ``placement`` (world)."""
        q = q.copy()
        q[:7] = [0, 0, 0, 0, 0, 0, 1]
        pin.framesForwardKinematics(self.model, self.data, q)
        base = placement * self.data.oMf[frame].inverse()
        q[:3], q[3:7] = base.translation, pin.Quaternion(base.rotation).coeffs()
        return q

    def _com(self, q: np.ndarray) -> np.ndarray:
        return pin.centerOfMass(self.model, self.data, q)

    def _seated(self, chair_x: float, chair_z: float) -> np.ndarray:
        """Feet flat at x = 0, thigh contact point on the cylinder axis (x, z), base pitch fixed."""
        upper = self._set(pin.neutral(self.model), SEATED_UPPER)
        upper[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0, SEATED_BASE_PITCH, 0)).coeffs()

        def pose(x):
            q = self._set(upper, {HIP: x[2], KNEE: x[3], ANKLE: x[4]})
            q[0], q[2] = x[0], x[1]
            return q

        def residual(x):
            pin.framesForwardKinematics(self.model, self.data, pose(x))
            sole, contact = self.data.oMf[self.sole], self.data.oMf[self.thigh].act(THIGH_CONTACT)
            return [sole.translation[0], sole.translation[2], sole.rotation[2, 0],
                    contact[0] - chair_x, contact[2] - chair_z]

        sol = least_squares(residual, [-0.1, 0.73, -1.0, 1.2, -0.3])
        if sol.cost > 1e-12:
            raise ValueError(f"no seated posture for chair ({chair_x:.3f}, {chair_z:.3f}) m")
        return pose(sol.x)

    def _lean(self, com_x: float) -> np.ndarray:
        """Lean along ``LEAN`` with the thighs fixed on the chair until the CoM x is ``com_x``."""
        pin.framesForwardKinematics(self.model, self.data, self.q_init)
        thigh = self.data.oMf[self.thigh].copy()

        def pose(amount):
            values = {k: self._get(self.q_init, k) + amount * v for k, v in LEAN.items()}
            return self._place(self._set(self.q_init, values), self.thigh, thigh)

        excess = lambda amount: self._com(pose(amount))[0] - com_x  # noqa: E731
        amount = brentq(excess, 0.0, 1.2) if excess(0.0) < 0 < excess(1.2) else 0.0
        return pose(amount)

    def _standing(self) -> np.ndarray:
        q = self._set(self.q_init, STANDING)
        return self._place(q, self.sole, pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.0])))

    def _on_feet(self, q: np.ndarray) -> np.ndarray:
        return self._place(q, self.sole, pin.SE3.Identity())

    def _rise_spline(self, com_seat_off: float, knots: int) -> CubicSpline:
        """Knots of phase 2: min-jerk joints, hip solved for the static CoM path."""
        com_stand = self._com(self.q_stand)[0]
        hip_lo, hip_hi = -2.4, 0.3
        u = np.linspace(0.0, 1.0, knots)
        rows = []
        for w in _min_jerk(u)[0]:
            q = self.q_lean.copy()
            q[7:] = (1 - w) * self.q_lean[7:] + w * self.q_stand[7:]
            target = (1 - w) * com_seat_off + w * com_stand
            excess = lambda hip: self._com(self._on_feet(self._set(q, {HIP: hip})))[0] - target  # noqa: E731,B023
            if excess(hip_lo) * excess(hip_hi) < 0:
                q = self._set(q, {HIP: brentq(excess, hip_lo, hip_hi)})
            rows.append(q[7:])
        return CubicSpline(u, np.array(rows), bc_type="clamped")

    # -- references -----------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Length of the reference motion T1 + T2, s."""
        return self.t1 + self.t2

    def reference(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Joint position (rad) and velocity (rad/s) references at ``t`` s from the motion start
        (t < 0: seated; t > T1 + T2: standing); ``t`` scalar or (N,) -> (30,) or (N, 30).
        """
        t = np.asarray(t, dtype=float)
        sit, lean = self.q_seated_ref[7:], self.q_lean[7:]
        w, dw = _min_jerk(t / self.t1)
        q1 = sit + w[..., None] * (lean - sit)
        qd1 = ((dw / self.t1) * (t >= 0))[..., None] * (lean - sit)
        u = np.clip((t - self.t1) / self.t2, 0.0, 1.0)
        q2 = self._rise(u)
        qd2 = self._rise(u, 1) / self.t2 * (u < 1.0)[..., None]
        first = (t < self.t1)[..., None]
        return np.where(first, q1, q2), np.where(first, qd1, qd2)


@dataclass
class TrialResult:
    """Outcome of one trial (written to condition.yaml) and its recorder."""

    condition: dict
    recorder: RunRecorder = field(repr=False)


def _perturbed(rng: np.random.Generator) -> dict:
    """Small seeded perturbations: chair ±2 mm, timing ±3 %, gains ±5 %, posture 0.01 rad."""
    return {"chair_dz": rng.uniform(-0.002, 0.002), "chair_dx": rng.uniform(-0.002, 0.002),
            "time_scale": rng.uniform(0.97, 1.03), "gain_scale": rng.uniform(0.95, 1.05),
            "posture_noise": 0.01}


def simulate_trial(level: Level, repetition: int, seed: int, robot_yaml: Path = DEFAULT_ROBOT,
                   rate_hz: float = 100.0, timestep: float = 0.002) -> TrialResult:
    """Simulate one sit-to-stand trial; returns its condition (outcome) and recorded frames."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, int(level.protocol[1]),
                                                        level.pct, repetition]))
    pert = _perturbed(rng)
    chair_height = level.chair_height + pert["chair_dz"]
    ankle_distance = level.ankle_distance + pert["chair_dx"]
    scene = Scene(robot_yaml, chair=Chair(chair_height, -ankle_distance),
                  options=SceneOptions(timestep=timestep))
    plan = SitToStandPlan(scene, chair_height, ankle_distance,
                          level.t1 * pert["time_scale"], level.t2 * pert["time_scale"])
    q0 = plan.q_init.copy()
    q0[7:] += rng.normal(0.0, pert["posture_noise"], len(q0) - 7) * _upper_body_mask(scene)
    scene.set_state(q0)
    model = scene.pin_model
    feet = tuple(Support(scene.robot.wrench_frames[s]) for s in SIDES)
    thighs = tuple(Support(model.getFrameId(THIGH_LINK.format(s=side)), False,
                           tuple(THIGH_CONTACT)) for side in SIDE_NAMES.values())
    gains = pert["gain_scale"] * np.minimum(1.0, scene.effort_limit / GAIN_EFFORT)
    controller = JointPD(scene, kp=KP * gains, kd=KD * gains, supports=feet + thighs)
    scene.robot_yaml_extra = chair_contact_section(scene)
    recorder = RunRecorder(scene)
    every = max(1, round(1.0 / (rate_hz * timestep)))  # physics steps per recorded frame
    period = control_steps(scene, controller)  # physics steps per control update
    n_steps = round((SETTLE + plan.duration + HOLD) / timestep)
    updates = np.arange(0, n_steps, period)  # physics step of each control update
    targets = controller.servo_targets(*plan.reference(updates * timestep - SETTLE))
    monitor = _Monitor(scene, plan, len(updates),
                       first_motion_update=int(np.searchsorted(updates * timestep, SETTLE - 1e-9)))
    scene.settle(partial(controller.apply, targets[0]), CONTACT_SETTLE, period)
    step = 0
    while step < n_steps:  # one iteration per control update or recorded frame
        t = step * timestep - SETTLE
        record = step % every == 0
        if step % period == 0:
            if t >= plan.t1:
                controller.supports = feet
            update = step // period
            scene.control_step(partial(controller.apply, targets[update]), remember=record)
            monitor.taus[update] = scene.data.actuator_force[:len(scene.joint_names)]
            monitor.updates_done = update + 1
        else:
            scene.step(remember=record)
        if record:
            frame = scene.frame()
            monitor.update(t, frame)
            recorder.record(frame, phase=_phase(t, plan), saturated=monitor.saturated(frame.tau))
            if monitor.fallen and t > monitor.fall_time + 0.3:
                break
        following = min((step // period + 1) * period, (step // every + 1) * every, n_steps)
        if following - step > 1:
            scene.step(following - step - 1, remember=False)
        step = following
    condition = {"protocol": level.protocol, "chair_height_pct": level.chair_height_pct,
                 "foot_position_pct": level.foot_position_pct, "repetition": repetition,
                 "chair_height": round(chair_height, 5), "ankle_distance": round(ankle_distance, 5),
                 "knee_height": scene.config.knee_height, "seed": seed,
                 "t1_planned": round(plan.t1, 4), "t2_planned": round(plan.t2, 4),
                 "motion_start_time": SETTLE, "chair_start_time": 0.0,
                 **monitor.outcome(SETTLE, recorder.arrays())}
    return TrialResult(condition=condition, recorder=recorder)


def chair_contact_section(scene: Scene) -> str:
    """robot.yaml ``chair_contact`` (YAML text) of the simulated seat: the point of each thigh
    capsule that faces the chair cylinder in the seated posture, ``THIGH_CONTACT`` moved from
    the cylinder axis onto the capsule surface (thigh link frame, m).
    """
    point = THIGH_CONTACT * [1.0, scene.options.thigh_radius / THIGH_CONTACT[1], 1.0]
    frames = ", ".join(THIGH_LINK.format(s=side) for side in SIDE_NAMES.values())
    return (
        "\n# Seat contact of the simulated chair (simulation/scenarios/sit_to_stand.py): the "
        "thigh\n"
        "# capsules' point facing the cylinder when seated, thigh link frame (m).\n"
        f"chair_contact: {{frames: [{frames}], point: [{', '.join(f'{x:g}' for x in point)}]}}\n"
    )


def _upper_body_mask(scene: Scene) -> np.ndarray:
    """1 for torso/arm/head joints (perturbed initial posture), 0 for the legs."""
    return np.array([0.0 if n.startswith("leg_") else 1.0 for n in scene.joint_names])


def _phase(t: float, plan: SitToStandPlan) -> int:
    """0 seated, 1 lean (T1), 2 rise (T2), 3 hold."""
    return 0 if t < 0 else 1 if t < plan.t1 else 2 if t < plan.duration else 3


class _Monitor:
    """Seat-off, falls, torque saturation and CoP margin during one trial."""

    def __init__(self, scene: Scene, plan: SitToStandPlan, n_updates: int,
                 first_motion_update: int):
        self.scene, self.plan = scene, plan
        #: (n_updates, n) joint torques the actuators applied at the step of each control update
        #: (N m), filled by the loop up to ``updates_done``; the motion starts at update
        #: ``first_motion_update``
        self.taus = np.zeros((n_updates, len(scene.joint_names)))
        self.updates_done = 0
        self.first_motion_update = first_motion_update
        self.weight = scene.robot_mass * float(np.linalg.norm(scene.config.gravity))
        self.seat_off_time = None
        self.fall_time = None
        self.fallen = False
        self.min_cop_margin = np.inf
        self.last = None
        tables = scene.pair_tables  # robot geoms other than the soles on the floor
        self._off_sole = (tables.sums[:, 2] > 0) & (tables.sums[:, :2].sum(axis=1) == 0)
        self._soles = [scene.config.sole_shape_l, scene.config.sole_shape_r]
        self.stand_z = plan.q_stand[2]
        self.stand_rot = pin.Quaternion(plan.q_stand[3:7]).matrix()

    def saturated(self, tau: np.ndarray) -> int:
        """Number of joints whose torque ``tau`` (N m) is at their limit."""
        return int((np.abs(tau) >= (1.0 - 1e-9) * self.scene.effort_limit).sum())

    def torque_usage(self) -> tuple[np.ndarray, np.ndarray, int]:
        """From the motion start to the last control update: per joint max |τ|/τ_max, number of
        updates at the limit, and the number of updates (vectorised over the stored torques).
        """
        ratio = (np.abs(self.taus[self.first_motion_update:self.updates_done])
                 / self.scene.effort_limit)
        return ratio.max(axis=0, initial=0.0), (ratio >= 1.0 - 1e-9).sum(axis=0), len(ratio)

    def update(self, t: float, frame) -> None:
        """At each output frame (``t``: s from the motion start): falls."""
        if not self.fallen and self._is_fallen(frame):
            self.fallen, self.fall_time = True, t
        self.last = frame

    def contact_events(self, t: np.ndarray, arrays: dict[str, np.ndarray]) -> None:
        """From the recorded frames (``t`` (N,): s from the motion start; ``arrays``:
        ``RunRecorder.arrays``): seat-off, the first frame after the motion start with the chair
        force below 1 % of the weight, and the smallest CoP margin from seat-off to the fall (or
        the end), vectorised over the frames.
        """
        off = np.flatnonzero((t >= 0) & (arrays["chair_force"][:, 2] < 0.01 * self.weight))
        if not len(off):
            return
        self.seat_off_time = float(t[off[0]])
        cop = arrays["cop"]
        margin = (t >= t[off[0]]) & np.isfinite(cop).all(axis=1)
        if self.fallen:
            margin &= t <= self.fall_time
        if margin.any():
            normals, offsets = self._support_polygon(arrays["q"][np.argmax(margin)])
            self.min_cop_margin = float(np.min(offsets - cop[margin] @ normals.T))

    def _support_polygon(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Outward unit edge normals (k, 2) and offsets (k,) of the convex hull (world xy) of both
        soles at configuration ``q`` (Pinocchio; the first frame of the CoP margin, at seat-off:
        the feet stay put while they carry the robot): a point p is inside where
        ``offsets - normals @ p`` >= 0.
        """
        robot, data = self.scene.robot, self.plan.data
        pin.framesForwardKinematics(robot.model, data, q)
        points = []
        for side, sole in zip(SIDES, self._soles, strict=True):
            foot = data.oMf[robot.foot_frames[side]]
            points.append(foot.translation + np.asarray(sole) @ foot.rotation.T)
        xy = np.vstack(points)[:, :2]
        # counter-clockwise: outward normal of (dx, dy) is (dy, -dx)
        hull = xy[ConvexHull(xy).vertices]
        edges = np.roll(hull, -1, axis=0) - hull
        normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        return normals, np.einsum("ij,ij->i", hull, normals)

    def _is_fallen(self, frame) -> bool:
        """Base below 45 % of its standing height, or a robot geom other than a sole on the
        floor (its raw contacts' geom pairs).
        """
        return frame.qpos[2] < 0.45 * self.stand_z or bool(self._off_sole[frame.raw.pair].any())

    def outcome(self, clock_offset: float, arrays: dict[str, np.ndarray]) -> dict:
        """The outcome keys of condition.yaml from the recorded frames (``arrays``:
        ``RunRecorder.arrays``); times on the data clock (motion start at ``clock_offset`` s).
        """
        self.contact_events(arrays["time"] - clock_offset, arrays)
        s, frame = self.scene, self.last
        rot = pin.Quaternion(np.asarray(frame.qpos[[4, 5, 6, 3]])).matrix()
        tilt = float(np.arccos(np.clip((np.trace(self.stand_rot.T @ rot) - 1) / 2, -1, 1)))
        feet_loaded = bool((arrays["foot_wrench"][-1, :, 2] > 0.1 * self.weight).all())
        height_ok = abs(frame.qpos[2] - self.stand_z) < 0.05
        seated = arrays["chair_force"][-1, 2] > 0.01 * self.weight
        success = bool(not self.fallen and height_ok and tilt < 0.25 and feet_loaded
                       and not seated)
        if success:
            reason = "standing"
        elif self.fallen or not height_ok and not seated:
            reason = "fell " + ("forward" if frame.com[0] > 0 else "backward")
        elif seated:
            reason = "stayed on the chair"
        else:
            reason = "not standing upright"
        names = s.joint_names
        group = {"hip": HIP, "knee": KNEE, "ankle": ANKLE}
        idx = {g: [names.index(p.format(s=side)) for side in SIDE_NAMES.values()]
               for g, p in group.items()}
        ratio_max, saturation_steps, steps = self.torque_usage()
        steps = max(steps, 1)
        return {
            "success": success,
            "outcome": reason,
            "seat_off_time": (None if self.seat_off_time is None
                              else round(self.seat_off_time + clock_offset, 4)),
            "fall_time": (None if self.fall_time is None
                          else round(self.fall_time + clock_offset, 4)),
            "max_torque_ratio": {g: round(float(ratio_max[i].max()), 4) for g, i in idx.items()},
            "saturation_fraction": {g: round(float(saturation_steps[i].max() / steps), 4)
                                    for g, i in idx.items()},
            "min_cop_margin": (None if not np.isfinite(self.min_cop_margin)
                               else round(self.min_cop_margin, 4)),
            "final_base_height": round(float(frame.qpos[2]), 4),
            "final_tilt": round(tilt, 4),
        }


# -- experiment and CLI -----------------------------------------------------------------------
#: condition.yaml keys copied into each run's entry of summary.yaml
SUMMARY_KEYS = ("success", "outcome", "seat_off_time", "max_torque_ratio", "min_cop_margin")


def run_trial(level: Level, repetition: int, seed: int, robot_yaml: Path, rate_hz: float,
              timestep: float, run_dir: Path) -> dict:
    """Simulate one trial and write its run folder (robot files not included); returns its
    entry of summary.yaml. A task of :class:`simulation.parallel.Runner`.
    """
    result = simulate_trial(level, repetition, seed, robot_yaml, rate_hz, timestep)
    result.recorder.write(run_dir, result.condition, copy_robot=False)
    return {"run": run_dir.name, **{key: result.condition[key] for key in SUMMARY_KEYS}}


def run_protocol(protocol: str, out_dir: Path, seed: int = 0, repetitions: int = 3,
                 max_levels: int = 8, rate_hz: float = 100.0, robot_yaml: Path = DEFAULT_ROBOT,
                 stop_at_failure: bool = True, progress: bool = True, timestep: float = 0.002,
                 jobs: int = 1) -> dict:
    """Run a ladder into the experiment folder ``out_dir`` (robot files + one folder per run +
    ``summary.yaml``) on ``jobs`` worker processes; returns the summary (levels, outcomes,
    score).
    """
    with Runner(jobs) as runner:
        return start_protocol(runner, protocol, out_dir, seed, repetitions, max_levels, rate_hz,
                              robot_yaml, stop_at_failure, progress, timestep)()


def start_protocol(runner: Runner, protocol: str, out_dir: Path, seed: int = 0,
                   repetitions: int = 3, max_levels: int = 8, rate_hz: float = 100.0,
                   robot_yaml: Path = DEFAULT_ROBOT, stop_at_failure: bool = True,
                   progress: bool = True, timestep: float = 0.002) -> Callable[[], dict]:
    """Submit the ladder's trials to ``runner`` (see :func:`run_protocol`); returns the function
    that collects them, level by level, and writes ``summary.yaml``.

    With a pool, trials of levels beyond the first failed one may have run ahead: with
    ``stop_at_failure`` their run folders are removed, so the folder holds what a serial run
    writes.
    """
    out_dir = Path(out_dir)
    knee = Scene(robot_yaml).config.knee_height
    if knee is None:
        raise ValueError(f"{robot_yaml}: knee_height is required for the sit-to-stand ladders")
    levels = ladder(protocol, knee, max_levels)
    first = levels[0]  # the robot files as simulated: chair contact and friction of the seat
    scene = Scene(robot_yaml, chair=Chair(first.chair_height, -first.ankle_distance))
    scene.robot_yaml_extra = chair_contact_section(scene)
    copy_robot_files(scene, out_dir)
    names = [[f"{protocol}_{level.pct:03d}_rep{rep}" for rep in range(1, repetitions + 1)]
             for level in levels]
    results = runner.map(
        run_trial,
        [
            (level, rep, seed, robot_yaml, rate_hz, timestep, out_dir / name)
            for level, row in zip(levels, names, strict=True)
            for rep, name in enumerate(row, start=1)
        ],
    )

    def finish() -> dict:
        summary = {"protocol": protocol, "seed": seed, "repetitions": repetitions, "levels": []}
        with tqdm(total=len(levels) * repetitions, desc=f"sit-to-stand {protocol}",
                  disable=not progress) as bar:
            for level, row in zip(levels, names, strict=True):
                runs = [next(results) for _ in row]
                bar.update(len(runs))
                ok = all(r["success"] for r in runs)
                for entry in runs:
                    if not entry["success"]:
                        report_failure(f"sit-to-stand {protocol} level {level.pct} %",
                                       out_dir / entry["run"])
                summary["levels"].append({"level_pct": level.pct,
                                          "chair_height_pct": level.chair_height_pct,
                                          "foot_position_pct": level.foot_position_pct,
                                          "success": ok, "runs": runs})
                if stop_at_failure and not ok:
                    bar.set_postfix_str(f"stopped at the first failed level ({level.pct} %)")
                    break
        results.close()
        for row in names[len(summary["levels"]):]:  # trials run ahead of the stop
            for name in row:
                shutil.rmtree(out_dir / name, ignore_errors=True)
        passed = [lv["level_pct"] for lv in summary["levels"] if lv["success"]]
        first_fail = next((i for i, lv in enumerate(summary["levels"]) if not lv["success"]), None)
        reached = summary["levels"][:first_fail] if first_fail is not None else summary["levels"]
        summary["score"] = reached[-1]["level_pct"] if reached else None
        summary["levels_passed"] = passed
        (out_dir / "summary.yaml").write_text(yaml.safe_dump(summary, sort_keys=False))
        return summary

    return finish


def plot_ladder(experiment: Path, png: Path) -> Path:
    """Figure of one ladder from its experiment folder: hip pitch torque usage |τ|/τ_max and the
    simulator's CoP (x, world) against the soles' heel/toe lines, time from the motion start, one
    line per run (dashed: failed, with the PI core's model ZMP dotted), dots at seat-off.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from pi_algorithms.ingest import read_run
    from pi_algorithms.model import RobotModel
    from pi_algorithms.pipeline import compute_run

    experiment = Path(experiment)
    summary = yaml.safe_load((experiment / "summary.yaml").read_text())
    robot = RobotModel.from_config(experiment / "robot.yaml")
    hips = [robot.joint_names.index(HIP.format(s=side)) for side in SIDE_NAMES.values()]
    fig, (ax_tau, ax_cop) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(summary["levels"])))
    data = robot.model.createData()
    for level, color in zip(summary["levels"], colors, strict=True):
        for repetition, entry in enumerate(level["runs"]):
            first = repetition == 0  # one legend entry per level
            run_dir = experiment / entry["run"]
            run = read_run(run_dir, robot)
            truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
            t = run.time - run.condition["motion_start_time"]
            style = "-" if entry["success"] else "--"
            outcome = "" if entry["success"] else f" ({entry['outcome']})"
            label = f"{level['level_pct']} %{outcome}" if first else None
            usage = np.abs(run.tau[:, hips]).max(axis=1) / robot.effort_limit[hips[0]]
            ax_tau.plot(t, usage, style, color=color, label=label)
            ax_cop.plot(t, truth.cop_x, style, color=color)
            seat_off = (None if entry["seat_off_time"] is None
                        else entry["seat_off_time"] - run.condition["motion_start_time"])
            if not entry["success"] and seat_off is not None:
                zmp = compute_run(robot, run).metrics.zmp_x.to_numpy()
                off = t >= seat_off  # before, the chair carries part of the load
                zmp_label = f"{level['level_pct']} %: model ZMP after seat-off"
                ax_cop.plot(t[off], zmp[off], ":", color=color, label=zmp_label if first else None)
            if seat_off is not None:
                k = int(np.searchsorted(t, seat_off))
                ax_tau.plot(t[k], usage[k], "o", color=color)
                ax_cop.plot(t[k], truth.cop_x[k], "o", color=color)
    pin.framesForwardKinematics(robot.model, data, run.q[0])
    foot = data.oMf[robot.foot_frames["l"]]
    sole_x = (foot.translation + robot.sole_polygons["l"] @ foot.rotation.T)[:, 0]
    for x, name in ((sole_x.max(), "toe"), (sole_x.min(), "heel")):
        ax_cop.axhline(x, color="k", lw=0.8)
        ax_cop.text(t[0], x, f" {name}", va="bottom", fontsize=8)
    ax_tau.axhline(1.0, color="r", lw=0.8)
    ax_tau.set_ylabel("hip pitch |τ| / τ_max")
    ax_tau.legend(fontsize=7, ncol=2)
    ax_cop.set_ylabel("contact CoP x (m, world)")
    ax_cop.legend(fontsize=7, loc="lower right")
    ax_cop.set_xlabel("time from motion start (s)")
    ax_cop.set_ylim(sole_x.min() - 0.05, sole_x.max() + 0.05)
    ax_cop.set_xlim(-0.3, None)
    fig.suptitle(f"Simulated REEM-C sit-to-stand {summary['protocol']}: score {summary['score']}")
    fig.tight_layout()
    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``pibench generate sit-to-stand``: protocol ladder, output folder, levels,
    repetitions, robot, jobs.
    """
    parser.add_argument("--protocol", choices=("P1", "P2"), default="P1",
                        help="P1: chair height ladder; P2: ankle distance ladder")
    parser.add_argument("--out", type=Path, required=True, help="experiment folder to write")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repetitions", type=int, default=None,
                        help="repetitions per level (default 3)")
    parser.add_argument("--quick", action="store_true",
                        help="50 Hz output (the small sample data)")
    parser.add_argument("--max-levels", type=int, default=8)
    parser.add_argument("--all-levels", action="store_true",
                        help="continue after the first failed level")
    parser.add_argument("--rate", type=float, default=None,
                        help="output rate in Hz (default 200, --quick: 50)")
    parser.add_argument("--robot", type=Path, default=DEFAULT_ROBOT, help="robot.yaml")
    add_run_arguments(parser)
    plot = parser.add_mutually_exclusive_group()
    plot.add_argument("--plot", type=Path, default=None,
                      help="the ladder figure (hip torque usage, CoP), a PNG (default: OUT.png, "
                           "beside the experiment folder)")
    plot.add_argument("--no-plot", action="store_true", help="draw no figure")


def run(args: argparse.Namespace) -> int:
    """Generate the sit-to-stand experiment of the chosen ladder into ``--out``."""
    with Runner(args.jobs) as runner:
        start(runner, args)()
    return 0


def start(runner: Runner, args: argparse.Namespace) -> Callable[[], None]:
    """Submit the ladder of ``args`` (the options of :func:`add_arguments`) to ``runner``;
    returns the function that collects it, writes ``summary.yaml``, prints the score and draws
    the figure (``--plot``, by default ``OUT.png``; not with ``--no-plot``).
    """
    repetitions = args.repetitions or 3  # every repetition must succeed: a score needs them all
    rate = args.rate or (50.0 if args.quick else 200.0)
    finish = start_protocol(runner, args.protocol, args.out, args.seed, repetitions,
                            args.max_levels, rate, args.robot, stop_at_failure=not args.all_levels,
                            timestep=args.timestep)

    def report() -> None:
        summary = finish()
        print(
            f"{args.protocol} score: {summary['score']} (levels passed: {summary['levels_passed']})"
        )
        if not args.no_plot:
            png = args.plot or args.out.with_name(args.out.name + ".png")
            print(f"figure: {plot_ladder(args.out, png)}")

    return report
