"""Write simulated runs as folders of the unified format, plus the simulator's ground truth.

A run folder holds (all CSV ``;``-separated, header row, ``time`` in s from the run start):

- ``pos.csv``, ``vel.csv``, ``acc.csv``: ``time``, the 6 base columns of robot.yaml (translation of
  the base origin in world, m; Euler angles in ``base_rotation_order``, rad) and one column per
  joint (rad). vel/acc hold the time derivatives of the same coordinates: world linear velocity
  and acceleration of the base origin and Euler-angle RATES (the inverse of the conversion in
  ``pi_algorithms.ingest.base_motion``), so ``read_run`` recovers the simulator's free-flyer state.
- ``trq.csv``: joint torques applied by the actuators (N m, after the effort limits); the base
  columns are 0 (no actuator acts on the floating base).
- ``ftl.csv``, ``ftr.csv``: foot F/T readings ``force_x..torque_z`` (N, N m): the wrench the floor
  applies to the foot, in the sensor frame the PI core uses (robot.yaml ``sole_frame_*``, z up,
  origin ``ft_sensor_height`` above the sole), about its origin.
- ``chair.csv`` (when the scene has a chair): ``time;force_z``, vertical force (N) the chair
  carries, on the kinematic clock.
- ``ground_truth.csv``: ``time, cop_x, cop_y`` (CoP of all floor contacts on z = 0, m, world),
  ``floor_f{x,y,z}`` (N), per foot ``{l,r}foot_f{x,y,z}, {l,r}foot_m{x,y,z}`` (floor-on-foot
  wrench, world axes, moment about the F/T sensor origin), ``{l,r}foot_contacts`` (number of
  the simulator's contact points between the sole box and the floor: 4 flat, 1-2 tipping on an
  edge or corner, 0 lifted) and ``{l,r}foot_slip`` (largest horizontal speed of those points, m/s:
  sliding), ``chair_f{x,y,z}`` (chair on robot),
  ``{l,r}hand_f{x,y,z}`` (objects on the hands; scenes with objects only), ``com_{x,y,z}`` (MuJoCo
  subtree CoM, m), then any scenario extras (e.g. controller energy).
- ``ext_wrench.csv`` (when something besides the floor and the chair acts on the robot: a push,
  objects on the hands, a carried payload): ``time;source;frame;force_x;force_y;force_z;torque_x;
  torque_y;torque_z;point_x;point_y;point_z``, one row per source per frame, every source at every
  frame (zeros outside its window), ``frame`` = ``world``: the force (N) the environment applies ON
  the robot, its torque (N m) about the point of application (m), from the simulator
  (``Scene.external_arrays``: ``xfrc_applied``, contact and constraint forces). Sources that are
  zero throughout are left out.
- ``condition.yaml``: the controlled variables and outcome given by the scenario; every time in
  it (s) is on the data clock of the CSV files (0 = the first recorded frame, after the robot
  has settled into its contacts, ``Scene.settle``);
- ``robot.yaml`` (plus ``Scene.robot_yaml_extra`` and the ``contacts:`` section of
  :func:`contacts_section`, keys of the source robot.yaml they redefine replaced) + the URDF,
  copied (``copy_robot``).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import mujoco
import numpy as np
import yaml
from scipy.spatial.transform import Rotation

from pi_algorithms.ingest.base_motion import axis_rotation
from pi_algorithms.model import SIDE_NAMES, SIDES
from simulation.scene import Frame, Scene

_AXES = "xyz"
CSV_FORMAT = "%.6g"
WRENCH_COLUMNS = ("force_x", "force_y", "force_z", "torque_x", "torque_y", "torque_z")
EXT_WRENCH_COLUMNS = ("time", "source", "frame", *WRENCH_COLUMNS, "point_x", "point_y", "point_z")


def _unit(axis: str) -> np.ndarray:
    return np.eye(3)[_AXES.index(axis)]


def euler_coordinates(q: np.ndarray, v: np.ndarray, a: np.ndarray, order: str = "zyx"):
    """Free-flyer (q, v, a) -> base columns of pos/vel/acc.csv, each (N, 6).

    Inverse of ``pi_algorithms.ingest.base_motion.base_velocity_acceleration``. With
    R = R_a(θa) R_b(θb) R_c(θc) (intrinsic ``order`` = abc), ω = E θ̇ where
    E = [R_cᵀ R_bᵀ e_a, R_cᵀ e_b, e_c]; and E θ̈ = ω̇ − R_cᵀ(w2 × e_b θ̇b) − ω × e_c θ̇c with
    w2 = R_bᵀ e_a θ̇a + e_b θ̇b. Translation rates: ṗ = R v_lin, p̈ = R (a_lin + ω × v_lin).

    Args:
        q: (N, 7) [p (m, world), quaternion xyzw].
        v: (N, 6) [Rᵀṗ, ω] (base frame).
        a: (N, 6) spatial acceleration [Rᵀp̈ − ω × Rᵀṗ, ω̇] (base frame).
        order: the intrinsic Euler axis order abc of the pos.csv angles, e.g. ``"zyx"``.

    Returns:
        (pos, vel, acc) base columns: [p, θa, θb, θc] and their first / second time derivatives
        (m, rad; m/s, rad/s; m/s², rad/s²).
    """
    a_ax, b_ax, c_ax = order
    rot = Rotation.from_quat(q[:, 3:7])
    angles = rot.as_euler(order.upper())
    rot_b = axis_rotation(b_ax, angles[:, 1])
    rot_c = axis_rotation(c_ax, angles[:, 2])
    e_a, e_b, e_c = _unit(a_ax), _unit(b_ax), _unit(c_ax)
    rc_t = rot_c.transpose(0, 2, 1)
    rb_t_ea = rot_b.transpose(0, 2, 1) @ e_a
    col_a = np.einsum("nij,nj->ni", rc_t, rb_t_ea)
    col_b = rc_t @ e_b
    jac = np.stack([col_a, col_b, np.broadcast_to(e_c, col_a.shape)], axis=2)  # (N, 3, 3)
    omega, domega = v[:, 3:6], a[:, 3:6]
    rates = np.linalg.solve(jac, omega[:, :, None])[:, :, 0]
    w2 = rb_t_ea * rates[:, :1] + e_b * rates[:, 1:2]
    bias = (np.einsum("nij,nj->ni", rc_t, np.cross(w2, e_b * rates[:, 1:2]))
            + np.cross(omega, e_c * rates[:, 2:3]))
    accels = np.linalg.solve(jac, (domega - bias)[:, :, None])[:, :, 0]
    lin_vel = rot.apply(v[:, :3])
    lin_acc = rot.apply(a[:, :3] + np.cross(omega, v[:, :3]))
    return (np.hstack([q[:, :3], angles]), np.hstack([lin_vel, rates]),
            np.hstack([lin_acc, accels]))


class RunRecorder:
    """Collects :class:`~simulation.scene.Frame` snapshots of a scene and writes a run folder.

    Usage: ``rec = RunRecorder(scene)``; after each output step ``rec.record(scene.frame(),
    energy=...)``; finally ``rec.write(run_dir, condition)``. Extras are float columns appended
    to ground_truth.csv (same keys at every record).
    """

    def __init__(self, scene: Scene):
        self.scene = scene
        self.frames: list[Frame] = []
        self.extras: dict[str, list[float]] = {}
        self._arrays: dict[str, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.frames)

    def record(self, frame: Frame, **extra: float) -> None:
        """Append one frame and its scenario ``extra`` columns (floats)."""
        self.frames.append(frame)
        self._arrays = None
        for key, value in extra.items():
            self.extras.setdefault(key, []).append(float(value))

    def arrays(self) -> dict[str, np.ndarray]:
        """Stacked records: time (N,), q/v/a (Pinocchio), tau (N, nj), com (N, 3), the contact
        sums of every frame (``Scene.contact_arrays``: the fields of
        :class:`~simulation.scene.Contacts` stacked along axis 0, all frames at once) and the
        external wrenches ``external`` (source -> (N, 9), ``Scene.external_arrays``).
        """
        if self._arrays is not None:
            return self._arrays
        frames, scene = self.frames, self.scene
        q, v, a = scene.state_to_pinocchio(np.array([f.qpos for f in frames]),
                                           np.array([f.qvel for f in frames]),
                                           np.array([f.qacc for f in frames]))
        out = {"time": np.array([f.time for f in frames]), "q": q, "v": v, "a": a,
               "tau": np.array([f.tau for f in frames]), "com": np.array([f.com for f in frames])}
        out.update(scene.contact_arrays([f.raw for f in frames]))
        out["external"] = scene.external_arrays(frames, out)
        self._arrays = out
        return out

    def write(self, run_dir: str | Path, condition: dict, copy_robot: bool = True) -> Path:
        """Write the run folder (see module docstring) and return its path."""
        run_dir = Path(run_dir)
        run_dir.mkdir(parents=True, exist_ok=True)
        scene, rec = self.scene, self.arrays()
        time = rec["time"] - rec["time"][0]
        cfg = scene.config
        columns = ["time", *cfg.base_columns, *scene.joint_names]
        base_pos, base_vel, base_acc = euler_coordinates(rec["q"][:, :7], rec["v"][:, :6],
                                                         rec["a"][:, :6], cfg.base_rotation_order)
        nj = len(scene.joint_names)
        tables = {
            "pos": np.hstack([base_pos, rec["q"][:, 7:]]),
            "vel": np.hstack([base_vel, rec["v"][:, 6:]]),
            "acc": np.hstack([base_acc, rec["a"][:, 6:]]),
            "trq": np.hstack([np.zeros((len(time), 6)), rec["tau"][:, :nj]]),
        }
        for name, values in tables.items():
            _write_csv(run_dir / f"{name}.csv", columns, time, values)
        for k, name in enumerate(("ftl", "ftr")):
            _write_csv(run_dir / f"{name}.csv", ["time", *WRENCH_COLUMNS], time,
                       rec["sensor_wrench"][:, k])
        if scene.chair is not None:
            _write_csv(run_dir / "chair.csv", ["time", "force_z"], time,
                       rec["chair_force"][:, 2:3])
        _write_ext_wrench(run_dir / "ext_wrench.csv", time, rec["external"])
        truth_cols, truth = _ground_truth(rec, hands=bool(scene.objects))
        for key, values in self.extras.items():
            truth_cols.append(key)
            truth.append(np.asarray(values)[:, None])
        _write_csv(run_dir / "ground_truth.csv", ["time", *truth_cols], time, np.hstack(truth))
        (run_dir / "condition.yaml").write_text(yaml.safe_dump(_plain(condition), sort_keys=False))
        if copy_robot:
            copy_robot_files(scene, run_dir)
        return run_dir


def _write_ext_wrench(path: Path, time: np.ndarray, external: dict[str, np.ndarray]) -> None:
    """ext_wrench.csv (module docstring) from the external wrenches (source -> (N, 9)); nothing
    when no source is ever non-zero.
    """
    sources = [s for s, wrench in external.items() if np.any(wrench[:, :6] != 0)]
    if not sources:
        return
    values = np.stack([external[s] for s in sources], axis=1)  # (N, S, 9)
    n, k = values.shape[:2]
    rows = np.empty((n * k, 11), dtype=object)  # time, source, the 9 values
    rows[:, 0] = np.repeat(time, k)
    rows[:, 1] = np.tile(sources, n)
    rows[:, 2:] = values.reshape(n * k, 9)
    # one formatting operation for the whole table (pandas formats value by value)
    row = ";".join(["%.6f", "%s", "world", *[CSV_FORMAT] * 9]) + "\n"
    path.write_text(";".join(EXT_WRENCH_COLUMNS) + "\n" + (row * len(rows)) % tuple(rows.ravel()))


def contacts_section(scene: Scene) -> str:
    """robot.yaml ``contacts:`` (YAML text): the contact geometry and friction the scene simulates.

    ``foot_l``/``foot_r``: the bottom face of each sole box (the full sole, ``scene.sole_box``) in
    the foot link frame, and the friction MuJoCo uses with the floor; ``chair`` (scenes with a
    chair): the friction of the thigh-seat pair; ``hands`` (scenes whose objects collide with the
    hands): the friction of the hand-object pairs. MuJoCo's friction of a pair is the larger of
    the two geoms' sliding friction; its pyramidal cone, |f_t1| + |f_t2| <= mu f_n, lies inside the
    PI's pyramid |f_x|, |f_y| <= mu f_z of the same mu.
    """
    m = scene.model
    mu = m.geom_friction[:, 0]
    floor = scene.floor_geom
    lines = [
        "",
        "# Contacts simulated by MuJoCo (simulation/dataset_writer.py, contacts_section): sole",
        "# polygons in the foot link frame (m), friction of each pair (MuJoCo: the larger geom "
        "value).",
        "contacts:",
    ]
    for side, key in zip(SIDE_NAMES.values(), ("foot_l", "foot_r"), strict=True):
        g = m.geom(f"{side}_sole").id
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, m.geom_quat[g])
        half = m.geom_size[g]
        corners = [m.geom_pos[g] + rot.reshape(3, 3) @ (half * [sx, sy, 1.0])
                   for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        polygon = ", ".join("[" + ", ".join(f"{x:.6f}" for x in c) + "]" for c in corners)
        lines.append(f"  {key}: {{polygon: [{polygon}], friction: {float(max(mu[g], mu[floor]))}}}")
    thighs = np.flatnonzero(scene.geom_group == 2)
    if scene.chair is not None:
        lines.append(f"  chair: {{friction: {float(max(mu[scene.chair_geom], *mu[thighs]))}}}")
    hands = np.flatnonzero(scene.geom_group >= 3)
    touching = [
        g
        for g in scene.object_geom.values()
        if any(
            m.geom_contype[g] & m.geom_conaffinity[h] or m.geom_contype[h] & m.geom_conaffinity[g]
            for h in hands
        )
    ]
    if touching:
        lines.append(f"  hands: {{friction: {float(max(*mu[touching], *mu[hands]))}}}")
    return "\n".join(lines) + "\n"


def robot_yaml_text(scene: Scene) -> str:
    """The robot.yaml written with the data: the scene's source robot.yaml, then
    ``scene.robot_yaml_extra`` and :func:`contacts_section`; a top-level key of the source that they
    define again is removed from it (with the comment lines right above it).
    """
    extra = scene.robot_yaml_extra + contacts_section(scene)
    text = scene.robot_yaml.read_text()
    for key in re.findall(r"^(\w+):", extra, flags=re.M):
        text = re.sub(rf"(?m)(^#.*\n)*^{key}:.*\n(^[ \t]+.*\n)*", "", text)
    return text.rstrip("\n") + "\n" + extra


def copy_robot_files(scene: Scene, folder: str | Path) -> None:
    """Write robot.yaml (:func:`robot_yaml_text`) and copy its URDF into ``folder`` (an experiment
    or run folder). Each file is written under a temporary name and renamed, so that parallel runs
    of one experiment, which all write the same files, never leave a partial one.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    _write_atomically(folder / scene.robot_yaml.name, robot_yaml_text(scene).encode())
    _write_atomically(folder / scene.urdf.name, scene.urdf.read_bytes())


