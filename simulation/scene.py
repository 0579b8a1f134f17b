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
forces per group and object (``simulation.contact_sums``); a recorded :class:`Frame` keeps the
step's raw contacts, which a recorder sums for all its frames at once.

Time consistency: :meth:`Scene.step` remembers the state *before* ``mj_step``; after the step,
``data.qacc``, the contact forces, ``data.actuator_force`` and ``data.subtree_com`` all belong to
that remembered state. :meth:`Scene.frame` returns that consistent set.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
import pinocchio as pin

from pi_algorithms.errors import InputError
from pi_algorithms.geometry import rotation_from_normal
from pi_algorithms.model import SIDE_NAMES, SIDES, RobotModel
from simulation import contact_sums

ROBOT_GROUPS = ("left_foot", "right_foot", "thigh", "left_hand", "right_hand")
#: geom thickness of the sole boxes (m), above the sole plane
SOLE_THICKNESS = 0.02
#: multiplies a wxyz quaternion into its conjugate (the inverse rotation)
_CONJUGATE = np.array([1.0, -1.0, -1.0, -1.0])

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


    @classmethod
    def from_arrays(cls, arrays: dict[str, np.ndarray], k: int, objects: list[str]) -> "Contacts":
        """Frame ``k`` of :func:`simulation.contact_sums.contact_arrays` (``objects``: the
        object names, in the order of its ``object_force``).
        """
        fields = {name: arrays[name][k] for name in contact_sums.FIELDS}
        return cls(**fields, object_force={name: arrays["object_force"][k, j]
                                           for j, name in enumerate(objects)})


@dataclass
class Frame:
    """A consistent snapshot (see module docstring): time (s), MuJoCo qpos/qvel/qacc, joint torques
    applied (N m, Pinocchio joint order), CoM (m, world), the raw contacts of the step and the
    external wrenches known at it (``sources``: pushes, grasps; :meth:`Scene.frame`).
    :attr:`contacts` and :attr:`external` are summed from them on first use (a recorder sums all
    its frames at once instead, ``RunRecorder.arrays``).
    """

    time: float
    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray
    tau: np.ndarray
    com: np.ndarray
    raw: contact_sums.RawContacts
    scene: "Scene" = field(repr=False)
    sources: dict[str, np.ndarray] = field(default_factory=dict)
    _contacts: Contacts | None = field(default=None, repr=False)

    @property
    def contacts(self) -> Contacts:
        """The contact sums of this frame (:meth:`Scene.contacts`)."""
        if self._contacts is None:
            arrays = self.scene.contact_arrays([self.raw])
            self._contacts = Contacts.from_arrays(arrays, 0, list(self.scene.object_geom))
        return self._contacts

    @property
    def external(self) -> dict[str, np.ndarray]:
        """What the environment applies to the robot besides the floor and the chair, per
        source (:meth:`Scene.external_arrays`), (9,) each.
        """
        return {name: wrench[0] for name, wrench in self.scene.external_arrays([self]).items()}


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


def load_robot(robot_yaml: str | Path) -> RobotModel:
    """The :class:`RobotModel` of a robot.yaml, parsed once per process (again when the file
    changes): a generator's runs share it. Scenes and controllers only read it (they copy the
    Pinocchio model before adding frames, and make their own data).
    """
    path = Path(robot_yaml).resolve()
    return _parsed_robot(path, path.stat().st_mtime_ns)


@lru_cache(maxsize=8)
def _parsed_robot(path: Path, mtime_ns: int) -> RobotModel:
    return RobotModel.from_config(path)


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
        self.robot = load_robot(robot_yaml)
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
        self.pair_tables = contact_sums.PairTables.build(
            self.geom_group, self.floor_geom, self.chair_geom, list(self.object_geom.values()))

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
        d = self.data
        return Frame(time=time, qpos=qpos, qvel=qvel, qacc=d.qacc.copy(),
                     tau=d.actuator_force.copy(), com=d.subtree_com[self.root_body].copy(),
                     raw=self.raw_contacts(), scene=self, sources=self.external_sources())

    def external_sources(self) -> dict[str, np.ndarray]:
        """The external wrenches (:meth:`external_arrays`) known at the current step, not from
        the contacts: ``push_<body>``, the :meth:`push` force at the body's CoM (where MuJoCo's
        ``xfrc_applied`` acts; zero outside the pulse). Scenes with other sources add theirs.
        """
        d = self.data
        return {f"push_{body}": np.concatenate([d.xfrc_applied[bid], d.xipos[bid]])
                for body, bid in self._pushed.items()}

    def external_arrays(self, frames: list[Frame],
                        arrays: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
        """What the environment applies to the robot besides the floor and the chair, per
        source, over ``frames``: (N, 9) [force (N), torque about the point (N m), point of
        application (m)], world axes. The frames' ``sources`` (:meth:`external_sources`) and, in
        scenes with objects, ``hand_left``/``hand_right``: the objects' contact forces on each
        hand about the mean contact point (the hand sphere's centre, the hand link origin, while
        it touches nothing). ``arrays``: the frames' :meth:`contact_arrays`, if already summed.
        """
        out = {name: np.array([f.sources[name] for f in frames]) for name in frames[0].sources}
        if self.objects:
            if arrays is None:
                arrays = self.contact_arrays([f.raw for f in frames])
            wrench = arrays["hand_object"].copy()
            untouched = np.isnan(wrench[..., 6:])
            wrench[..., 6:][untouched] = arrays["hand_pos"][untouched]
            for k, side in enumerate(SIDE_NAMES.values()):
                out[f"hand_{side}"] = wrench[:, k]
        return out

    # -- contacts ---------------------------------------------------------------------------
    def raw_contacts(self) -> contact_sums.RawContacts:
        """The current step's contacts as MuJoCo computed them (``contact_sums.RawContacts``)."""
        return contact_sums.RawContacts.capture(self.model, self.data, self.pair_tables,
                                                self.sensor_site, self._sole_geom,
                                                self._hand_geom)

    def contact_arrays(self, raws: list[contact_sums.RawContacts]) -> dict[str, np.ndarray]:
        """:func:`simulation.contact_sums.contact_arrays` of this scene's raw contacts."""
        return contact_sums.contact_arrays(raws, self.pair_tables)

    def contacts(self) -> Contacts:
        """The simulator's contact forces (mj_contactForce) summed per robot group and object,
        at the current step (``simulation.contact_sums``).
        """
        arrays = self.contact_arrays([self.raw_contacts()])
        return Contacts.from_arrays(arrays, 0, list(self.object_geom))

    # -- Pinocchio helpers ------------------------------------------------------------------
    def mujoco_com(self) -> np.ndarray:
        """CoM (m, world) of the robot subtree at the current MuJoCo state (after mj_forward)."""
        return self.data.subtree_com[self.root_body].copy()

    @property
    def robot_mass(self) -> float:
        """Total robot mass (kg) in MuJoCo."""
        return float(self.model.body_subtreemass[self.root_body])
