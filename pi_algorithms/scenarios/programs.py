"""The scenario PI programs (``run_pi sit_to_stand|push_recovery|interaction <inputs...>
<out_dir>``).

Each program takes the run's PI-core result (``programs.load_result``: ``pipeline.compute_run``),
computes its scenario PIs (``sit_to_stand``, ``push_recovery``, ``interaction`` modules) and writes
one ``<pi>.yaml`` each (``programs.write_result_pis``).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import RunData
from pi_algorithms.ingest.run import condition_number
from pi_algorithms.metrics.despike import HALF_WIDTH, SIGMAS, despike
from pi_algorithms.model import RobotModel
from pi_algorithms.outputs import scalar, string, vector
from pi_algorithms.pipeline import RunResult, aggregate_pis
from pi_algorithms.programs import REQUIRED, write_result_pis
from pi_algorithms.registry import PIProgram
from pi_algorithms.scenarios import interaction, push_recovery
from pi_algorithms.scenarios import sit_to_stand as sts

KINEMATICS = REQUIRED
#: the sit-to-stand phases and the statistics the paper reports: the PI core's aggregates are
#: written for these only (the whole-run ones and frame counts are the ``balance`` program's)
STS_PHASES = ("motion", "phase1", "phase2")
STS_STATS = (
    "mean",
    "std",
    "min",
    "max",
    "integral",
    "l2_per_duration",
    "percent_inside",
    "percent_outside",
)
_PHASE_SUFFIXES = tuple(f"_{stat}_{phase}" for stat in STS_STATS for phase in STS_PHASES)
#: optional inputs of ``sit_to_stand``
STS_OPTIONAL = ("trq", "ftl", "ftr", "urdf", "condition", "reference")


def feet_normal_force(run: RunData) -> np.ndarray | None:
    """Summed normal force (N,) N of both foot F/T sensors (sensor z axes), None without F/T
    data.
    """
    if run.wrench_l is None or run.wrench_r is None:
        return None
    return run.wrench_l[:, 2] + run.wrench_r[:, 2]


# -- sit-to-stand -------------------------------------------------------------------------------

def despiked_max(
    time: np.ndarray, force: np.ndarray | None, t0: float, t1: float, name: str
) -> tuple[float, str]:
    """Max (N) of ``force`` (N,) N over [t0, t1] s after despiking (``metrics.despike.despike``:
    single-sample spikes out), NaN without the signal; and a note: the samples it replaced in the
    window and the raw maximum when they changed it.
    """
    if force is None:
        return np.nan, f"{name}: no data"
    span = np.flatnonzero((time >= t0) & (time <= t1))
    if not len(span):
        return np.nan, f"{name} 0 samples replaced"
    # the window and HALF_WIDTH samples either side: each despiked sample of the window sees the
    # same neighbours as in the whole signal
    cut = slice(max(int(span[0]) - HALF_WIDTH, 0), int(span[-1]) + HALF_WIDTH + 1)
    clean, replaced = despike(force[cut])
    value, raw = sts.window_max(time[cut], clean, t0, t1), sts.window_max(time, force, t0, t1)
    inside = int((replaced & (time[cut] >= t0) & (time[cut] <= t1)).sum())
    changed = f" (raw max {raw:.1f} N)" if np.isfinite(raw) and raw != value else ""
    return value, f"{name} {inside} samples replaced{changed}"


def _reference_motion(run: RunData, joints: list[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """Reference joint trajectory ``(time (M,) s, q (M, J) rad)`` of the ``reference`` input (its
    time from its own start) for ``joints``, or None without one. condition.yaml's former
    ``reference_motion`` key is an ``InputError`` pointing to the input role.
    """
    if "reference_motion" in run.condition:
        raise InputError(
            "give the reference trajectory as an input file named reference*.csv instead",
            file=run.files.get("condition"),
            key="reference_motion",
        )
    if run.reference is None:
        return None
    return run.reference.time, run.reference.select(joints)


def run_events(robot: RobotModel, run: RunData) -> tuple[sts.StsEvents, sts.SeatOff, float | None]:
    """Sit-to-stand events of ``run`` (``sts.detect_events`` on the motion joints), the seat-off
    details and condition.yaml's ``motion_start_time`` (s) when it replaced the detected start.
    """
    if run.chair_force is None:
        raise InputError("sit-to-stand needs the chair force (chair*.csv)", file="chair.csv")
    idx = sts.motion_joints(robot.joint_names, robot.config.sts_joints)
    q = run.q[:, robot.joint_q_indices[idx]]
    v = run.v[:, robot.joint_v_indices[idx]]
    given = run.condition.get("motion_start_time")
    if given is not None:
        given = condition_number(run, "motion_start_time")
    events, off = sts.detect_events(run.time, q, v, run.chair_force, start=given)
    return events, off, given


def sit_to_stand_pis(result: RunResult) -> dict[str, dict]:
    """Every sit-to-stand PI of a run (see ``scenarios.sit_to_stand``) plus the PI core's aggregates
    for the phases ``motion`` (start-end), ``phase1`` (start-seat-off) and ``phase2`` (seat-off-end)
    (``STS_STATS`` only).
    """
    robot, run = result.robot, result.run
    events, off, given = run_events(robot, run)
    idx = sts.motion_joints(robot.joint_names, robot.config.sts_joints)
    names = [robot.joint_names[i] for i in idx]
    q = run.q[:, robot.joint_q_indices[idx]]
    bounds = {"motion": (events.start, events.end), "phase1": (events.start, events.seat_off),
              "phase2": (events.seat_off, events.end)}
    phases = {k: b for k, b in bounds.items() if np.all(np.isfinite(b))}
    pis = aggregate_pis(result, phases, suffixes=_PHASE_SUFFIXES)
    feet = feet_normal_force(run)
    weight = robot.config.mass * float(np.linalg.norm(robot.config.gravity))
    success = sts.sts_success(events, run.time, run.q[:, 2], robot.config.leg_length, feet, weight)
    chair_max, chair_note = despiked_max(
        run.time, run.chair_force, run.time[0], events.end, "chair"
    )
    feet_max, feet_note = despiked_max(run.time, feet, events.seat_off, events.end, "feet")
    pis.update(
        {
            "sts_success": scalar(float(success), unit="1"),
            "sts_motion_start": scalar(events.start, unit="s"),
            "sts_seat_off_time": scalar(events.seat_off, unit="s"),
            "sts_phase1_duration": scalar(events.phase1, unit="s"),
            "sts_phase2_duration": scalar(events.phase2, unit="s"),
            "sts_duration": scalar(events.duration, unit="s"),
            "chair_max_load": scalar(chair_max, unit="N"),
            "foot_max_impact_force": scalar(feet_max, unit="N"),
            "chair_alignment_residual": scalar(
                run.chair_fit.residual_rms if run.chair_fit else np.nan, unit="N"
            ),
            "chair_alignment_residual_pct": scalar(
                100.0 * run.chair_fit.relative_residual if run.chair_fit else np.nan, unit="%"
            ),
            "sts_notes": string(
                "motion start "
                f"{'from condition.yaml motion_start_time' if given is not None else 'detected'}; "
                f"seat-off threshold {off.threshold:.1f} N (seated {off.seated:.1f} N, unloaded "
                f"{off.unloaded:.1f} N); "
                f"{len(names)} motion joints (robot.yaml sts_joints, else all but "
                "head/hand/wrist); "
                f"chair force {run.chair_alignment}; max loads despiked (Hampel about a "
                f"Theil-Sen line, {2 * HALF_WIDTH + 1} frames, {SIGMAS:g} robust sigmas): "
                f"{chair_note}, {feet_note}"
            ),
        }
    )
    reference = _reference_motion(run, names)
    if reference is None:
        pis["joint_deviation_notes"] = string("no reference motion given (a reference*.csv input)")
    else:
        mean, l2 = sts.joint_deviation(run.time, q, reference[0], reference[1], events.start)
        pis["joint_deviation_mean"] = vector(mean, label=names, unit="rad")
        pis["joint_deviation_l2"] = vector(l2, label=names, unit="rad*s^-1/2")
    return pis


# -- push recovery ------------------------------------------------------------------------------

def push_recovery_pis(result: RunResult) -> dict[str, dict]:
    """Recovered (0/1), CoM excursion and recovery time of a push run; the push start is
    condition.yaml ``push_time`` (s, default: the first frame), its length ``push_duration``.
    """
    run, fq = result.run, result.quantities
    push_time = condition_number(run, "push_time", float(run.time[0]))
    push_duration = condition_number(run, "push_duration", 0.0)
    tilt = push_recovery.base_tilt(run.q[:, 3:7])
    rec_time = push_recovery.recovery_time(run.time, fq.com_vel, push_time, push_duration)
    fell = push_recovery.fell(run.time, fq.com, tilt, push_time)
    return {
        "push_recovered": scalar(float(not fell and np.isfinite(rec_time)), unit="1"),
        "push_com_excursion": scalar(
            push_recovery.com_excursion(run.time, fq.com, push_time), unit="m"
        ),
        "push_recovery_time": scalar(rec_time if not fell else np.nan, unit="s"),
    }


# -- heavy interaction --------------------------------------------------------------------------

def hand_force(run: RunData, gravity: float) -> np.ndarray:
    """Total hand force (N,) N from condition.yaml: ``hand_force`` (N per hand, both hands) or
    ``payload_mass`` (kg, its weight), acting from ``load_time`` (s, default: the first frame).
    """
    if "hand_force" in run.condition:
        total = 2.0 * condition_number(run, "hand_force")
    elif "payload_mass" in run.condition:
        total = gravity * condition_number(run, "payload_mass")
    else:
        raise InputError(
            "needs hand_force (N per hand) or payload_mass (kg)",
            file=run.files.get("condition"),
            key="hand_force",
        )
    start = condition_number(run, "load_time", float(run.time[0]))
    return np.where(run.time >= start, total, 0.0)


def interaction_pis(result: RunResult) -> dict[str, dict]:
    """Balance kept (0/1) and the max sustained hand force (N) of a heavy-interaction run."""
    robot, run, fq = result.robot, result.run, result.quantities
    g = float(np.linalg.norm(robot.config.gravity))
    kept = interaction.balance_kept(fq.com[:, 2], feet_normal_force(run), robot.config.mass * g)
    return {
        "interaction_balance_kept": scalar(float(kept[-1]), unit="1"),
        "interaction_max_sustained_force": scalar(
            interaction.max_sustained_force(run.time, hand_force(run, g), kept), unit="N"),
    }


PI_PROGRAMS = [
    PIProgram(
        name="sit_to_stand",
        description="sit-to-stand: motion start, seat-off, T1/T2/duration, success, chair and foot "
        "loads, joint deviation from a reference, BoS aggregates per phase",
        required_inputs=(*KINEMATICS, "chair"),
        optional_inputs=STS_OPTIONAL,
        outputs=(
            "sts_success",
            "sts_motion_start",
            "sts_seat_off_time",
            "sts_phase1_duration",
            "sts_phase2_duration",
            "sts_duration",
            "chair_max_load",
            "foot_max_impact_force",
            "chair_alignment_residual",
            "chair_alignment_residual_pct",
            "sts_notes",
            "joint_deviation_mean",
            "joint_deviation_l2",
            "joint_deviation_notes",
            "*_motion",
            "*_phase1",
            "*_phase2",
        ),
        run=partial(write_result_pis, sit_to_stand_pis),
    ),
    PIProgram(
        name="push_recovery",
        description="push recovery: recovered, CoM excursion, recovery time",
        required_inputs=(*KINEMATICS, "condition"),
        optional_inputs=("trq", "ftl", "ftr", "urdf"),
        outputs=("push_recovered", "push_com_excursion", "push_recovery_time"),
        run=partial(write_result_pis, push_recovery_pis),
    ),
    PIProgram(
        name="interaction",
        description="heavy interaction: balance kept, max sustained hand force",
        required_inputs=(*KINEMATICS, "condition"),
        optional_inputs=("trq", "ftl", "ftr", "urdf"),
        outputs=("interaction_balance_kept", "interaction_max_sustained_force"),
        run=partial(write_result_pis, interaction_pis),
    ),
]
