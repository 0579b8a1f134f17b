"""The one Pinocchio pass per frame that feeds every per-frame metric.

Per frame, ``pin.dccrba(model, data, q, v)`` gives the CoM c, the centroidal momentum matrix A_g,
its time derivative Ȧ_g and the centroidal composite inertia I_g (all about the CoM, world axes),
and the joint placements; the foot frames are composed from their parent joints' placements.
Momentum and its rate follow in vectorized form: h_g = A_g v, ḣ_g = A_g a + Ȧ_g v, with
ḣ_g.linear = m c̈ and ḣ_g.angular = L̇ (gravity not included).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from pi_algorithms.dynamics.external_wrench import external_wrench_world
from pi_algorithms.ingest.ext_wrench import WORLD
from pi_algorithms.ingest.run import RunData
from pi_algorithms.model import SIDES, RobotModel

MODES = ("physical", "reference")
#: frames per block of the vectorized momentum products (bounds memory at ~2 MB per block)
BLOCK = 512
#: runs shorter than this show no progress bar (they take well under a second; tqdm's import alone
#: is a tenth of one)
PROGRESS_MIN_FRAMES = 20_000


@dataclass
class FrameQuantities:
    """Per-frame whole-body quantities, world frame (z up), SI units, N frames.

    ``com``, ``com_vel``, ``com_acc``: (N, 3) m, m/s, m/s². ``ang_mom``: (N, 3) angular momentum
    about the CoM, kg·m²/s; ``ang_mom_rate``: (N, 3) its rate, N·m. ``inertia_com``: (N, 3, 3)
    composite rotational inertia about the CoM (world axes), kg·m². ``foot_rotation[side]``,
    ``foot_position[side]``: (N, 3, 3), (N, 3) placement of the foot frame; ``wrench_rotation``,
    ``wrench_position``: the same for the frame the F/T wrenches are expressed in. ``mass``: model
    mass, kg. ``base_acc_differentiated``: True when the base acceleration was taken as the time
    derivative of the base velocity (physical mode, acc.csv base columns all zero).
    ``external_wrench``: (N, 6) ``[f; tau_O]`` the total external wrench of ext_wrench.csv (N, N·m,
    world axes, moment about the world origin; ``dynamics.external_wrench``), None without that
    file.
    """

    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    ang_mom: np.ndarray
    ang_mom_rate: np.ndarray
    inertia_com: np.ndarray
    foot_rotation: dict[str, np.ndarray]
    foot_position: dict[str, np.ndarray]
    wrench_rotation: dict[str, np.ndarray]
    wrench_position: dict[str, np.ndarray]
    mass: float
    base_acc_differentiated: bool = False
    external_wrench: np.ndarray | None = None

    def foot_points(self, side: str, local: np.ndarray) -> np.ndarray:
        """World positions (N, K, 3), m, of the points ``local`` (K, 3), m, given in the foot frame
        of ``side``.
        """
        return self.foot_position[side][:, None, :] + local @ self.foot_rotation[side].transpose(
            0, 2, 1
        )


def base_acceleration(run: RunData, mode: str) -> tuple[np.ndarray, bool]:
    """Generalized acceleration used for the dynamics, and whether its base part was derived.

    Reference mode uses acc.csv as given (as the original tool). Physical mode does the same
    unless acc.csv's base columns are all zero while the base moves (EUROBENCH walking data,
    REFERENCE.md §3.3): then the base part is the time derivative of the free-flyer velocity
    (the body-frame spatial acceleration), by central differences.
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    moving = len(run.time) > 2 and np.ptp(run.v[:, :6], axis=0).max() > 0
    if mode == "reference" or not run.base_acc_all_zero or not moving:
        return run.a, False
    a = run.a.copy()
    a[:, :6] = np.gradient(run.v[:, :6], run.time, axis=0)
    return a, True


def _progress_bar(frames: int):
    from tqdm import tqdm

    return tqdm(total=frames, unit="frame", desc="dynamics", file=sys.stderr)


def compute_frame_quantities(robot: RobotModel, run: RunData, mode: str = "physical",
                             progress: bool = False) -> FrameQuantities:
    """Run the Pinocchio pass over all frames of ``run`` (see module docstring); ``progress``
    shows a tqdm bar on stderr (runs of at least ``PROGRESS_MIN_FRAMES`` frames).
    """
    import pinocchio as pin

    acc, derived = base_acceleration(run, mode)
    model, data = robot.model, robot.model.createData()
    n, nv = run.n_frames, robot.nv
    frames = {("foot", s): robot.foot_frames[s] for s in SIDES}
    frames.update({("wrench", s): robot.wrench_frames[s] for s in SIDES})
    ext = run.ext_wrench
    if ext is not None:
        frames.update(
            {("ext", name): model.getFrameId(name) for name in ext.frames if name != WORLD}
        )
    # frames are placed after the loop from their parent joints' placements (one copy per joint)
    joints = sorted({model.frames[fid].parentJoint for fid in frames.values()})
    joint_pose = np.empty((len(joints), n, 4, 4))
    com = np.empty((n, 3))
    inertia = np.empty((n, 3, 3))
    momentum = np.empty((n, 6))
    rate = np.empty((n, 6))
    ag = np.empty((BLOCK, 6, nv))
    dag = np.empty((BLOCK, 6, nv))
    q_all, v_all = run.q, run.v
    dccrba, omi, data_com = pin.dccrba, data.oMi, data.com
    bar = _progress_bar(n) if progress and n >= PROGRESS_MIN_FRAMES else None
    for start in range(0, n, BLOCK):
        stop = min(start + BLOCK, n)
        if bar is not None:
            bar.update(stop - start)
        for i in range(start, stop):
            dccrba(model, data, q_all[i], v_all[i])
            ag[i - start] = data.Ag
            dag[i - start] = data.dAg
            com[i] = data_com[0]
            inertia[i] = data.Ig.inertia
            for k, jid in enumerate(joints):
                joint_pose[k, i] = omi[jid].homogeneous
        k = stop - start
        v_block, a_block = v_all[start:stop], acc[start:stop]
        momentum[start:stop] = np.einsum("nij,nj->ni", ag[:k], v_block)
        rate[start:stop] = (np.einsum("nij,nj->ni", ag[:k], a_block)
                            + np.einsum("nij,nj->ni", dag[:k], v_block))
    if bar is not None:
        bar.close()
    poses = {key: joint_pose[joints.index(model.frames[fid].parentJoint)]
             @ model.frames[fid].placement.homogeneous for key, fid in frames.items()}
    rotations = {key: pose[:, :3, :3] for key, pose in poses.items()}
    positions = {key: pose[:, :3, 3] for key, pose in poses.items()}
    mass = robot.model_mass
    external = None if ext is None else external_wrench_world(
        ext, {key[1]: (rotations[key], positions[key]) for key in poses if key[0] == "ext"})
    return FrameQuantities(
        com=com, com_vel=momentum[:, :3] / mass, com_acc=rate[:, :3] / mass,
        ang_mom=momentum[:, 3:].copy(), ang_mom_rate=rate[:, 3:].copy(), inertia_com=inertia,
        foot_rotation={s: rotations["foot", s] for s in SIDES},
        foot_position={s: positions["foot", s] for s in SIDES},
        wrench_rotation={s: rotations["wrench", s] for s in SIDES},
        wrench_position={s: positions["wrench", s] for s in SIDES},
        mass=mass, base_acc_differentiated=derived, external_wrench=external)
