"""Stability PI programs: ``run_pi wrench_cone_margin|lyapunov_margin <inputs...> <out_dir>``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from pi_algorithms.errors import InputError
from pi_algorithms.model import SIDES, RobotModel
from pi_algorithms.outputs import scalar, string
from pi_algorithms.pipeline import RunResult, compute_run
from pi_algorithms.registry import PIProgram
from pi_algorithms.scenarios.programs import KINEMATICS, load_run, write_pis
from pi_algorithms.stability import lyapunov
from pi_algorithms.stability.wrench_cone import Contact, margin_over_frames

#: friction-pyramid coefficient when robot.yaml has no ``friction``
DEFAULT_FRICTION = 0.7
#: the chair carries load while its force exceeds this share of the robot's weight
CHAIR_LOADED = 0.05


def _friction(robot: RobotModel) -> tuple[float, str]:
    value = robot.config.friction
    if value is None:
        return DEFAULT_FRICTION, f"friction {DEFAULT_FRICTION} (default: robot.yaml has no 'friction')"
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
        raise InputError(f"expected a positive number, got {value!r}", file=robot.config.path, key="friction")
    return float(value), f"friction {float(value)} (robot.yaml)"


def foot_contacts(result: RunResult, friction: float) -> list[list[Contact]]:
    """Per frame, the usable sole polygons (world) of the feet in contact as flat contacts."""
    fq, table = result.quantities, result.metrics
    placed = {s: fq.foot_position[s][:, None, :] + np.einsum("nij,kj->nki", fq.foot_rotation[s],
                                                              result.robot.bos_polygons[s]) for s in SIDES}
    contact = {s: table[f"contact_{s}"].to_numpy() > 0 for s in SIDES}
    return [[Contact.polygon(placed[s][k], friction) for s in SIDES if contact[s][k]]
            for k in range(result.run.n_frames)]


def wrench_cone_pis(result: RunResult) -> dict[str, dict]:
    """Contact-wrench-cone margin PIs of the feet (``stability.wrench_cone``).

    Frames where a chair carries load (> 5 % of the weight, or before the chair recording ends
    loaded) are left out: the chair contact location is not part of the unified format.
    """
    robot, run, fq = result.robot, result.run, result.quantities
    mu, note = _friction(robot)
    contacts = foot_contacts(result, mu)
    notes = [note, "wrench at the centroid of the sole corners"]
    if run.chair_force is not None:
        weight = robot.config.mass * float(np.linalg.norm(robot.config.gravity))
        loaded = np.flatnonzero(np.nan_to_num(run.chair_force, nan=0.0) > CHAIR_LOADED * weight)
        last = int(loaded[-1]) + 1 if len(loaded) else 0
        contacts[:last] = [[] for _ in range(last)]
        notes.append(f"{last} seated frames (chair loaded) left out")
    m = margin_over_frames(fq.mass, fq.com, fq.com_acc, fq.ang_mom_rate, contacts, robot.config.gravity)
    valid = np.isfinite(m.margin)
    finite_h = m.potential[valid & np.isfinite(m.potential)]
    return {
        "cwc_margin_min": scalar(float(np.min(m.margin[valid])) if valid.any() else np.nan, unit="N"),
        "cwc_margin_mean": scalar(float(np.mean(m.margin[valid])) if valid.any() else np.nan, unit="N"),
        "cwc_potential_max": scalar(float(np.max(finite_h)) if finite_h.size else np.nan, unit="1/N"),
        "cwc_inside_pct": scalar(float(100.0 * np.mean(m.inside[valid])) if valid.any() else np.nan, unit="%"),
        "cwc_notes": string("; ".join(notes)),
    }


def run_wrench_cone(inputs: dict[str, Path], out_dir: Path) -> None:
    robot, run = load_run(inputs)
    write_pis(wrench_cone_pis(compute_run(robot, run)), out_dir)


def lyapunov_pis(result: RunResult) -> dict[str, dict]:
    """Lyapunov margin PIs (``stability.lyapunov``); a ``lyapunov_status`` string says why not when
    robot.yaml has no ``compliance`` section or the run lacks joint torques."""
    robot, run, fq = result.robot, result.run, result.quantities
    if robot.config.compliance is None:
        return {"lyapunov_status": string("not available: robot.yaml has no 'compliance' section")}
    if run.tau is None:
        return {"lyapunov_status": string("not available: the run has no trq.csv (motor angles need it)")}
    c = lyapunov.parse_compliance(robot.config.compliance, robot.joint_names, robot.config.path)
    idx = np.array([robot.joint_names.index(j) for j in c.joints])
    qi, vi = robot.joint_q_indices[idx], robot.joint_v_indices[idx]
    q, qd, tau = run.q[:, qi], run.v[:, vi], run.tau[:, idx]
    theta, theta_dot = lyapunov.motor_state(q, qd, tau, run.time, c.stiffness)
    q_d = c.q_desired if c.q_desired is not None else q[0]
    config_d = run.q[0].copy()
    config_d[qi] = q_d
    model, data = robot.model, robot.model.createData()
    g_d = pin.computeGeneralizedGravity(model, data, config_d)[vi]
    alpha = c.alpha if c.alpha is not None else float(np.linalg.norm(
        pin.computeGeneralizedGravityDerivatives(model, data, config_d)[np.ix_(vi, vi)], 2))
    g = float(np.linalg.norm(robot.config.gravity))
    com_d = pin.centerOfMass(model, data, config_d)
    kinetic = np.array([pin.computeKineticEnergy(model, data, run.q[k], run.v[k]) for k in range(run.n_frames)])
    v_t = lyapunov.closed_loop_energy(kinetic, theta_dot, q, theta, c, q_d, g_d,
                                      fq.mass * g * fq.com[:, 2], fq.mass * g * com_d[2])
    k_bound = lyapunov.cop_bound_coefficient(c, alpha, fq.mass, g)
    if not np.isfinite(k_bound):
        return {"lyapunov_status": string(f"not available: lambda_min(T_D) <= alpha ({alpha:.1f} N m/rad): "
                                          "the gains give no stability guarantee (eq. 35)")}
    ankle_x = 0.5 * (fq.foot_position["l"][:, 0] + fq.foot_position["r"][:, 0])
    x_cop = result.metrics["cop_x"].to_numpy() - ankle_x
    polygons = np.vstack([fq.foot_position[s][0] + robot.bos_polygons[s] @ fq.foot_rotation[s][0].T for s in SIDES])
    front, rear = polygons[:, 0].max() - ankle_x[0], polygons[:, 0].min() - ankle_x[0]
    x_d = float(x_cop[0]) if np.isfinite(x_cop[0]) else 0.0
    e_front = lyapunov.trigger_energy(front - x_d, k_bound)
    e_rear = lyapunov.trigger_energy(x_d - rear, k_bound)
    margin = lyapunov.energy_margin(v_t, x_cop, x_d, e_front, e_rear)
    bound = k_bound * np.sqrt(np.maximum(v_t, 0.0))
    ok = np.isfinite(x_cop)
    return {
        "lyapunov_status": string(f"ok: alpha {alpha:.1f} N m/rad, K {k_bound:.4g} m/sqrt(J), equilibrium = "
                                  f"{'q_desired' if c.q_desired is not None else 'first frame'}"),
        "lyapunov_energy_max": scalar(float(np.max(v_t)), unit="J"),
        "lyapunov_trigger_energy_front": scalar(e_front, unit="J"),
        "lyapunov_trigger_energy_rear": scalar(e_rear, unit="J"),
        "lyapunov_margin_min": scalar(float(np.nanmin(margin)), unit="J"),
        "lyapunov_below_trigger_pct": scalar(float(100.0 * np.mean(margin > 0)), unit="%"),
        "lyapunov_cop_within_bound_pct": scalar(
            float(100.0 * np.mean(np.abs(x_cop[ok] - x_d) <= bound[ok])) if ok.any() else np.nan, unit="%"),
    }


def run_lyapunov(inputs: dict[str, Path], out_dir: Path) -> None:
    robot, run = load_run(inputs)
    write_pis(lyapunov_pis(compute_run(robot, run)), out_dir)


PI_PROGRAMS = [
    PIProgram(
        name="wrench_cone_margin",
        description="contact wrench cone of the feet: face distances, margin min d_i, H = sum 1/d_i, % inside",
        required_inputs=KINEMATICS,
        optional_inputs=("trq", "ftl", "ftr", "chair", "condition", "urdf"),
        outputs=("cwc_margin_min", "cwc_margin_mean", "cwc_potential_max", "cwc_inside_pct", "cwc_notes"),
        run=run_wrench_cone,
    ),
    PIProgram(
        name="lyapunov_margin",
        description="closed-loop energy V_T, front/rear trigger energies, margin and CoP bound (compliant robots)",
        required_inputs=KINEMATICS,
        optional_inputs=("trq", "ftl", "ftr", "condition", "urdf"),
        outputs=("lyapunov_status", "lyapunov_energy_max", "lyapunov_trigger_energy_front",
                 "lyapunov_trigger_energy_rear", "lyapunov_margin_min", "lyapunov_below_trigger_pct",
                 "lyapunov_cop_within_bound_pct"),
        run=run_lyapunov,
    ),
]
