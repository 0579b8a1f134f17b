"""MuJoCo scene built from the robot files (robot.yaml + URDF), with name-based maps to Pinocchio.

Frames and conventions (REFERENCE.md §5):

- World: z up, floor plane z = 0, gravity from robot.yaml.
- MuJoCo free joint: ``qpos = [p_world, quat_wxyz, joints(MuJoCo order)]``,
  ``qvel = [dp/dt in world axes, omega in base axes, joints]``.
- Pinocchio free flyer: ``q = [p_world, quat_xyzw, joints(Pinocchio order)]``,
  ``v = [R^T dp/dt, omega in base axes, joints]``; spatial acceleration
  ``a = [R^T d2p/dt2 - omega x (R^T dp/dt), domega/dt, joints]``.
- ``Scene.joint_names`` is the Pinocchio (= URDF, = pos.csv) order; actuator ``k`` drives
  ``joint_names[k]``, so ``data.ctrl`` is a vector in that order (N m).

Actuators: actuator ``k`` applies ``clip(ctrl[k] − kp[k] x − kd[k] ẋ, ±effort_limit[k])`` (N m)
to its joint, x (rad) and ẋ (rad/s) that joint's position and velocity. By default kp = kd = 0:
``ctrl`` is the joint torque. :meth:`Scene.set_servo` gives the actuators PD gains, so that a
joint servo runs inside ``mj_step`` at the physics rate (its velocity term integrated implicitly
by ``implicitfast``) while the controller sets ``ctrl = τ_ff + kp q_ref + kd q̇_ref`` (feed-forward
and set-points) at its own, slower rate. The effort limit bounds the actuator's total force.

Contact bookkeeping: every robot collision geom belongs to a group (``left_foot``, ``right_foot``,
``thigh``, ``left_hand``, ``right_hand``) and every environment geom to an object (``floor``,
``chair``, the names of :class:`BoxObject`). :meth:`Scene.contacts` sums the simulator's contact
forces per group and object.

Time consistency: :meth:`Scene.step` remembers the state *before* ``mj_step``; after the step,
``data.qacc``, the contact forces, ``data.actuator_force`` and ``data.subtree_com`` all belong to
that remembered state. :meth:`Scene.frame` returns that consistent set.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
import pinocchio as pin

from pi_algorithms.errors import InputError
from pi_algorithms.geometry import rotation_from_normal
from pi_algorithms.model import SIDE_NAMES, SIDES, RobotModel

ROBOT_GROUPS = ("left_foot", "right_foot", "thigh", "left_hand", "right_hand")
#: geom thickness of the sole boxes (m), above the sole plane
SOLE_THICKNESS = 0.02
#: multiplies a wxyz quaternion into its conjugate (the inverse rotation)
_CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0])
#: ε_ijk: ``einsum("ijk,nj,nk->ni", _LEVI_CIVITA, a, b)`` is the row-wise cross product a × b
_LEVI_CIVITA = np.zeros((3, 3, 3))
_LEVI_CIVITA[0, 1, 2] = _LEVI_CIVITA[1, 2, 0] = _LEVI_CIVITA[2, 0, 1] = 1.0
_LEVI_CIVITA[0, 2, 1] = _LEVI_CIVITA[2, 1, 0] = _LEVI_CIVITA[1, 0, 2] = -1.0


@dataclass(frozen=True)
class Chair:
    """Instrumented chair: a rigid horizontal cylinder along world y (sit-to-stand paper, Fig. 7).

    ``seat_height``: height of the cylinder's top line above the floor = the sitting contact
    height d(p_s, p_g) (m). ``x``: world x of the cylinder axis (m). Its vertical force is
    measured from the simulator's contact forces (:attr:`Contacts.chair_force`).
    """

    seat_height: float
    x: float
    radius: float = 0.03
    half_length: float = 0.4
    friction: float = 0.8


@dataclass(frozen=True)
class BoxObject:
    """A box the hands act on: a payload (``mass`` > 0, free), a table (free, heavy) or a wall
    (``mass`` None: welded to the world). ``pos`` (m, world) is the box centre, ``half_size`` (m).
    """

    name: str
    pos: tuple[float, float, float]
    half_size: tuple[float, float, float]
    mass: float | None = None
    friction: float = 0.8


@dataclass(frozen=True)
class SceneOptions:
    """Simulation settings. ``timestep`` (s); ``cone``: friction cone, ``pyramidal`` (default,
    cheaper: ``mj_step`` 31 vs 41 us standing) or ``elliptic``; ``armature`` (kg m^2) and
    ``damping`` (N m s/rad) are per joint (rotor inertia, viscous friction: joint-space terms that
    leave the base's Newton-Euler equations, hence the contact CoP, unchanged); ``thigh_links``
    and ``hand_links`` get capsule/sphere collision geoms for the chair and the objects.
    """

    timestep: float = 0.002
    cone: str = "pyramidal"
    armature: float = 0.05
    damping: float = 0.5
    foot_friction: float = 1.0
    thigh_links: tuple[str, str] = ("leg_left_3_link", "leg_right_3_link")
    thigh_radius: float = 0.06
    hand_links: tuple[str, str] = ("hand_left_mrl_link", "hand_right_mrl_link")
    hand_radius: float = 0.04


@dataclass
class Contacts:
    """Contact forces of one instant, from the simulator (world axes, N and N m).

    ``foot_wrench[k]`` (k = 0 left, 1 right): force and moment the floor applies to that foot,
    moment about the foot's sensor site. ``floor_force``/``floor_moment``: sum over ALL floor
    contacts, moment about the world origin. ``cop``: their centre of pressure on z = 0 (NaN when
    unloaded). ``chair_force``: force the chair applies to the robot. ``hand_force[k]``: force the
    environment applies to the left/right hand; ``hand_object[k]`` (9,): the objects' part of it,
    its moment about the mean contact point and that point (NaN without contact).
    ``object_force``: force the robot applies to each object. ``foot_points[k]``: number of the
    simulator's contact points between that sole box and the floor (4: flat on its corners, 1-2:
    tipping on an edge or a corner, 0: lifted); ``foot_slip[k]``: the largest horizontal speed
    (m/s, world) of those contact points (0 without contact): the sole sliding on the floor.
    """

    foot_wrench: np.ndarray
    floor_force: np.ndarray
    floor_moment: np.ndarray
    cop: np.ndarray
    sensor_wrench: np.ndarray
    chair_force: np.ndarray
    hand_force: np.ndarray
    object_force: dict[str, np.ndarray] = field(default_factory=dict)
    hand_object: np.ndarray = field(default_factory=lambda: np.zeros((2, 9)))
    foot_points: np.ndarray = field(default_factory=lambda: np.zeros(2, dtype=int))
    foot_slip: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass
class Frame:
    """A consistent snapshot (see module docstring): time (s), MuJoCo qpos/qvel/qacc, joint torques
    applied (N m, Pinocchio joint order), CoM (m, world), the contacts and the external wrenches
    (:meth:`Scene.external_wrenches`).
    """

    time: float
    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray
    tau: np.ndarray
    com: np.ndarray
    contacts: Contacts
    external: dict[str, np.ndarray] = field(default_factory=dict)


def _urdf_for_mujoco(urdf_path: Path) -> str:
    """URDF text with package:// paths made relative and MuJoCo's compiler flags added.

    ``fusestatic``: links on fixed joints become part of their parent body (REEM-C: 106 -> 32
    bodies, ``mj_step`` about 30 % cheaper, same masses and inertias); the scene refers to moving
    links only, and to the hand links through their spheres' positions.
    """
    text = re.sub(r"package://[^/\"]+/", "", urdf_path.read_text())
    flags = ('<mujoco><compiler strippath="false" fusestatic="true" discardvisual="true"/>'
             "</mujoco>")
    return re.sub(r"(<robot\b[^>]*>)", r"\1" + flags, text, count=1)


def rotate(quat_xyzw: np.ndarray, vec: np.ndarray, inverse: bool = False) -> np.ndarray:
    """Rotate ``vec`` (..., 3) by unit quaternions (..., 4) xyzw (or by their inverse):
    v' = v + 2w (u × v) + 2 u × (u × v), u = (x, y, z).
    """
    if quat_xyzw.ndim == 1:  # one vector: MuJoCo's C routine, ~30x faster than numpy here
        wxyz = quat_xyzw[[3, 0, 1, 2]]
        if inverse:
            wxyz[1:] *= -1
        out = np.empty(3)
        mujoco.mju_rotVecQuat(out, np.ascontiguousarray(vec, dtype=float), wxyz)
        return out
    u, w = quat_xyzw[..., :3] * (-1.0 if inverse else 1.0), quat_xyzw[..., 3:4]
    uv = np.cross(u, vec)
    return vec + 2.0 * w * uv + 2.0 * np.cross(u, uv)


def clip_symmetric(x: np.ndarray, limit: np.ndarray) -> np.ndarray:
    """``x`` clipped to [-limit, limit] (two ufuncs: np.clip's wrapper costs ~2x more on the
    30 joint torques of a control update).
    """
    return np.minimum(np.maximum(x, -limit), limit)


def sole_box(points: np.ndarray, thickness: float = SOLE_THICKNESS):
    """Box (centre, half sizes, quat wxyz) in the foot frame whose bottom face is the sole polygon.

    ``points``: (n, 3) sole corners in the foot frame, in order around the sole. The outward
    normal is the polygon's plane normal pointing away from the foot frame origin; the box spans
    the polygon's extent along its first edge and across it, and ``thickness`` inward.
    """
    centre = points.mean(axis=0)
    normal = np.linalg.svd(points - centre)[2][2]
    if normal @ centre < 0:
        normal = -normal
    u, w, _ = rotation_from_normal(normal, points[1] - points[0]).T
    proj = (points - centre) @ np.stack([u, w]).T
    lo, hi = proj.min(axis=0), proj.max(axis=0)
    box_centre = centre + u * (lo[0] + hi[0]) / 2 + w * (lo[1] + hi[1]) / 2 - normal * thickness / 2
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([u, w, normal]).ravel())
    return box_centre, np.array([(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, thickness / 2]), quat


class Scene:
    """REEM-C-like humanoid on a floor, with optional chair and boxes, and Pinocchio maps.

    Attributes: ``model``/``data`` (MuJoCo), ``pin_model``/``pin_data`` (Pinocchio free flyer),
    ``config`` (robot.yaml dict), ``robot_yaml``/``urdf`` (paths), ``joint_names`` (Pinocchio
    order), ``effort_limit`` (N m, that order), ``qpos_adr``/``dof_adr`` (MuJoCo addresses of
    those joints), ``foot_body``/``sensor_site`` (MuJoCo ids, left then right), ``root_body``,
    ``robot_yaml_extra`` (YAML text appended to the robot.yaml the writer copies, e.g. the
    ``compliance:`` section of a series-elastic controller; empty by default).
    """

    def __init__(self, robot_yaml: str | Path, chair: Chair | None = None,
                 objects: tuple[BoxObject, ...] = (), options: SceneOptions = SceneOptions()):
        self.robot = RobotModel.from_config(robot_yaml)
        self.config = self.robot.config
        self.robot_yaml = self.config.path
        self.urdf = self.config.urdf_path
        self.options = options
        self.chair = chair
        self.objects = tuple(objects)
        self.robot_yaml_extra = ""

        self.pin_model = self.robot.model
        self.pin_model.gravity.linear = np.asarray(self.config.gravity, dtype=float)
        self.pin_data = self.pin_model.createData()
        if not (np.array_equal(self.robot.joint_q_indices, np.arange(7, self.pin_model.nq))
                and np.array_equal(self.robot.joint_v_indices, np.arange(6, self.pin_model.nv))):
            raise InputError("only 1-DoF joints below the free flyer are supported", file=self.urdf)
        self.joint_names = tuple(self.robot.joint_names)
        self.effort_limit = self.robot.effort_limit.copy()

        frames = self.pin_model.frames
        self._foot_links = [frames[self.robot.foot_frames[s]].name for s in SIDES]
        self.model = self._build_spec().compile()
        self.data = mujoco.MjData(self.model)
        self._index()
        self.set_state(pin.neutral(self.pin_model))

    # -- building ---------------------------------------------------------------------------
    def _build_spec(self) -> mujoco.MjSpec:
        opt = self.options
        spec = mujoco.MjSpec.from_string(_urdf_for_mujoco(self.urdf))
        spec.modelfiledir = str(self.urdf.parent)
        spec.option.timestep = opt.timestep
        spec.option.gravity = np.asarray(self.config.gravity, dtype=float)
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL,
                            "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}[opt.cone]
        for geom in list(spec.geoms):  # replaced by the robot.yaml sole boxes below
            spec.delete(geom)
        root = spec.body(self._root_link(spec))
        root.add_freejoint(name="root")
        for joint in spec.joints:
            if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
                joint.armature = opt.armature
                joint.damping = [opt.damping, 0, 0]
        for name, limit in zip(self.joint_names, self.effort_limit, strict=True):
            spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT,
                              gaintype=mujoco.mjtGain.mjGAIN_FIXED,
                              biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                              forcelimited=True, forcerange=[-limit, limit])

        spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10, 10, 0.1],
                                friction=[opt.foot_friction, 0.005, 0.0001])
        for k, (side, link) in enumerate(zip(SIDE_NAMES.values(), self._foot_links, strict=True)):
            sole = (self.config.sole_shape_l, self.config.sole_shape_r)[k]
            centre, half, quat = sole_box(np.asarray(sole, dtype=float))
            body = spec.body(link)
            body.add_geom(name=f"{side}_sole", type=mujoco.mjtGeom.mjGEOM_BOX, pos=centre,
                          size=half, quat=quat, friction=[opt.foot_friction, 0.005, 0.0001])
            site = self._sensor_placement(SIDES[k])
            body.add_site(name=f"{side}_ft", pos=site.translation,
                          quat=pin.Quaternion(site.rotation).coeffs()[[3, 0, 1, 2]])
        for link in opt.thigh_links:
            body = spec.body(link)
            child = body.first_body()
            body.add_geom(name=f"{link}_thigh", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                          fromto=[0, 0, 0, *child.pos], size=[opt.thigh_radius, 0, 0])
        if self.objects:
            for side, link in zip(SIDE_NAMES.values(), opt.hand_links, strict=True):
                spec.body(link).add_geom(name=f"{side}_hand", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                         size=[opt.hand_radius, 0, 0])
        if self.chair is not None:
            c = self.chair
            spec.worldbody.add_geom(name="chair", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                                    pos=[c.x, 0, c.seat_height - c.radius],
                                    quat=[np.sqrt(0.5), -np.sqrt(0.5), 0, 0],
                                    size=[c.radius, c.half_length, 0],
                                    friction=[c.friction, 0.005, 0.0001])
        for obj in self.objects:
            if obj.mass is None:
                spec.worldbody.add_geom(name=obj.name, type=mujoco.mjtGeom.mjGEOM_BOX,
                                        pos=obj.pos, size=obj.half_size,
                                        friction=[obj.friction, 0.005, 0.0001])
            else:
                body = spec.worldbody.add_body(name=obj.name, pos=obj.pos)
                body.add_freejoint(name=f"{obj.name}_free")
                body.add_geom(name=obj.name, type=mujoco.mjtGeom.mjGEOM_BOX, size=obj.half_size,
                              mass=obj.mass, friction=[obj.friction, 0.005, 0.0001])
        return spec

    @staticmethod
    def _root_link(spec: mujoco.MjSpec) -> str:
        roots = [b for b in spec.worldbody.bodies]
        if len(roots) != 1:
            raise InputError("the URDF must have one root link")
        return roots[0].name

    def _sensor_placement(self, side: str) -> pin.SE3:
        """Pose of the F/T sensor in the foot body: the frame the PI core reads wrenches in
        (``RobotModel.wrench_frames``, robot.yaml ``sole_frame_*``: z up, origin
        ``ft_sensor_height`` above the sole).
        """
        frames = self.pin_model.frames
        foot, sensor = frames[self.robot.foot_frames[side]], frames[self.robot.wrench_frames[side]]
        if sensor.parentJoint != foot.parentJoint:
            raise InputError(f"sensor frame '{sensor.name}' is not on the foot link",
                             file=self.robot_yaml, key=f"sole_frame_{side}")
        return foot.placement.inverse() * sensor.placement

    def _index(self) -> None:
        m = self.model
        jid = [m.joint(n).id for n in self.joint_names]
        self.qpos_adr = m.jnt_qposadr[jid].copy()
        self.dof_adr = m.jnt_dofadr[jid].copy()
        self.root_body = m.joint("root").bodyid[0]
        self.foot_body = np.array([m.body(n).id for n in self._foot_links])
        self.sensor_site = np.array([m.site(f"{s}_ft").id for s in SIDE_NAMES.values()])
        self.floor_geom = m.geom("floor").id
        self.chair_geom = m.geom("chair").id if self.chair is not None else -1
        self._sole_geom = [m.geom(f"{s}_sole").id for s in SIDE_NAMES.values()]
        groups = {geom: k for k, geom in enumerate(self._sole_geom)}
        groups.update({m.geom(f"{link}_thigh").id: 2 for link in self.options.thigh_links})
        if self.objects:
            groups.update(
                {m.geom(f"{s}_hand").id: 3 + k for k, s in enumerate(SIDE_NAMES.values())}
            )
        #: geom id -> index into ROBOT_GROUPS (-1: environment)
        self.geom_group = np.full(m.ngeom, -1)
        self.geom_group[list(groups)] = list(groups.values())
        self.object_geom = {obj.name: m.geom(obj.name).id for obj in self.objects}
        #: hand spheres, centred on the hand link origins (links MuJoCo may fuse into their parent)
        self._hand_geom = (
            [m.geom(f"{s}_hand").id for s in SIDE_NAMES.values()] if self.objects else []
        )
        self._body_ids: dict[str, int] = {}
        #: bodies that :meth:`push` has acted on (name -> id): sources of external wrenches
        self._pushed: dict[str, int] = {}
        #: MuJoCo qpos / qvel indices of Pinocchio's q / v (quaternion wxyz -> xyzw)
        self._q_gather = np.concatenate([[0, 1, 2, 4, 5, 6, 3], self.qpos_adr])
        self._v_gather = np.concatenate([np.arange(6), self.dof_adr])
        self._contact_sums()

    # -- state maps -------------------------------------------------------------------------
    def pinocchio_to_mujoco(self, q: np.ndarray, v: np.ndarray | None = None):
        """Pinocchio (q, v) -> MuJoCo (qpos, qvel) of the robot (objects not included)."""
        q = np.asarray(q, dtype=float)
        qpos = np.zeros(self.model.nq)
        qpos[:3] = q[:3]
        qpos[3:7] = q[[6, 3, 4, 5]]
        qpos[self.qpos_adr] = q[7:]
        qvel = np.zeros(self.model.nv)
        if v is not None:
            v = np.asarray(v, dtype=float)
            qvel[:3] = rotate(q[3:7], v[:3])
            qvel[3:6] = v[3:6]
            qvel[self.dof_adr] = v[6:]
        return qpos, qvel

    def state_to_pinocchio(self, qpos: np.ndarray, qvel: np.ndarray | None = None,
                           qacc: np.ndarray | None = None):
        """MuJoCo (qpos, qvel, qacc), one row or (N, n) arrays -> Pinocchio (q, v, a).

        Returns a tuple with ``v``/``a`` None when not given. Frames: see module docstring.
        """
        qpos = np.asarray(qpos, dtype=float)
        q = np.concatenate([qpos[..., :3], qpos[..., [4, 5, 6, 3]], qpos[..., self.qpos_adr]],
                           axis=-1)
        quat = q[..., 3:7]
        v = a = None
        if qvel is not None:
            qvel = np.asarray(qvel, dtype=float)
            v_lin = rotate(quat, qvel[..., :3], inverse=True)
            omega = qvel[..., 3:6]
            v = np.concatenate([v_lin, omega, qvel[..., self.dof_adr]], axis=-1)
            if qacc is not None:
                qacc = np.asarray(qacc, dtype=float)
                a_lin = rotate(quat, qacc[..., :3], inverse=True) - np.cross(omega, v_lin)
                a = np.concatenate([a_lin, qacc[..., 3:6], qacc[..., self.dof_adr]], axis=-1)
        return q, v, a

    def set_state(self, q: np.ndarray, v: np.ndarray | None = None) -> None:
        """Set the robot to Pinocchio (q, v) and recompute the MuJoCo kinematics (mj_forward)."""
        qpos, qvel = self.pinocchio_to_mujoco(q, v)
        robot_nq = 7 + len(self.joint_names)
        self.data.qpos[:robot_nq] = qpos[:robot_nq]
        self.data.qvel[:robot_nq - 1] = qvel[:robot_nq - 1]
        self.reset_objects()
        mujoco.mj_forward(self.model, self.data)
        self._prev = (self.data.time, self.data.qpos.copy(), self.data.qvel.copy())

    def reset_objects(self) -> None:
        """Put the free boxes back at their initial poses, at rest."""
        for obj in self.objects:
            if obj.mass is not None:
                jnt = self.model.joint(f"{obj.name}_free")
                adr, dof = jnt.qposadr[0], jnt.dofadr[0]
                self.data.qpos[adr:adr + 7] = [*obj.pos, 1, 0, 0, 0]
                self.data.qvel[dof:dof + 6] = 0

    def robot_state(self):
        """Current Pinocchio (q, v) of the robot (one gather per vector: called every control
        period).
        """
        qpos, qvel = self.data.qpos, self.data.qvel
        q = qpos[self._q_gather]
        v = qvel[self._v_gather]
        mujoco.mju_rotVecQuat(v[:3], qvel[:3], qpos[3:7] * _CONJUGATE)  # world -> base axes
        return q, v

    # -- stepping ---------------------------------------------------------------------------
    def set_servo(self, kp: float | np.ndarray, kd: float | np.ndarray) -> None:
        """PD gains of the actuators (N m/rad, N m s/rad; scalars or per actuator, Pinocchio
        joint order): from now on ``ctrl`` is the servo command ``τ_ff + kp q_ref + kd q̇_ref``
        (module docstring); zero gains make the actuators torque motors again.
        """
        bias = self.model.actuator_biasprm[: len(self.joint_names)]
        bias[:, 1] = -np.asarray(kp, dtype=float)
        bias[:, 2] = -np.asarray(kd, dtype=float)

    def apply_torques(self, tau: np.ndarray) -> np.ndarray:
        """Set the actuator commands ``ctrl`` (N m, Pinocchio joint order): the joint torques of
        torque motors, or a servo's command (:meth:`set_servo`); the actuators bound their force
        by the URDF effort limits. Returns ``tau`` clipped to those limits (the torques that act,
        for torque motors).
        """
        self.data.ctrl[:] = tau
        return clip_symmetric(tau, self.effort_limit)

    def brake(self, tau: np.ndarray) -> np.ndarray:
        """Safety stop after a fall: the servo gains off (:meth:`set_servo`) and joint torques
        ``tau`` (N m, Pinocchio order) within the effort limits, as :meth:`apply_torques` (drives
        with dynamics of their own override it).
        """
        self.set_servo(0.0, 0.0)
        return self.apply_torques(tau)

    def push(self, force: np.ndarray, body: str = "base_link") -> None:
        """Apply an external force (N, world axes) at the CoM of ``body`` until changed; zero
        to release (push applicator on the pelvis ``base_link`` or torso ``torso_2_link``).
        """
        body_id = self._body_ids.get(body)
        if body_id is None:  # name lookups cost ~20 us: once per body
            body_id = self._body_ids[body] = self.model.body(body).id
            self._pushed[body] = body_id
        self.data.xfrc_applied[:] = 0
        self.data.xfrc_applied[body_id, :3] = force

    def settle(self, control: Callable[[], object], duration: float, every: int = 1) -> None:
        """Let the robot settle into its contacts before anything is recorded: ``duration`` s of
        physics with ``control()`` setting the torques every ``every`` steps (the controller's
        period, torques held in between); then the free objects go back to their initial poses
        and the clock restarts at 0 (the data clock), so that the first recorded frame is in
        contact equilibrium (no sinking into the soft contacts).
        """
        for _ in range(int(round(duration / self.model.opt.timestep / every))):
            self.control_step(control, remember=False)
            if every > 1:
                mujoco.mj_step(self.model, self.data, nstep=every - 1)
        self.reset_objects()
        self.data.time = 0.0
        mujoco.mj_forward(self.model, self.data)
        self._prev = (self.data.time, self.data.qpos.copy(), self.data.qvel.copy())

    def step(self, n: int = 1, remember: bool = True) -> None:
        """Advance ``n`` physics steps, remembering the state before the last one (see module)
        unless ``remember`` is False (no :meth:`frame` is taken after this step).
        """
        if n > 1:
            mujoco.mj_step(self.model, self.data, nstep=n - 1)
        if remember:
            self._prev = (self.data.time, self.data.qpos.copy(), self.data.qvel.copy())
        mujoco.mj_step(self.model, self.data)

    def control_step(self, update: Callable[[], object], remember: bool = True) -> None:
        """One physics step whose controls ``update()`` sets at the step's own state: MuJoCo's
        ``mj_step1`` (kinematics, contacts, bias forces of the current state), ``update``, then
        ``mj_step2`` (actuation, constraint forces, integration): a controller reading MuJoCo's
        kinematics sees the current state without recomputing it. ``remember``: as :meth:`step`.
        """
        if remember:
            self._prev = (self.data.time, self.data.qpos.copy(), self.data.qvel.copy())
        mujoco.mj_step1(self.model, self.data)
        update()
        mujoco.mj_step2(self.model, self.data)

    def frame(self) -> Frame:
        """Consistent snapshot of the state before the last step and the physics computed at it."""
        time, qpos, qvel = self._prev
        contacts = self.contacts()
        return Frame(time=time, qpos=qpos, qvel=qvel, qacc=self.data.qacc.copy(),
                     tau=self.data.actuator_force.copy(),
                     com=self.data.subtree_com[self.root_body].copy(), contacts=contacts,
                     external=self.external_wrenches(contacts))

    def external_wrenches(self, contacts: Contacts) -> dict[str, np.ndarray]:
        """What the environment applies to the robot besides the floor and the chair, per source:
        (9,) [force (N), torque about the point (N m), point of application (m)], world axes.

        ``push_<body>``: the :meth:`push` force at the body's CoM (where MuJoCo's
        ``xfrc_applied`` acts; zero outside the pulse); ``hand_left``/``hand_right`` (scenes with
        objects): the objects' contact forces on each hand about the mean contact point (the hand
        link origin while it touches nothing).
        """
        d = self.data
        out = {f"push_{body}": np.concatenate([d.xfrc_applied[bid], d.xipos[bid]])
               for body, bid in self._pushed.items()}
        if self.objects:
            for k, side in enumerate(SIDE_NAMES.values()):
                wrench = contacts.hand_object[k].copy()
                if np.isnan(wrench[6:]).any():
                    wrench[6:] = d.geom_xpos[self._hand_geom[k]]
                out[f"hand_{side}"] = wrench
        return out

    # -- contacts ---------------------------------------------------------------------------
    def contacts(self) -> Contacts:
        """Sum the simulator's contact forces (mj_contactForce) per robot group and object.

        A table over geom pairs (:meth:`_contact_sums`) gives each contact the sign that makes
        its force the one on the robot and the sums it enters; one matrix product then sums
        [force, moment about the world origin, point, 1] of every contact into every sum, which
        also gives the contact counts and mean points (few numpy calls: this runs at the output
        rate of every run).
        """
        m, d = self.model, self.data
        n = d.ncon
        con = d.contact
        local = np.zeros((n, 6))
        for i in range(n):
            mujoco.mj_contactForce(m, d, i, local[i])
        pair = con.geom[:n] @ self._pair_stride
        pos = con.pos[:n]
        # world force on geom2 (rows of the contact frame: normal, tangents), then on the robot
        force = np.einsum("ni,nij->nj", local[:, :3], con.frame[:n].reshape(n, 3, 3))
        force *= self._pair_sign[pair, None]
        terms = np.empty((n, 10))
        terms[:, :3] = force
        terms[:, 3:6] = np.einsum("ijk,nj,nk->ni", _LEVI_CIVITA, pos, force)
        terms[:, 6:9] = pos
        terms[:, 9] = 1.0
        membership = self._pair_sums[pair]  # (n, K)
        sums = membership.T @ terms  # (K, 10): force, moment about the origin, Σ points, count
        # moments about the sensor sites (feet) and the mean contact points (hands on objects)
        hands = sums[self._hand_object_rows]
        with np.errstate(invalid="ignore", divide="ignore"):
            points = np.vstack([d.site_xpos[self.sensor_site], hands[:, 6:9] / hands[:, 9:]])
        about = np.vstack([sums[:2], hands])
        moments = about[:, 3:6] - np.einsum("ijk,nj,nk->ni", _LEVI_CIVITA, points, about[:, :3])
        foot_wrench = np.hstack([sums[:2, :3], moments[:2]])
        floor_force, floor_moment = sums[2, :3], sums[2, 3:6]
        cop = (np.array([-floor_moment[1], floor_moment[0]]) / floor_force[2]
               if floor_force[2] > 1e-6 else np.full(2, np.nan))
        if self.objects:
            hand_object = np.hstack([hands[:, :3], moments[2:], points[2:]])
            hand_object[hands[:, 9] == 0, 3:6] = 0.0  # untouched: no force, no point
        else:
            hand_object = np.zeros((2, 9))
            hand_object[:, 6:] = np.nan
        return Contacts(
            foot_wrench=foot_wrench,
            floor_force=floor_force,
            floor_moment=floor_moment,
            cop=cop,
            sensor_wrench=self.sensor_wrench(foot_wrench),
            chair_force=sums[3, :3],
            hand_force=sums[4:6, :3],
            object_force={name: -sums[6 + j, :3] for j, name in enumerate(self.object_geom)},
            hand_object=hand_object,
            foot_points=sums[:2, 9].astype(int),
            foot_slip=self._sole_slip(pos, membership[:, :2] > 0),
        )

    def _sole_slip(self, pos: np.ndarray, on_sole: np.ndarray) -> np.ndarray:
        """(2,) largest horizontal speed (m/s, world) of each sole's floor contact points ``pos``
        (n, 3) m, ``on_sole`` (n, 2) bool; 0 without contact. The point velocity of the sole box:
        v_c + omega x (p - c), from ``mj_objectVelocity`` at its centre c.
        """
        slip = np.zeros(2)
        for k in np.flatnonzero(on_sole.any(axis=0)):
            geom = self._sole_geom[k]
            twist = np.empty(6)  # [omega, v_c], world axes
            mujoco.mj_objectVelocity(
                self.model, self.data, mujoco.mjtObj.mjOBJ_GEOM, geom, twist, 0
            )
            arm = pos[on_sole[:, k]] - self.data.geom_xpos[geom]
            vx = twist[3] + twist[1] * arm[:, 2] - twist[2] * arm[:, 1]
            vy = twist[4] + twist[2] * arm[:, 0] - twist[0] * arm[:, 2]
            slip[k] = np.sqrt(vx * vx + vy * vy).max()
        return slip

    def _contact_sums(self) -> None:
        """Tables of :meth:`contacts`, indexed by the geom pair ``geom1 * ngeom + geom2``:
        ``_pair_sign`` (+1: the robot geom is geom2, −1: geom1, 0: no robot geom) and
        ``_pair_sums`` (K,): 1 for each sum the contact enters. Sums (rows of K): 0/1 left/right
        sole on the floor, 2 any robot geom on the floor, 3 on the chair, 4/5 left/right hand on
        anything, 6 + j on object j, 6 + J + k hand k on any object (J objects).
        """
        ngeom, n_obj = self.model.ngeom, len(self.object_geom)
        objects = list(self.object_geom.values())
        self._pair_stride = np.array([ngeom, 1])
        self._pair_sign = np.zeros(ngeom * ngeom)
        self._pair_sums = np.zeros((ngeom * ngeom, 6 + n_obj + (2 if n_obj else 0)))
        self._hand_object_rows = [6 + n_obj, 7 + n_obj] if n_obj else []
        for g1 in range(ngeom):
            for g2 in range(ngeom):
                group1, group2 = self.geom_group[g1], self.geom_group[g2]
                if (group1 >= 0) == (group2 >= 0):  # robot-robot, or no robot geom
                    continue
                robot, other = (g2, g1) if group2 >= 0 else (g1, g2)
                row = self._pair_sums[g1 * ngeom + g2]
                self._pair_sign[g1 * ngeom + g2] = 1.0 if group2 >= 0 else -1.0
                group = self.geom_group[robot]
                if other == self.floor_geom:
                    row[2] = 1.0
                    if group < 2:
                        row[group] = 1.0
                if other == self.chair_geom:
                    row[3] = 1.0
                if group >= 3:
                    row[4 + group - 3] = 1.0
                if other in objects:
                    row[6 + objects.index(other)] = 1.0
                    if group >= 3:
                        row[6 + n_obj + group - 3] = 1.0

    def sensor_wrench(self, foot_wrench: np.ndarray) -> np.ndarray:
        """(2, 6) foot F/T readings [force, torque] (N, N m) in the sensor site frames (= the PI
        core's ``RobotModel.wrench_frames``): the wrench the floor applies to each foot, about the
        site. ``foot_wrench``: (2, 6) world axes, moment about the sites (``Contacts``).
        """
        rot = self.data.site_xmat[self.sensor_site].reshape(2, 3, 3)
        return (foot_wrench.reshape(2, 2, 3) @ rot).reshape(2, 6)  # rows: R^T f, R^T tau

    # -- Pinocchio helpers ------------------------------------------------------------------
    def mujoco_com(self) -> np.ndarray:
        """CoM (m, world) of the robot subtree at the current MuJoCo state (after mj_forward)."""
        return self.data.subtree_com[self.root_body].copy()

    @property
    def robot_mass(self) -> float:
        """Total robot mass (kg) in MuJoCo."""
        return float(self.model.body_subtreemass[self.root_body])
