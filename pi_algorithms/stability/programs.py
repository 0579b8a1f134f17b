"""Stability PI programs: ``run_pi wrench_cone_margin|lyapunov_margin <inputs...> <out_dir>``."""

from __future__ import annotations

from functools import partial

import numpy as np

from pi_algorithms.ingest.run import condition_number, condition_windows
from pi_algorithms.model import SIDES
from pi_algorithms.outputs import scalar, string
from pi_algorithms.pipeline import RunResult
from pi_algorithms.programs import write_result_pis
from pi_algorithms.registry import PIProgram
from pi_algorithms.scenarios.programs import KINEMATICS
from pi_algorithms.stability import lyapunov
from pi_algorithms.stability.contacts import ActiveContacts, active_contacts, foot_polygon
from pi_algorithms.stability.cop_bound import sagittal_alpha, trigger_energy
from pi_algorithms.stability.wrench_cone import ConeMargin, margin_over_frames


def contact_margin(result: RunResult) -> tuple[ConeMargin, ActiveContacts]:
    """Per-frame cone margin (``stability.wrench_cone.margin_over_frames``) of the active contacts
    of ``stability.contacts`` (feet, seat while the chair is loaded, declared hand contacts),
    holding the robot's gravito-inertial wrench minus the external wrench (measured in
    ext_wrench.csv, else a carried payload's load, ``stability.payload``); frames without contact
    (seated without robot.yaml ``chair_contact``, no contact force) get a NaN margin.
    """
    fq = result.quantities
    active = active_contacts(result)
    margin = margin_over_frames(fq.mass, fq.com, fq.com_acc, fq.ang_mom_rate, active.tracks,
                                result.robot.config.gravity, active.external)
    return margin, active


def wrench_cone_pis(result: RunResult) -> dict[str, dict]:
    """Contact-wrench-cone margin PIs over the frames ``contact_margin`` evaluates: min and mean of
    the margin min_i d_i (N) over the frames with a bounded one (a cone without faces: +inf), max of
    H = sum_i 1/d_i (1/N) over the frames inside, % of frames inside.
    """
    m, active = contact_margin(result)
    valid, bounded = ~np.isnan(m.margin), np.isfinite(m.margin)
    notes = [
        *active.notes,
        "wrench at the centroid of the contact corners",
        f"{int(valid.sum())} frames evaluated",
    ]
    if (valid & ~bounded).any():
        notes.append(
            f"{int((valid & ~bounded).sum())} frames whose contacts hold any wrench (unbounded "
            "margin, "
            "left out of the min and mean)"
        )
    finite_h = m.potential[valid & np.isfinite(m.potential)]
    return {
        "cwc_margin_min": scalar(
            float(np.min(m.margin[bounded])) if bounded.any() else np.nan, unit="N"
        ),
        "cwc_margin_mean": scalar(
            float(np.mean(m.margin[bounded])) if bounded.any() else np.nan, unit="N"
        ),
        "cwc_potential_max": scalar(
            float(np.max(finite_h)) if finite_h.size else np.nan, unit="1/N"
        ),
        "cwc_inside_pct": scalar(
            float(100.0 * np.mean(m.inside[valid])) if valid.any() else np.nan, unit="%"
        ),
        "cwc_notes": string("; ".join(notes)),
    }


def lyapunov_reference(result: RunResult, joint_speed: np.ndarray, kinetic: np.ndarray,
                       windows: np.ndarray) -> tuple[tuple[int, int] | None, str]:
    """Reference frame and last frame of its settled window (``stability.lyapunov``: condition.yaml
    ``equilibrium_time``, else the detected settled state before the first disturbance window), and
    how they were found.
    """
    run = result.run
    if "equilibrium_time" in run.condition:
        t_eq = condition_number(run, "equilibrium_time")
        eq = int(np.argmin(np.abs(run.time - t_eq)))
        return (
            eq,
            lyapunov.window_end(run.time, eq),
        ), f"condition.yaml equilibrium_time {t_eq:g} s"
    before = float(windows[:, 0].min()) if len(windows) else np.inf
    com_speed = np.linalg.norm(result.quantities.com_vel, axis=1)
    ref = lyapunov.settled_window(run.time, com_speed, joint_speed, kinetic, before)
    rule = (
        f"settled: the {'last' if len(windows) else 'first'} {lyapunov.SETTLED_WINDOW:g} s "
        f"{'before the first disturbance ' if len(windows) else ''}with CoM speed < "
        f"{lyapunov.SETTLED_COM_SPEED:g} m/s and joint and motor speeds < "
        f"{lyapunov.SETTLED_JOINT_SPEED:g} rad/s, "
        "its frame of least kinetic energy"
    )
    return ref, rule


