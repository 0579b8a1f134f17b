"""Series-elastic joints and the gravity-compensation controller with motor and link feedback.

Paper: E. Spyrakos-Papastavridis, N. Perrin, N. G. Tsagarakis, J. S. Dai, D. G. Caldwell, "Lyapunov
stability margins for humanoid robot balancing" (``papers/lyapunov-...``), on COMAN.

Model (eqs. 1-2, one drive per joint here, n_i = 1): the sagittal leg joints (hip pitch, knee,
ankle pitch of both legs, :data:`ELASTIC_JOINTS`) get a motor DoF θ: a rotor body on the world
with a hinge of inertia J (``armature``) and damping D, coupled to the link joint q by a fixed
tendon ``q − θ`` of stiffness P (MuJoCo tendon spring: torque ``−P (q − θ)`` on the link,
``+P (q − θ)`` on the motor). The rotor hangs on the world, so the motor dynamics are exactly
``J θ̈ + D θ̇ + P (θ − q) = u`` (eq. 2 with V_TG = I: the command is a motor torque [N m]); the
link side keeps MuJoCo's joint damping N and armature. The other joints stay rigid.

Controller (eqs. 5-6) on the elastic joints: ``u = K_m1 (q_d − θ) − K_m2 θ̇ − K_j2 q̇ + u_gc`` with
``u_gc = (I + K_m1 P⁻¹) g_d`` (eq. 6; ``g_d`` = the joint torques holding q_d in double support,
contact forces included, so that θ_d = q_d + P⁻¹ g_d, eq. 8); on the rigid joints the same desired
gravity compensation with link PD, ``τ = K_p (q_d − q) − K_d q̇ + g_d``.

Closed-loop Lyapunov energy (eq. 10, written for the whole floating-base robot) [J]:
``V_T = ½ vᵀ(M + armature) v + ½ J θ̇² + ½ Σ_E [P (q̃ − θ̃)² + K_m1 θ̃²] + ½ Σ_R K_p q̃²
+ U_g(q) − U_g(q_d) − g_dᵀ q̃`` with q̃ = q − q_d, θ̃ = θ − θ_d. Without disturbance it cannot grow:
``dV_T/dt = −N q̇² − (D + K_m2) θ̇² − K_j2 q̇ θ̇ − K_d q̇_R² − contact losses ≤ 0`` when
γ = N (D + K_m2) − K_j2²/4 > 0 (eq. 9).

Trigger energies (eq. 36) for the paper's sagittal double-support model (3 DoF ankle, knee, hip,
n_max = 2 drives each): ``|X_CoP − X_CoP,d| ≤ √(2(n_max+1)) ‖G S_mᵀ P‖ / (√δ m g) · √V_T`` with
δ = λ_min(T_D) − α (eq. 35), T_D of eq. 7 and α the norm of the gravity Hessian of the sagittal
model at q_d (feet fixed; eq. 4 asks for a global bound, the local value is used). Setting
X_CoP to the front/rear sole edges gives E_F, E_B: below them the CoP provably stays inside.
The model and α are ``pi_algorithms.stability.cop_bound``'s, the same the PI uses.

:meth:`SeriesElasticController.compliance_section` describes the drives, gains and the sagittal
DoFs as the robot.yaml ``compliance:`` section of ``pi_algorithms.stability.lyapunov``, which the
scenarios append to the robot.yaml they write, so ``run_pi lyapunov_margin`` works on the runs.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin

from pi_algorithms.model import SIDES
from pi_algorithms.stability.cop_bound import SagittalModel, drive_matrix, sagittal_alpha
from simulation.scene import Scene

#: joints with series elasticity (sagittal: hip pitch, knee, ankle pitch), per side
ELASTIC_JOINTS = ("leg_left_3_joint", "leg_left_4_joint", "leg_left_5_joint",
                  "leg_right_3_joint", "leg_right_4_joint", "leg_right_5_joint")
#: sagittal model DoFs (ankle, knee, hip) -> the two drives (left, right) of each
SAGITTAL_DRIVES = (
    ("leg_left_5_joint", "leg_right_5_joint"),
    ("leg_left_4_joint", "leg_right_4_joint"),
    ("leg_left_3_joint", "leg_right_3_joint"),
)

#: [s]: update period of the commands, i.e. of eq. 5's link-velocity feedback −K_j2 q̇ (500 Hz;
#: the motor PD runs in the actuators at every physics step)
CONTROL_PERIOD = 0.002


@dataclass(frozen=True)
class ElasticDrive:
    """Drive: spring stiffness P [N m/rad], rotor inertia J [kg m²], rotor damping D [N m s/rad]."""

    stiffness: float = 8000.0
    inertia: float = 0.3
    damping: float = 5.0


class SeriesElasticScene(Scene):
    """:class:`Scene` whose :data:`ELASTIC_JOINTS` are driven through a motor DoF and a spring.

    The actuator named after an elastic joint drives its motor (``motor_<joint>``); recorded
    torques (:meth:`frame`) are the link-side spring torques ``P (θ − q)`` for those joints.
    """

    def __init__(self, robot_yaml, drive: ElasticDrive = ElasticDrive(), elastic=ELASTIC_JOINTS,
                 **kwargs):
        self.drive = drive
        self.elastic = tuple(elastic)
        super().__init__(robot_yaml, **kwargs)
        m = self.model
        self.motor_qpos = np.array([m.jnt_qposadr[m.joint(f"motor_{j}").id] for j in self.elastic])
        self.motor_dof = np.array([m.jnt_dofadr[m.joint(f"motor_{j}").id] for j in self.elastic])
        self.elastic_index = np.array([self.joint_names.index(j) for j in self.elastic])

    def _build_spec(self) -> mujoco.MjSpec:
        spec = super()._build_spec()
        d = self.drive
        for joint in self.elastic:
            rotor = spec.worldbody.add_body(name=f"rotor_{joint}", mass=1e-6, inertia=[1e-9] * 3)
            rotor.add_joint(name=f"motor_{joint}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                            armature=d.inertia, damping=[d.damping, 0, 0])
            tendon = spec.add_tendon(name=f"spring_{joint}", stiffness=[d.stiffness, 0, 0],
                                     springlength=[0.0, 0.0])
            tendon.wrap_joint(joint, 1.0)
            tendon.wrap_joint(f"motor_{joint}", -1.0)
            spec.actuator(joint).target = f"motor_{joint}"
        return spec

    def motor_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Motor positions θ [rad] and velocities θ̇ [rad/s], in :attr:`elastic` order."""
        return self.data.qpos[self.motor_qpos].copy(), self.data.qvel[self.motor_dof].copy()

    def set_motors(self, theta: np.ndarray) -> None:
        """Set the motor positions (at rest) and recompute the kinematics."""
        self.data.qpos[self.motor_qpos] = theta
        self.data.qvel[self.motor_dof] = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._prev = (self.data.time, self.data.qpos.copy(), self.data.qvel.copy())

    def brake(self, tau: np.ndarray) -> np.ndarray:
        """Safety stop after a fall (:meth:`Scene.brake`): the link torques ``tau`` clipped to the
        effort limits; the elastic drives act as torque-limited clutches: each motor is slaved to
        its link (θ = q + τ/P, θ̇ = q̇, command τ + D q̇) so that the spring transmits exactly the
        clipped torque. The motors no longer obey eq. 2 then (the controller is off): without it
        the braked rotors' inertia and damping put up to 6x the limits on the springs in a fall.
        """
        self.set_servo(0.0, 0.0)
        tau = np.clip(tau, -self.effort_limit, self.effort_limit)
        d, E = self.data, self.elastic_index
        link_q, link_v = d.qpos[self.qpos_adr[E]], d.qvel[self.dof_adr[E]]
        d.qpos[self.motor_qpos] = link_q + tau[E] / self.drive.stiffness
        d.qvel[self.motor_dof] = link_v
        command = tau.copy()
        command[E] = tau[E] + self.drive.damping * link_v
        self.data.ctrl[:] = np.clip(command, -self.effort_limit, self.effort_limit)
        return tau

    def frame(self):
        """As :meth:`Scene.frame`, with the link-side spring torques for the elastic joints."""
        frame = super().frame()
        qpos = frame.qpos
        link = qpos[self.qpos_adr[self.elastic_index]]
        frame.tau = frame.tau.copy()
        frame.tau[self.elastic_index] = self.drive.stiffness * (qpos[self.motor_qpos] - link)
        return frame


