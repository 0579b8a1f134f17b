"""The one Pinocchio pass per frame that feeds every per-frame metric.

Per frame, ``pin.dccrba(model, data, q, v)`` gives the CoM c, the centroidal momentum matrix A_g,
its time derivative Ȧ_g (about the CoM, world axes) and the joint placements; the foot frames are
composed from their parent joints' placements. Momentum and its rate follow in vectorized form:
h_g = A_g v, ḣ_g = A_g a + Ȧ_g v, with ḣ_g.linear = m c̈ and ḣ_g.angular = L̇ (gravity not
included). The composite rotational inertia about the CoM follows from A_g's free-flyer columns
(base velocity in the base frame, rotation R = world_R_base): A_g[:3, :3] = m R and
A_g[3:, 3:6] = I_c R, so I_c = A_g[3:, 3:6] A_g[:3, :3]ᵀ / m.

The loop copies from arrays that view Pinocchio's data (A_g, Ȧ_g, c, the joints' rotations and
translations are updated in place by each call): no Python object is made per frame.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from pi_algorithms.dynamics.external_wrench import external_wrench_world
from pi_algorithms.ingest.base_motion import velocity_derivative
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
    (the body-frame spatial acceleration), by central differences over the whole run
    (``run.base_acc_from_velocity``, or ``base_motion.velocity_derivative`` of ``run.v``).
    """
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    if mode == "reference" or not run.base_acc_all_zero:
        return run.a, False
    derived = run.base_acc_from_velocity
    if derived is None:
        derived = velocity_derivative(run.time, run.v[:, :6])
    if derived is None:
        return run.a, False
    a = run.a.copy()
    a[:, :6] = derived
    return a, True


def progress_bar(frames: int):
    """A tqdm bar of the Pinocchio pass over ``frames`` frames on stderr; None for runs shorter
    than ``PROGRESS_MIN_FRAMES``.
    """
    if frames < PROGRESS_MIN_FRAMES:
        return None
    from tqdm import tqdm

    return tqdm(total=frames, unit="frame", desc="dynamics", file=sys.stderr)


def compute_frame_quantities(robot: RobotModel, run: RunData, mode: str = "physical",
                             progress: bool = False, bar=None) -> FrameQuantities:
    """Run the Pinocchio pass over all frames of ``run`` (see module docstring); ``progress``
    shows a tqdm bar on stderr (``progress_bar``), or ``bar`` (a tqdm bar the caller closes) is
    advanced by the frames of ``run``.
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
    joint_rotation = np.empty((len(joints), n, 3, 3))
    joint_position = np.empty((len(joints), n, 3))
    com = np.empty((n, 3))
    inertia = np.empty((n, 3, 3))
    momentum = np.empty((n, 6))
    rate = np.empty((n, 6))
    ag = np.empty((BLOCK, 6, nv))
    dag = np.empty((BLOCK, 6, nv))
    q_all, v_all = run.q, run.v
    mass = robot.model_mass
    dccrba = pin.dccrba
    dccrba(model, data, q_all[0], v_all[0])  # the views below are of arrays it fills
    ag_view, dag_view, com_view = data.Ag, data.dAg, data.com[0]
    joint_views = [(k, data.oMi[jid].rotation, data.oMi[jid].translation)
                   for k, jid in enumerate(joints)]
    own_bar = progress_bar(n) if progress and bar is None else None
    bar = own_bar or bar
    for start in range(0, n, BLOCK):
        stop = min(start + BLOCK, n)
        if bar is not None:
            bar.update(stop - start)
        for i in range(start, stop):
            dccrba(model, data, q_all[i], v_all[i])
            ag[i - start] = ag_view
            dag[i - start] = dag_view
            com[i] = com_view
            for k, rotation, translation in joint_views:
                joint_rotation[k, i] = rotation
                joint_position[k, i] = translation
        k = stop - start
        v_block, a_block = v_all[start:stop], acc[start:stop]
        momentum[start:stop] = np.einsum("nij,nj->ni", ag[:k], v_block)
        rate[start:stop] = (np.einsum("nij,nj->ni", ag[:k], a_block)
                            + np.einsum("nij,nj->ni", dag[:k], v_block))
        inertia[start:stop] = ag[:k, 3:, 3:6] @ ag[:k, :3, :3].transpose(0, 2, 1) / mass
    if own_bar is not None:
        own_bar.close()
    rotations, positions = {}, {}
    for key, fid in frames.items():
        k = joints.index(model.frames[fid].parentJoint)
        placement = model.frames[fid].placement
        rotations[key] = joint_rotation[k] @ placement.rotation
        positions[key] = joint_position[k] + joint_rotation[k] @ placement.translation
    external = None if ext is None else external_wrench_world(
        ext, {key[1]: (rotations[key], positions[key]) for key in frames if key[0] == "ext"})
    return FrameQuantities(
        com=com, com_vel=momentum[:, :3] / mass, com_acc=rate[:, :3] / mass,
        ang_mom=momentum[:, 3:].copy(), ang_mom_rate=rate[:, 3:].copy(), inertia_com=inertia,
        foot_rotation={s: rotations["foot", s] for s in SIDES},
        foot_position={s: positions["foot", s] for s in SIDES},
        wrench_rotation={s: rotations["wrench", s] for s in SIDES},
        wrench_position={s: positions["wrench", s] for s in SIDES},
        mass=mass, base_acc_differentiated=derived, external_wrench=external)