def rigid_joints_energy(
    result: RunResult, compliant: np.ndarray, eq: int
) -> tuple[np.ndarray | float, str]:
    """V_R (N,) J of the joints not in ``compliant`` (indices into the robot's joints) about the
    reference frame ``eq`` (``lyapunov.rigid_energy``) when robot.yaml gives ``rigid_kp`` and
    ``joint_armature``, else 0; and a note for the status.
    """
    robot, run = result.robot, result.run
    c = robot.config.compliance
    if c.rigid_kp is None or c.joint_armature is None:
        return (
            0.0,
            "V_T of the compliant joints only (robot.yaml gives no rigid_kp and joint_armature)",
        )
    rigid = np.setdiff1d(np.arange(len(robot.joint_names)), compliant)
    q_r = run.q[:, robot.joint_q_indices[rigid]]
    energy = lyapunov.rigid_energy(
        q_r, run.v[:, 6:], q_r[eq], run.tau[eq, rigid], c.rigid_kp, c.joint_armature
    )
    return energy, (
        f"V_T with the {len(rigid)} rigid joints' PD energy (rigid_kp {c.rigid_kp:g} N m/rad) and "
        f"rotor inertia (joint_armature {c.joint_armature:g} kg m^2)"
    )


def lyapunov_pis(result: RunResult) -> dict[str, dict]:
    """Lyapunov margin PIs (``stability.lyapunov``) over the evaluated frames (from the reference
    on, outside the disturbance windows); frames off eq. 36's premise (``lyapunov.flat_contact``: a
    foot unloaded, tipping or sliding) count outside the CoP bound and are counted by cause; a
    ``lyapunov_status`` string says how, or why not when robot.yaml has no ``compliance`` section,
    the run lacks joint torques or no settled reference is found.
    """
    robot, run, fq = result.robot, result.run, result.quantities
    if robot.config.compliance is None:
        return {"lyapunov_status": string("not available: robot.yaml has no 'compliance' section")}
    if run.tau is None:
        return {
            "lyapunov_status": string(
                "not available: the run has no trq.csv (motor angles need it)"
            )
        }
    import pinocchio as pin  # here: ``pibench list-pis`` does not load Pinocchio

    c = robot.config.compliance
    idx = np.array([robot.joint_names.index(j) for j in c.joints])
    qi, vi = robot.joint_q_indices[idx], robot.joint_v_indices[idx]
    q, qd, tau = run.q[:, qi], run.v[:, vi], run.tau[:, idx]
    theta, theta_dot = lyapunov.motor_state(q, qd, tau, run.time, c.stiffness)
    model, data = robot.model, robot.model.createData()
    kinetic_links = np.array(
        [pin.computeKineticEnergy(model, data, run.q[k], run.v[k]) for k in range(run.n_frames)]
    )
    kinetic = kinetic_links + 0.5 * np.sum(c.motor_inertia * theta_dot**2, axis=1)
    windows = condition_windows(run, "disturbance_windows")
    joint_speed = np.maximum(
        np.abs(run.v[:, 6:]).max(axis=1, initial=0.0), np.abs(theta_dot).max(axis=1)
    )
    reference, how = lyapunov_reference(result, joint_speed, kinetic, windows)
    if reference is None:
        return {
            "lyapunov_status": string(
                f"not available: no settled state ({how}); give equilibrium_time in condition.yaml"
            )
        }
    eq, settled_end = reference
    if c.alpha is None:
        dofs = [robot.joint_q_indices[idx[list(dof)]] for dof in c.dofs]
        alpha = sagittal_alpha(model, run.q[eq], robot.foot_frames["l"], dofs)
        alpha_note = "alpha from the model (gravity Hessian at the reference, left foot fixed)"
    else:
        alpha, alpha_note = c.alpha, "alpha from robot.yaml"
    g = float(np.linalg.norm(robot.config.gravity))
    potential = fq.mass * g * fq.com[:, 2]
    v_t = lyapunov.closed_loop_energy(
        kinetic_links, theta_dot, q, theta, c, q[eq], tau[eq], potential, potential[eq]
    )
    rigid, energy_note = rigid_joints_energy(result, idx, eq)
    v_t = v_t + rigid
    drives = lyapunov.sagittal_model(c)
    k_bound = drives.cop_gain(alpha, fq.mass, g)
    if not np.isfinite(k_bound):
        return {
            "lyapunov_status": string(
                f"not available: lambda_min(T_D) = {drives.lambda_min:.1f} <= alpha "
                f"({alpha:.1f} N m/rad): the gains give no stability guarantee (eq. 35)"
            )
        }
    ankle_x = 0.5 * (fq.foot_position["l"][:, 0] + fq.foot_position["r"][:, 0])
    x_cop = result.table["cop_x"] - ankle_x
    polygons = np.vstack([fq.foot_points(s, foot_polygon(robot, s)[0])[eq] for s in SIDES])
    front, rear = polygons[:, 0].max() - ankle_x[eq], polygons[:, 0].min() - ankle_x[eq]
    x_d = float(x_cop[eq]) if np.isfinite(x_cop[eq]) else 0.0
    e_front = trigger_energy(front - x_d, k_bound)
    e_rear = trigger_energy(x_d - rear, k_bound)
    trigger = lyapunov.selected_trigger(x_cop - x_d, np.gradient(x_cop, run.time), e_front, e_rear)
    evaluated = (np.arange(run.n_frames) >= eq) & ~lyapunov.in_windows(run.time, windows)
    margin = (trigger - v_t)[evaluated]
    e_0 = float(np.max(np.abs(v_t[eq:settled_end + 1])))
    bound = k_bound * np.sqrt(np.maximum(v_t + e_0, 0.0))
    feet = lyapunov.flat_contact(
        {s: fq.foot_points(s, foot_polygon(robot, s)[0]) for s in SIDES},
        {s: np.column_stack([result.table[f"cop_{s}_{a}"] for a in "xy"]) for s in SIDES},
        eq,
    )
    within = (np.abs(x_cop - x_d) <= bound) & ~feet.violated  # False where the CoP is undefined too
    off = {
        name: int((getattr(feet, name) & evaluated).sum())
        for name in ("unloaded", "tipping", "sliding")
    }
    disturbed = int(
        (lyapunov.in_windows(run.time, windows) & (np.arange(run.n_frames) >= eq)).sum()
    )
    return {
        "lyapunov_status": string(
            f"ok: reference at {run.time[eq]:.3f} s ({how}); {energy_note}; {alpha_note}: "
            f"{alpha:.1f} N m/rad; model: "
            f"{drives.drive_matrix.shape[1]} DoFs, n_max {drives.n_max}, lambda_min(T_D) "
            f"{drives.lambda_min:.1f} N m/rad, "
            f"k {k_bound:.4g} m/sqrt(J); support x edges from the {foot_polygon(robot, 'l')[1]}; "
            f"{int(evaluated.sum())} frames evaluated ({eq} before the reference and {disturbed} "
            "in "
            f"condition.yaml disturbance_windows left out); CoP bound with E_0 {1e3 * e_0:.2f} mJ "
            "(settled window), "
            f"feet off eq. 36's flat double support in {int((feet.violated & evaluated).sum())} "
            "evaluated frames "
            f"(count outside the bound): {off['tipping']} tipping (a foot's CoP within "
            f"{1e3 * lyapunov.EDGE_TOLERANCE:g} mm of its sole's edge or its sole tilted > "
            f"{lyapunov.TILT_TOLERANCE:g} rad), "
            f"{off['sliding']} sliding (every sole corner > {1e3 * lyapunov.SLIP_TOLERANCE:g} mm "
            "from its reference "
            f"position), {off['unloaded']} with a foot unloaded"
        ),
        "lyapunov_energy_max": scalar(float(np.max(v_t[evaluated])), unit="J"),
        "lyapunov_energy_min": scalar(float(np.min(v_t[evaluated])), unit="J"),
        "lyapunov_trigger_energy_front": scalar(e_front, unit="J"),
        "lyapunov_trigger_energy_rear": scalar(e_rear, unit="J"),
        "lyapunov_margin_min": scalar(
            float(np.nanmin(margin)) if np.isfinite(margin).any() else np.nan, unit="J"
        ),
        "lyapunov_below_trigger_pct": scalar(float(100.0 * np.mean(~(margin <= 0))), unit="%"),
        "lyapunov_cop_within_bound_pct": scalar(
            float(100.0 * np.mean(within[evaluated])) if np.isfinite(x_cop).any() else np.nan,
            unit="%",
        ),
        "lyapunov_feet_tipping_frames": scalar(off["tipping"]),
        "lyapunov_feet_sliding_frames": scalar(off["sliding"]),
        "lyapunov_feet_unloaded_frames": scalar(off["unloaded"]),
    }


