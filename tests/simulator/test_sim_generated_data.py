"""The shipped generated data say what the simulator did: contact equilibrium at the first frame,
torques within the URDF limits written beside them, external wrenches that close the ZMP-CoP
identity, the contacts MuJoCo used, and one clock for every time in condition.yaml.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers.data import SAMPLE_DATA

from pi_algorithms.pipeline import compute_run

GENERATED = SAMPLE_DATA / "generated"
RUNS = sorted(p.parent for p in GENERATED.glob("**/condition.yaml"))
GRAVITY = np.array([0.0, 0.0, -9.81])

pytestmark = pytest.mark.skipif(not RUNS, reason="sample_data/generated not generated")


def experiment_of(run: Path) -> Path:
    return next(p for p in run.parents if (p / "robot.yaml").exists())


def effort_limits(urdf: Path) -> dict[str, float]:
    return {j.get("name"): float(j.find("limit").get("effort"))
            for j in ET.parse(urdf).getroot().iter("joint") if j.find("limit") is not None}


def read(run: Path, name: str) -> pd.DataFrame:
    return pd.read_csv(run / name, sep=";")


@pytest.mark.parametrize("run", RUNS, ids=lambda p: str(p.relative_to(GENERATED)))
def test_torques_stay_within_the_written_limits(run):
    """trq.csv is 'after the effort limits' in every run, falls and their braked tails included
    (the series-elastic springs too): |tau| <= the URDF limit beside the data, up to the 6
    significant digits of the CSV.
    """
    limits = effort_limits(experiment_of(run) / "reemc_identified.urdf")
    trq = read(run, "trq.csv")
    usage = max(trq[name].abs().max() / limit for name, limit in limits.items() if name in trq)
    assert usage <= 1.0 + 1e-5


@pytest.mark.parametrize("run", RUNS, ids=lambda p: str(p.relative_to(GENERATED)))
def test_runs_start_in_contact_equilibrium(run):
    """The data clock starts after the robot settled into its contacts: at the first frame floor
    and chair carry the weight (no free fall, formerly 0 N in every sit-to-stand) and the base
    neither sinks nor rises (the joints may still sway by up to ~0.1 rad/s).
    """
    truth, vel = read(run, "ground_truth.csv"), read(run, "vel.csv")
    weight = 77.6 * 9.81  # reemc_identified.urdf
    assert truth["floor_fz"][0] + truth["chair_fz"][0] == pytest.approx(weight, rel=0.01)
    assert abs(vel["base_link_tz"][0]) < 0.005  # m/s


def cop_residual(run: Path, with_external: bool) -> tuple[np.ndarray, np.ndarray]:
    """Per frame: distance (m) between the simulator's contact CoP and the CoP the model predicts
    from the recorded motion (REFERENCE.md §4: contact wrench = gravito-inertial wrench minus the
    external wrenches of ext_wrench.csv), and the frames where the floor alone holds the robot.
    """
    result = compute_run(experiment_of(run) / "robot.yaml", run)
    q = result.quantities
    force = q.mass * (q.com_acc - GRAVITY)
    moment = np.cross(q.com, force) + q.ang_mom_rate  # about the world origin
    if with_external:
        ext = read(run, "ext_wrench.csv")
        assert set(ext["frame"]) == {"world"}
        for _, rows in ext.groupby("source"):
            np.testing.assert_allclose(rows["time"], result.run.time, atol=1e-6)
            f = rows[["force_x", "force_y", "force_z"]].to_numpy()
            p = rows[["point_x", "point_y", "point_z"]].to_numpy()
            force = force - f
            moment = moment - np.cross(p, f) - rows[["torque_x", "torque_y", "torque_z"]].to_numpy()
    model = np.column_stack([-moment[:, 1], moment[:, 0]]) / force[:, 2:3]
    truth = read(run, "ground_truth.csv")
    floor_only = np.abs(truth["chair_fz"]).to_numpy() < 1e-6
    return np.linalg.norm(model - truth[["cop_x", "cop_y"]].to_numpy(), axis=1), floor_only


@pytest.mark.parametrize("name, without_mm", [
    ("push_recovery/hyon/forward_20Ns", 150.0), ("push_recovery/series-elastic/forward_10Ns", 50.0),
    ("heavy_interaction/lift/lift_10kg", 10.0), ("heavy_interaction/push/push_20N", 10.0)])
def test_external_wrenches_close_the_zmp_cop_identity(name, without_mm):
    """With ext_wrench.csv (push on the pelvis, payload grasps, table on the hands) the model ZMP
    equals MuJoCo's contact CoP to < 0.1 mm at every frame, during the push pulse too; without it
    the push or the load moves the model ZMP away by more than ``without_mm`` (worst frame).
    """
    run = GENERATED / name
    condition = yaml.safe_load((run / "condition.yaml").read_text())
    error, up = cop_residual(run, with_external=True)
    assert np.nanmax(error[up]) < 1e-4
    without, _ = cop_residual(run, with_external=False)
    assert np.nanmax(without[up]) * 1000 > without_mm
    if "disturbance_windows" in condition:  # the pulse is where ext_wrench.csv is non-zero
        ext = read(run, "ext_wrench.csv")
        pushing = ext.loc[ext[["force_x", "force_y", "force_z"]].abs().sum(axis=1) > 0, "time"]
        (start, end), = condition["disturbance_windows"]
        assert start == pytest.approx(condition["push_time"])
        assert pushing.min() == pytest.approx(start, abs=0.006) and pushing.max() == pytest.approx(
            end, abs=0.011
        )


def test_contacts_section_declares_what_mujoco_simulated():
    """robot.yaml ``contacts`` of the experiments: the feet are the full soles (sole_shape_*, the
    face of MuJoCo's sole boxes: every contact point of a standing robot pressed 1 mm into the
    floor lies on it) and the frictions are those of MuJoCo's contacts (``mjContact.friction``, the
    pair's value), thigh-seat and hand-table pairs included.
    """
    from simulation.scenarios.push_recovery import standing_configuration
    from simulation.scene import Chair, Scene

    robot_yaml = GENERATED / "sit_to_stand_P1" / "robot.yaml"
    contacts = yaml.safe_load(robot_yaml.read_text())["contacts"]
    scene = Scene(robot_yaml, chair=Chair(0.5, -0.1))
    q = standing_configuration(scene.robot)
    q[2] -= 0.001
    scene.set_state(q)
    d = scene.data
    for k, side in enumerate(("left", "right")):
        polygon = np.array(contacts[f"foot_{side[0]}"]["polygon"])
        shape = np.asarray((scene.config.sole_shape_l, scene.config.sole_shape_r)[k])
        assert sorted(map(tuple, polygon.round(9))) == sorted(map(tuple, shape))
        sole = scene.model.geom(f"{side}_sole").id
        touching = [i for i in range(d.ncon) if sole in d.contact.geom[i]]
        assert len(touching) >= 4
        body = scene.foot_body[k]
        # foot link frame
        local = (d.contact.pos[touching] - d.xpos[body]) @ d.xmat[body].reshape(3, 3)
        lo, hi = polygon.min(axis=0), polygon.max(axis=0)
        assert np.all(local[:, 1:] >= lo[1:] - 1e-6) and np.all(local[:, 1:] <= hi[1:] + 1e-6)
        np.testing.assert_allclose(local[:, 0], polygon[0, 0], atol=0.0006)  # the sole plane
        assert set(d.contact.friction[touching, 0]) == {contacts[f"foot_{side[0]}"]["friction"]}
    thigh = scene.model.geom("leg_left_3_link_thigh").id
    seat_pair = max(scene.model.geom_friction[[thigh, scene.chair_geom], 0])  # MuJoCo's combination
    assert contacts["chair"]["friction"] == seat_pair
    push = yaml.safe_load((GENERATED / "heavy_interaction" / "push" / "robot.yaml").read_text())
    assert push["contacts"]["hands"]["friction"] == push["hand_contacts"][0]["friction"] == 1.0


def test_sit_to_stand_times_are_on_the_data_clock_and_rises_are_real_paced():
    """condition.yaml times are on the CSV clock: seat-off is when chair.csv drops below 1 % of the
    weight after motion_start_time. The rises follow the corrected Table 1 (P1 115 %: T2 1.20 s;
    real trial 477_104: 1.29 s): peak CoM speed below 0.35 m/s (real trials ~0.2 m/s; 0.33 at
    the hardest level passed, P1 95 %, whose hips saturate; formerly 0.53-0.66 m/s) and foot load
    below 1120 N (real trials: 949 / 943 N; formerly 1,136 N; at most 1,099 N with the joint PD
    computed in Python, 1,105 N with the servos inside MuJoCo's actuators).
    """
    for run in sorted((GENERATED / "sit_to_stand_P1").glob("P1_*")) + sorted(
        (GENERATED / "sit_to_stand_P2").glob("P2_*")
    ):
        condition = yaml.safe_load((run / "condition.yaml").read_text())
        chair, truth = read(run, "chair.csv"), read(run, "ground_truth.csv")
        after = chair["time"] >= condition["motion_start_time"] - 1e-9
        unloaded = after & (chair["force_z"] < 0.01 * 77.6 * 9.81)
        assert chair["time"][unloaded].iloc[0] == pytest.approx(
            condition["seat_off_time"], abs=1e-6
        ), run.name
        if not condition["success"]:
            continue
        com = truth[["com_x", "com_y", "com_z"]].to_numpy()
        speed = np.linalg.norm(np.gradient(com, truth["time"], axis=0), axis=1)
        assert speed.max() < 0.35, run.name
        feet = truth["lfoot_fz"] + truth["rfoot_fz"]
        assert feet[truth["time"] >= condition["seat_off_time"]].max() < 1120.0, run.name


def test_failed_runs_say_why():
    """`pibench generate` names every failed run with the reason its condition.yaml gives: the
    outcome with the fall time (data clock), the joint groups at their torque limit and a CoP at
    the sole edge; P1's first failed level falls forward with the hips saturated.
    """
    from simulation.failures import run_failure

    failed = {run: yaml.safe_load((run / "condition.yaml").read_text()) for run in RUNS}
    failed = {run: c for run, c in failed.items() if not c["success"]}
    assert failed
    for run, condition in failed.items():
        reason = run_failure(run)
        assert reason.startswith(f"{run.name}: {condition['outcome']}")
        if condition.get("fall_time") is not None:
            assert f" at t = {condition['fall_time']:.2f} s" in reason
    p1 = sorted(r for r in failed if r.parent.name == "sit_to_stand_P1")[0]
    assert "fell forward at t = " in run_failure(p1)
    assert "at the torque limit: hip" in run_failure(p1)
