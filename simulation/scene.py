"""MuJoCo scene built from the robot files (robot.yaml + URDF), with name-based maps to Pinocchio.

Frames and conventions (REFERENCE.md §5):

- World: z up, floor plane z = 0, gravity from robot.yaml.
- MuJoCo free joint: ``qpos = [p_world, quat_wxyz, joints(MuJoCo order)]``,
  ``qvel = [dp/dt in world axes, omega in base axes, joints]``.
- Pinocchio free flyer: ``q = [p_world, quat_xyzw, joints(Pinocchio order)]``,
  ``v = [R^T dp/dt, omega in base axes, joints]``; spatial acceleration
  ``a = [R^T d2p/dt2 - omega x (R^T dp/dt), domega/dt, joints]``.
- ``Scene.joint_names`` is the Pinocchio (= URDF, = pos.csv) order; actuator ``k`` drives
  ``joint_names[k]``, so ``data.ctrl`` is a torque vector in that order (N m).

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


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (n, 3) arrays (np.cross costs ~10x more on small arrays)."""
    return np.column_stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ]
    )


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
                              ctrllimited=True, ctrlrange=[-limit, limit])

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
    def apply_torques(self, tau: np.ndarray) -> np.ndarray:
        """Set joint torques (N m, Pinocchio joint order), clipped to the URDF effort limits;
        returns the clipped torques.
        """
        tau = clip_symmetric(tau, self.effort_limit)
        self.data.ctrl[:] = tau
        return tau

    def brake(self, tau: np.ndarray) -> np.ndarray:
        """Safety stop after a fall: joint torques ``tau`` (N m, Pinocchio order) clipped to the
        effort limits, as :meth:`apply_torques` (drives with dynamics of their own override it).
        """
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
            control()
            mujoco.mj_step(self.model, self.data, nstep=every)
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

        One membership table (:meth:`_contact_sums`) maps each contact's (robot group, other geom)
        pair to the sums it enters, so all sums are one matrix product.
        """
        m, d = self.model, self.data
        n = d.ncon
        con = d.contact
        local = np.zeros((n, 6))
        for i in range(n):
            mujoco.mj_contactForce(m, d, i, local[i])
        forces = (local[:, None, :3] @ con.frame[:n].reshape(n, 3, 3))[:, 0]  # world force on geom2
        geoms = con.geom[:n]
        group = self.geom_group[geoms]
        # force on the robot side of each contact (robot geom as geom2: as computed; else negated)
        robot_is_2 = group[:, 1] >= 0
        on_robot = forces * np.where(robot_is_2, 1.0, -1.0)[:, None]
        robot_group = np.where(robot_is_2, group[:, 1], group[:, 0])
        other = np.where(robot_is_2, geoms[:, 0], geoms[:, 1])
        membership = self._membership[robot_group + 1, self._geom_sum_class[other]]  # (n, K)
        sums = membership.T @ np.hstack([on_robot, _cross(con.pos[:n], on_robot)])  # (K, 6)
        foot_force = sums[:2, :3]  # moments about the world origin -> about the sensor sites
        foot_wrench = np.hstack([foot_force,
                                 sums[:2, 3:] - _cross(d.site_xpos[self.sensor_site], foot_force)])
        floor_force, floor_moment = sums[2, :3], sums[2, 3:]
        cop = (np.array([-floor_moment[1], floor_moment[0]]) / floor_force[2]
               if floor_force[2] > 1e-6 else np.full(2, np.nan))
        object_force = {name: -sums[6 + j, :3] for j, name in enumerate(self.object_geom)}
        on_sole = membership[:, :2] > 0  # (n, 2): contact of the left/right sole with the floor
        return Contacts(
            foot_wrench=foot_wrench,
            floor_force=floor_force,
            floor_moment=floor_moment,
            cop=cop,
            sensor_wrench=self.sensor_wrench(foot_wrench),
            chair_force=sums[3, :3],
            hand_force=sums[4:6, :3],
            object_force=object_force,
            hand_object=self._hand_object_wrenches(robot_group, other, con.pos[:n], on_robot),
            foot_points=on_sole.sum(axis=0),
            foot_slip=self._sole_slip(con.pos[:n], on_sole),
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
            points = pos[on_sole[:, k]]
            velocity = twist[3:] + _cross(
                np.broadcast_to(twist[:3], points.shape), points - self.data.geom_xpos[geom]
            )
            slip[k] = np.hypot(velocity[:, 0], velocity[:, 1]).max()
        return slip

    def _hand_object_wrenches(self, robot_group, other, pos, on_robot) -> np.ndarray:
        """(2, 9) per hand: the objects' contact force on it, its moment about the mean contact
        point, and that point (NaN without contact): the ``hand_*`` external wrenches.
        """
        out = np.zeros((2, 9))
        out[:, 6:] = np.nan
        cls = self._geom_sum_class[other]
        on_object = (cls >= 2) & (cls < 2 + len(self.object_geom))
        for k in range(2 if self.objects else 0):
            touch = on_object & (robot_group == 3 + k)
            if touch.any():
                point = pos[touch].mean(axis=0)
                out[k] = np.concatenate(
                    [
                        on_robot[touch].sum(axis=0),
                        _cross(pos[touch] - point, on_robot[touch]).sum(axis=0),
                        point,
                    ]
                )
        return out

    def _contact_sums(self) -> None:
        """Membership table of :meth:`contacts`: ``_membership[robot group + 1, class]`` (K,) is 1
        for each sum a contact enters, with the class of the other geom from
        ``_geom_sum_class`` (0 floor, 1 chair, 2 + j object j, 2 + len(objects) anything else).
        Sums (rows of K): 0/1 left/right sole on the floor, 2 any robot geom on the floor, 3 on
        the chair, 4/5 left/right hand on anything, 6 + j on object j.
        """
        n_obj = len(self.object_geom)
        classes = 3 + n_obj
        self._geom_sum_class = np.full(self.model.ngeom, classes - 1)
        self._geom_sum_class[self.floor_geom] = 0
        if self.chair_geom >= 0:
            self._geom_sum_class[self.chair_geom] = 1
        for j, geom in enumerate(self.object_geom.values()):
            self._geom_sum_class[geom] = 2 + j
        table = np.zeros((1 + len(ROBOT_GROUPS), classes, 6 + n_obj))  # row 0: no robot geom
        for g in range(len(ROBOT_GROUPS)):
            row = table[g + 1]
            if g < 2:
                row[0, g] = 1.0
            row[0, 2] = row[1, 3] = 1.0
            if g >= 3:
                row[:, 4 + g - 3] = 1.0
            for j in range(n_obj):
                row[2 + j, 6 + j] = 1.0
        self._membership = table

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