def _write_atomically(path: Path, content: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(content)
    os.replace(tmp, path)


def _ground_truth(rec: dict[str, np.ndarray], hands: bool):
    cols = ["cop_x", "cop_y", "floor_fx", "floor_fy", "floor_fz"]
    parts = [rec["cop"], rec["floor_force"]]
    for k, side in enumerate(SIDES):
        cols += [f"{side}foot_{c}" for c in ("fx", "fy", "fz", "mx", "my", "mz")]
        parts.append(rec["foot_wrench"][:, k])
    for k, side in enumerate(SIDES):
        cols += [f"{side}foot_contacts", f"{side}foot_slip"]
        parts += [rec["foot_points"][:, k:k + 1], rec["foot_slip"][:, k:k + 1]]
    cols += ["chair_fx", "chair_fy", "chair_fz"]
    parts.append(rec["chair_force"])
    for k, side in enumerate(SIDES if hands else ()):
        cols += [f"{side}hand_{c}" for c in ("fx", "fy", "fz")]
        parts.append(rec["hand_force"][:, k])
    cols += ["com_x", "com_y", "com_z"]
    parts.append(rec["com"])
    return cols, parts


def _write_csv(path: Path, columns: list[str], time: np.ndarray, values: np.ndarray) -> None:
    """``;``-separated table: the header, then per row the time (``%.6f``) and the values
    (:data:`CSV_FORMAT`), formatted in one operation for the whole table (the same text as
    ``np.savetxt``, which formats row by row: ~6x slower on a run's 200-300 rows).
    """
    table = np.hstack([time[:, None], values])
    row = ";".join(["%.6f"] + [CSV_FORMAT] * values.shape[1]) + "\n"
    path.write_text(";".join(columns) + "\n" + (row * len(table)) % tuple(table.ravel().tolist()))


def _plain(value):
    """Numpy scalars/arrays -> plain Python for yaml.safe_dump."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value