PI_PROGRAMS = [
    PIProgram(
        name="wrench_cone_margin",
        description="contact wrench cone of the feet, seat and hand contacts: face distances, "
        "margin min d_i, H = sum 1/d_i, % inside",
        required_inputs=KINEMATICS,
        optional_inputs=("trq", "ftl", "ftr", "ext_wrench", "chair", "condition", "urdf"),
        outputs=(
            "cwc_margin_min",
            "cwc_margin_mean",
            "cwc_potential_max",
            "cwc_inside_pct",
            "cwc_notes",
        ),
        run=partial(write_result_pis, wrench_cone_pis),
    ),
    PIProgram(
        name="lyapunov_margin",
        description="closed-loop energy V_T, front/rear trigger energies, margin and CoP bound "
        "(compliant robots)",
        required_inputs=KINEMATICS,
        optional_inputs=("trq", "ftl", "ftr", "ext_wrench", "condition", "urdf"),
        outputs=(
            "lyapunov_status",
            "lyapunov_energy_max",
            "lyapunov_energy_min",
            "lyapunov_trigger_energy_front",
            "lyapunov_trigger_energy_rear",
            "lyapunov_margin_min",
            "lyapunov_below_trigger_pct",
            "lyapunov_cop_within_bound_pct",
            "lyapunov_feet_tipping_frames",
            "lyapunov_feet_sliding_frames",
            "lyapunov_feet_unloaded_frames",
        ),
        run=partial(write_result_pis, lyapunov_pis),
    ),
]