@dataclass
class SeriesElasticGains:
    """``k_m1``, ``k_m2``, ``k_j2`` (eq. 5: motor position [N m/rad], motor velocity and link
    velocity [N m s/rad] gains, elastic joints); ``kp``/``kd``: link PD of the rigid joints.
    """

    k_m1: float = 8000.0
    k_m2: float = 40.0
    k_j2: float = 2.0
    kp: float = 600.0
    kd: float = 15.0


class SeriesElasticController:
    """Desired-gravity-compensation controller (eqs. 5-6) with the Lyapunov energy of eq. 10.

    ``scene``: the :class:`SeriesElasticScene` (motor states are read from it); ``q_d`` (nq,): the
    desired standing configuration, feet on the floor. Call :meth:`initialize` to put the motors
    at θ_d (eq. 8) before simulating.
    """

    def __init__(self, scene: SeriesElasticScene, q_d: np.ndarray,
                 gains: SeriesElasticGains | None = None):
        self.scene = scene
        self.gains = g = gains or SeriesElasticGains()
        self.model = model = scene.pin_model
        self.data = model.createData()
        self.q_d = np.asarray(q_d, dtype=float).copy()
        self.E = scene.elastic_index
        self.R = np.setdiff1d(np.arange(model.nv - 6), self.E)
        self.P = scene.drive.stiffness
        self.g_d = self._static_torques(self.q_d)
        self.theta_d = self.q_d[7 + self.E] + self.g_d[self.E] / self.P  # eq. 8
        self.u_gc = (1.0 + g.k_m1 / self.P) * self.g_d[self.E]  # eq. 6
        self.armature = np.concatenate([np.zeros(6), np.full(model.nv - 6, scene.options.armature)])
        self.mass = float(pin.computeTotalMass(model))
        self.U_d = self._gravity_potential(self.q_d)
        damping = scene.options.damping
        self.gamma = damping * (scene.drive.damping + g.k_m2) - g.k_j2 ** 2 / 4  # eq. 9
        #: reference of the logged V_T (:meth:`lyapunov_energy`): joint angles, motor angles,
        #: holding torques (elastic: spring, rigid: link; N m) and U_g at the equilibrium
        self._reference = (self.q_d[7:].copy(), self.theta_d.copy(), self.g_d.copy(), self.U_d)
        self._state: tuple[np.ndarray, ...] | None = None
        # eq. 5's motor PD (K_m1, K_m2) and the rigid joints' PD run in the actuators at every
        # physics step (Scene.set_servo); the commands add u_gc, g_d and the set-points, and
        # the link-velocity term −K_j2 q̇, updated every control period
        elastic = np.zeros(model.nv - 6, dtype=bool)
        elastic[self.E] = True
        scene.set_servo(np.where(elastic, g.k_m1, g.kp), np.where(elastic, g.k_m2, g.kd))
        self._command = np.where(elastic, g.k_m1, g.kp) * self.q_d[7:]
        self._command[self.E] += self.u_gc
        self._command[self.R] += self.g_d[self.R]
        self.control_period = CONTROL_PERIOD

    def initialize(self) -> None:
        """Put the scene at q_d with the motors at θ_d (the closed loop's equilibrium)."""
        self.scene.set_state(self.q_d)
        self.scene.set_motors(self.theta_d)

    def reference_energy_to_current_state(self) -> None:
        """Take the scene's current state, at rest, as the equilibrium of the logged V_T: once the
        robot has settled into the soft contacts (``Scene.settle``) it rests slightly below q_d,
        and eq. 10 about q_d would start negative (the floor's compression energy is not in it).
        Holding torques: the spring torques P (θ − q) on the elastic joints, the applied ones on
        the rigid joints: what the recorded files give at that instant.
        """
        q, _ = self.scene.robot_state()
        theta, _ = self.scene.motor_state()
        held = self.scene.data.actuator_force.copy()
        held[self.E] = self.P * (theta - q[7 + self.E])
        self._reference = (q[7:].copy(), theta, held, self._gravity_potential(q))

    # -- statics ----------------------------------------------------------------------------
    def _static_torques(self, q: np.ndarray) -> np.ndarray:
        """g_d (n,) [N m]: joint torques holding q in double support (min-norm foot wrenches)."""
        model, data = self.model, self.data
        grav = pin.computeGeneralizedGravity(model, data, q)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = np.vstack([pin.getFrameJacobian(model, data, self.scene.robot.foot_frames[s],
                                            pin.LOCAL_WORLD_ALIGNED) for s in SIDES])
        wrenches = np.linalg.lstsq(J[:, :6].T, grav[:6], rcond=None)[0]  # base rows: J_bᵀ λ = g_b
        return grav[6:] - J[:, 6:].T @ wrenches

    def _gravity_potential(self, q: np.ndarray) -> float:
        """U_g(q) = −m g·c [J]."""
        c = pin.centerOfMass(self.model, self.data, q)
        return float(-self.mass * self.model.gravity.linear @ c)

    # -- control ----------------------------------------------------------------------------
    def torques(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Servo commands (n,) [N m], Pinocchio joint order (``Scene.set_servo``): on the
        elastic joints ``K_m1 q_d − K_j2 q̇ + u_gc``, which the motor servo turns into eq. 5's
        ``u = K_m1 (q_d − θ) − K_m2 θ̇ − K_j2 q̇ + u_gc``; on the rigid ones ``K_p q_d + g_d``
        (link PD ``K_p (q_d − q) − K_d q̇ + g_d``). Keeps the state for :meth:`logged`.
        """
        command = self._command.copy()
        command[self.E] -= self.gains.k_j2 * v[6:][self.E]
        self._state = (q, v, *self.scene.motor_state())
        return command

    def lyapunov_energy(self, q, v, theta, dtheta) -> tuple[float, float]:
        """V_T of eq. 10 [J] (see module docstring) at link state (q, v) and motor state (θ, θ̇),
        and its part over the elastic joints only (what the robot.yaml ``compliance:`` section
        describes: without the joint armature's kinetic energy and the rigid joints' terms
        ½ K_p q̃_R² − g_d,Rᵀ q̃_R).
        """
        g, E, R = self.gains, self.E, self.R
        q_ref, theta_ref, g_ref, u_ref = self._reference
        M = pin.crba(self.model, self.data, q)
        links = 0.5 * v @ (M @ v)
        motors = 0.5 * self.scene.drive.inertia * dtheta @ dtheta
        qe = q[7:] - q_ref
        te = theta - theta_ref
        springs = 0.5 * self.P * np.sum((qe[E] - te) ** 2) + 0.5 * g.k_m1 * te @ te
        gravity = self._gravity_potential(q) - u_ref - g_ref[E] @ qe[E]
        elastic = links + motors + springs + gravity
        rigid = 0.5 * self.armature @ v ** 2 + 0.5 * g.kp * qe[R] @ qe[R] - g_ref[R] @ qe[R]
        return float(elastic + rigid), float(elastic)

    def logged(self) -> dict[str, float]:
        """Values for the ground truth [J]: the Lyapunov energy V_T at the state of the last
        :meth:`torques` call and its elastic-joint part (:meth:`lyapunov_energy`); evaluated
        here, at the recorded frames only: the control law itself needs no ``crba``.
        """
        total, elastic = self.lyapunov_energy(*self._state)
        return {"lyapunov_energy": total, "lyapunov_energy_elastic": elastic}

    def compliance_section(self) -> str:
        """robot.yaml ``compliance:`` section (schema: ``pi_algorithms.stability.lyapunov``) of
        these drives and gains, as YAML text with one comment per key.

        With ``rigid_kp`` and ``joint_armature`` the PI's V_T is the logged ``lyapunov_energy``
        (:meth:`lyapunov_energy`: the elastic joints' eq. 10 plus the armature and the rigid
        joints' PD terms). ``alpha`` is
        :meth:`sagittal_alpha` (both legs moving together, feet fixed): the free-floating gravity
        derivative the PI would use by default ignores the contacts that make the standing robot
        an inverted pendulum.
        """
        drive, g, n = self.scene.drive, self.gains, len(self.scene.elastic)
        entries = [
            (
                "joints",
                list(self.scene.elastic),
                "joints driven through a motor and a spring (eq. 1)",
            ),
            ("stiffness", [drive.stiffness] * n, "P, spring stiffness [N m/rad]"),
            ("motor_inertia", [drive.inertia] * n, "J, rotor inertia [kg m^2] (eq. 2)"),
            ("kp_motor", [g.k_m1] * n, "K_m1, motor position gain [N m/rad] (eq. 5, torque level)"),
            ("kd_motor", [g.k_m2] * n, "K_m2, motor velocity gain [N m s/rad] (eq. 5)"),
            ("kd_link", [g.k_j2] * n, "K_j2, link velocity gain [N m s/rad] (eq. 5)"),
            ("ankle_joints", list(SAGITTAL_DRIVES[0]), "G: the ankle DoF's drives (eq. 36)"),
            (
                "dofs",
                [list(pair) for pair in SAGITTAL_DRIVES],
                "S_m: the sagittal DoFs (ankle, knee, hip) and their drives",
            ),
            (
                "alpha",
                round(self.sagittal_alpha(), 1),
                "N m/rad: gravity Hessian norm of the sagittal model at q_d, feet fixed (eq. 4)",
            ),
            ("rigid_kp", g.kp, "K_p, PD position gain of the other (rigid) joints [N m/rad]"),
            (
                "joint_armature",
                self.scene.options.armature,
                "rotor inertia on every joint's link side [kg m^2]",
            ),
        ]
        lines = [
            "",
            "# Series-elastic drives and their controller "
            "(simulation/controllers/series_elastic.py,",
            "# Spyrakos-Papastavridis et al.), for run_pi lyapunov_margin; commands are motor "
            "torques",
            "# (voltage_to_torque = 1). Schema: pi_algorithms/stability/lyapunov.py.",
            "compliance:",
        ]
        lines += [f"  {key}: {json.dumps(value)}  # {comment}" for key, value, comment in entries]
        return "\n".join(lines) + "\n"

    # -- eq. 36 -----------------------------------------------------------------------------
    def sagittal_alpha(self) -> float:
        """α (eq. 4): 2-norm of the gravity Hessian [N m/rad] of the sagittal model at q_d
        (``cop_bound.sagittal_alpha``): both legs move together, the left foot held at its q_d pose.
        """
        model = self.model
        dofs = [[model.joints[model.getJointId(j)].idx_q for j in pair] for pair in SAGITTAL_DRIVES]
        return sagittal_alpha(model, self.q_d, self.scene.robot.foot_frames["l"], dofs)

    def sagittal_model(self) -> SagittalModel:
        """The eq. 36 drive model (``cop_bound.SagittalModel``): the :data:`SAGITTAL_DRIVES` on 3
        DoFs.
        """
        elastic = list(self.scene.elastic)
        S = drive_matrix(
            [[elastic.index(j) for j in pair] for pair in SAGITTAL_DRIVES], len(elastic)
        )
        n = len(elastic)
        return SagittalModel(
            drive_matrix=S,
            stiffness=np.full(n, self.P),
            motor_gain=np.full(n, self.gains.k_m1),
            ankle=np.array([True, False, False]),
        )

    def support_trigger_energies(self) -> dict[str, float]:
        """:meth:`trigger_energies` for the sole polygons' front/rear x edges at q_d and X_CoP,d =
        the CoM's ground projection at q_d (static CoP).
        """
        robot, model, data = self.scene.robot, self.model, self.data
        pin.framesForwardKinematics(model, data, self.q_d)
        x = np.concatenate(
            [
                (
                    data.oMf[robot.foot_frames[s]].translation
                    + robot.sole_polygons[s] @ data.oMf[robot.foot_frames[s]].rotation.T
                )[:, 0]
                for s in SIDES
            ]
        )
        x_d = pin.centerOfMass(model, data, self.q_d)[0]
        return self.trigger_energies(float(x.max()), float(x.min()), float(x_d))

    def cop_bound(self) -> dict[str, float]:
        """Gain ``k`` [m/√J] of eq. 36, ``|X_CoP − X_CoP,d| ≤ k √V_T``, with δ (eq. 35), λ_min(T_D)
        (eq. 7) and α (eq. 4) of the sagittal model (3 DoF, n_max = 2 drives each).
        """
        drives, alpha = self.sagittal_model(), self.sagittal_alpha()
        g = float(np.linalg.norm(self.model.gravity.linear))
        return {"k": drives.cop_gain(alpha, self.mass, g), "lambda_min_TD": drives.lambda_min,
                "alpha": alpha, "delta": drives.lambda_min - alpha, "gamma": float(self.gamma)}

    def trigger_energies(self, x_front: float, x_back: float, x_d: float) -> dict[str, float]:
        """E_F, E_B [J] (eq. 36) for CoP limits ``x_front`` > ``x_d`` > ``x_back`` [m] (same
        origin), with the quantities of :meth:`cop_bound`.
        """
        bound = self.cop_bound()
        k = bound.pop("k")
        return {"trigger_energy_front": float(((x_front - x_d) / k) ** 2),
                "trigger_energy_back": float(((x_d - x_back) / k) ** 2), **bound}
