"""The one Pinocchio pass per frame that feeds every per-frame metric.

Per frame, ``pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)`` (forward
kinematics with velocities and accelerations, then one backward pass summing the bodies'
momenta and their rates) gives the CoM c, the centroidal momentum h_g and its rate ḣ_g (about
the CoM, world axes: h_g.linear = m ċ, h_g.angular = L, ḣ_g.linear = m c̈, ḣ_g.angular = L̇;
gravity not included) and the placement of every joint in the world, oMi.

The composite rotational inertia about the CoM (world axes) is summed over the bodies after the
loop, vectorized over frames, from the joint placements and the bodies' constant inertias
(``composite_inertia``): with A_j = [R_j | p_j − c] (3×4) the placement of joint j relative to
the CoM and K_j (4×4) the constant pseudo-inertia of its body in the joint frame, the second
moment of the mass about the CoM is P = Σ_j A_j K_j A_jᵀ and I_c = tr(P) E − P.

The loop copies from arrays that view Pinocchio's data (h_g, ḣ_g, c and, as one
(njoints, 4, 3) array, every joint placement: ``joint_placements_view``), which each call
updates in place: four copies and no Python object per frame.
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
#: frames per block of the vectorized inertia sums (bounds memory at ~0.4 MB per block)
BLOCK = 128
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

    def foot_points(self, side: str, local: np.ndarray, frames: int | slice = slice(None)
                    ) -> np.ndarray:
        """World positions (N, K, 3), m, of the points ``local`` (K, 3), m, given in the foot frame
        of ``side``, at the frames ``frames`` (all by default; one frame: (K, 3)).
        """
        position, rotation = self.foot_position[side][frames], self.foot_rotation[side][frames]
        return position[..., None, :] + local @ np.swapaxes(rotation, -1, -2)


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


def joint_placements_view(data) -> np.ndarray:
    """A read-only (njoints, 4, 3) array viewing the world placements oMi of every joint in
    ``data`` (updated in place by each kinematics call; ``data`` must outlive it):
    ``view[j, b, a]`` is R_j[a, b] for b < 3 (the rotation's columns) and p_j[a] for b = 3, so
    ``view[j]`` is A_jᵀ = [R_j | p_j]ᵀ.

    Pinocchio keeps ``data.oMi`` as one contiguous vector of SE3 (a column-major rotation then
    the translation, 12 float64); the view is built from the addresses of its first two entries
    and checked entry by entry against the bindings' own arrays: call it after a kinematics call
    (``RuntimeError`` where a Pinocchio build lays them out otherwise).
    """
    first, second = data.oMi[0].rotation, data.oMi[1].rotation
    step = first.itemsize
    if first.flags.owndata or second.flags.owndata or (
            second.ctypes.data - first.ctypes.data < 12 * step):
        raise RuntimeError("this Pinocchio build's data.oMi[j].rotation is not a view of data")
    view = np.lib.stride_tricks.as_strided(
        first, shape=(len(data.oMi), 4, 3),
        strides=(second.ctypes.data - first.ctypes.data, 3 * step, step), writeable=False)
    for j, placement in enumerate(data.oMi):
        if not (np.array_equal(view[j, :3].T, placement.rotation)
                and np.array_equal(view[j, 3], placement.translation)):
            raise RuntimeError("this Pinocchio build does not store data.oMi as contiguous "
                               f"(rotation, translation) pairs (joint {j} differs)")
    return view


def pseudo_inertias(model) -> np.ndarray:
    """(njoints, 4, 4) constant pseudo-inertia K_j of the body of each joint, in its joint frame
    (kg, kg·m, kg·m²): [[Σ + m l lᵀ, m l], [m lᵀ, m]] with m the mass, l the CoM in the joint
    frame and Σ = tr(I)/2 E − I the second moment about the body's CoM of its rotational inertia
    I (so that ∫ x xᵀ dm over the body = A K Aᵀ for x in the frame of A = [R | p]).
    """
    out = np.zeros((len(model.inertias), 4, 4))
    for j, body in enumerate(model.inertias):
        lever, inertia = np.asarray(body.lever), np.asarray(body.inertia)
        out[j, :3, :3] = (np.trace(inertia) / 2 * np.eye(3) - inertia
                          + body.mass * np.outer(lever, lever))
        out[j, :3, 3] = out[j, 3, :3] = body.mass * lever
        out[j, 3, 3] = body.mass
    return out


def composite_inertia(placements: np.ndarray, com: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """(N, 3, 3) whole-body rotational inertia about the CoM, world axes, kg·m².

    ``placements``: (N, njoints, 4, 3) per frame the A_jᵀ of ``joint_placements_view`` (world);
    ``com``: (N, 3) CoM, m; ``weights``: (njoints, 12, 12) the Kronecker products K_j ⊗ E of the
    ``pseudo_inertias`` with the 3×3 identity. P = Σ_j A'_j K_j A'_jᵀ with A'_j = [R_j | p_j − c]
    is the second moment of the mass about the CoM; I_c = tr(P) E − P. K_j A'_jᵀ is one matrix
    product per joint over all frames (the 12 values of A'_jᵀ times K_j ⊗ E, symmetric), P one
    (3 × 4 njoints)(4 njoints × 3) product per frame.
    """
    n, joints = placements.shape[:2]
    centred = placements.copy()
    for axis in range(3):  # per axis: numpy's broadcast over a last axis of 3 is slow
        centred[:, :, 3, axis] -= com[:, axis, None]
    flat = centred.reshape(n, joints, 12)
    weighted = np.empty_like(flat)
    np.matmul(flat.transpose(1, 0, 2), weights, out=weighted.transpose(1, 0, 2))
    moment = np.matmul(centred.reshape(n, 4 * joints, 3).transpose(0, 2, 1),
                       weighted.reshape(n, 4 * joints, 3))
    inertia = -moment
    trace = np.trace(moment, axis1=1, axis2=2)
    for axis in range(3):
        inertia[:, axis, axis] += trace
    return inertia


def compute_frame_quantities(robot: RobotModel, run: RunData, mode: str = "physical",
                             progress: bool = False, bar=None) -> FrameQuantities:
    """Run the Pinocchio pass over all frames of ``run`` (see module docstring); ``progress``
    shows a tqdm bar on stderr (``progress_bar``), or ``bar`` (a tqdm bar the caller closes) is
    advanced by the frames of ``run``.
    """
    import pinocchio as pin

    acc, derived = base_acceleration(run, mode)
    model, data = robot.model, robot.model.createData()
    n = run.n_frames
    frames = {("foot", s): robot.foot_frames[s] for s in SIDES}
    frames.update({("wrench", s): robot.wrench_frames[s] for s in SIDES})
    ext = run.ext_wrench
    if ext is not None:
        frames.update(
            {("ext", name): model.getFrameId(name) for name in ext.frames if name != WORLD}
        )
    # frames are placed after the loop from their parent joints' placements
    joints = sorted({model.frames[fid].parentJoint for fid in frames.values()})
    joint_rotation = np.empty((len(joints), n, 3, 3))
    joint_position = np.empty((len(joints), n, 3))
    com = np.empty((n, 3))
    inertia = np.empty((n, 3, 3))
    momentum = np.empty((n, 6))
    rate = np.empty((n, 6))
    weights = np.kron(pseudo_inertias(model), np.eye(3))
    placements = np.empty((BLOCK, model.njoints, 4, 3))
    q_all, v_all = run.q, run.v
    mass = robot.model_mass
    centroidal = pin.computeCentroidalMomentumTimeVariation
    centroidal(model, data, q_all[0], v_all[0], acc[0])  # the views below are of arrays it fills
    momentum_view, rate_view, com_view = data.hg.vector, data.dhg.vector, data.com[0]
    placement_view = joint_placements_view(data)
    own_bar = progress_bar(n) if progress and bar is None else None
    bar = own_bar or bar
    for start in range(0, n, BLOCK):
        stop = min(start + BLOCK, n)
        if bar is not None:
            bar.update(stop - start)
        for i in range(start, stop):
            centroidal(model, data, q_all[i], v_all[i], acc[i])
            momentum[i] = momentum_view
            rate[i] = rate_view
            com[i] = com_view
            placements[i - start] = placement_view
        block = placements[: stop - start]
        joint_rotation[:, start:stop] = block[:, joints, :3].transpose(1, 0, 3, 2)
        joint_position[:, start:stop] = block[:, joints, 3].transpose(1, 0, 2)
        inertia[start:stop] = composite_inertia(block, com[start:stop], weights)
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
