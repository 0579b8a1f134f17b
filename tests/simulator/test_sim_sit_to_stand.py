"""Sit-to-stand generator: ladders (Table 1), seated posture vs the real trials, simulated
outcomes (easy level stands, hard level really fails), determinism and the experiment folder.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yaml
from helpers.data import REEMC_ROBOT_YAML, STS_EXPERIMENT

from pi_algorithms.ingest import read_run
from pi_algorithms.ingest.csv_reader import read_table
from simulation.command import SCENARIOS
from simulation.controllers.joint_pd import JointPD, Support, support_weights
from simulation.scenarios import sit_to_stand as sts
from simulation.scenarios.push_recovery import standing_configuration
from simulation.scene import Chair, Scene


@pytest.fixture(scope="module")
def easy_trial():
    return sts.simulate_trial(sts.ladder("P1", 0.415, 1)[0], 1, seed=0, rate_hz=50)


def test_ladders_follow_table_1():
    p1 = sts.ladder("P1", 0.415, 6)
    assert [lv.chair_height_pct for lv in p1] == [120, 115, 110, 105, 100, 95]
    np.testing.assert_allclose([lv.chair_height for lv in p1[:5]],
                               [0.498, 0.477, 0.457, 0.436, 0.415], atol=1e-3)
    assert {lv.foot_position_pct for lv in p1} == {25}
    # P1 115/110/105 %: Table 1's swapped T1/T2 in the corrected order (docs/protocols.md §7)
    assert [(lv.t1, lv.t2) for lv in p1[1:4]] == [(0.39, 1.20), (0.41, 1.22), (0.95, 1.28)]
    assert (p1[5].t1, p1[5].t2) == (0.90, 1.31)
    p2 = sts.ladder("P2", 0.415, 5)
    np.testing.assert_allclose([lv.ankle_distance for lv in p2[:4]],
                               [0.104, 0.125, 0.145, 0.166], atol=1e-3)
    assert [lv.pct for lv in p2] == [25, 30, 35, 40, 45] and p2[4].t2 == 1.47


@pytest.mark.parametrize("supported, max_speed", [(True, 0.02), (False, None)])
def test_gravity_compensation_alone_holds_a_standing_robot(supported, max_speed):
    """Zero PD gains, 0.2 s of physics: the contact-consistent feed-forward holds the posture;
    the free-floating gravity rows (legs compensated as if hanging from the pelvis) do not.
    """
    scene = Scene(REEMC_ROBOT_YAML)
    q0 = standing_configuration(scene.robot)
    scene.set_state(q0)
    feet = tuple(Support(scene.robot.wrench_frames[s]) for s in "lr") if supported else ()
    controller = JointPD(scene, kp=0.0, kd=0.0, supports=feet)
    if supported:  # static equilibrium of the base rows: g_b = J_bᵀ f, τ = g_j − J_jᵀ f
        g = np.concatenate([np.zeros(6), controller.gravity_torque()])
        jac = pinocchio_support_jacobian(scene, q0, feet)
        residual = pin.computeGeneralizedGravity(scene.pin_model, scene.pin_data, q0) - g
        f = np.linalg.lstsq(jac.T, residual, rcond=None)[0]
        np.testing.assert_allclose(jac.T @ f, residual, atol=1e-8)
        assert f[2] + f[8] == pytest.approx(scene.robot_mass * 9.81, rel=1e-9)
    for _ in range(100):
        scene.control_step(lambda: controller.control(q0[7:]))
    speed = np.abs(scene.robot_state()[1][6:]).max()
    if supported:
        assert speed < max_speed
    else:
        assert speed > 1.0


def pinocchio_support_jacobian(scene, q, supports):
    """The supports' Jacobians from Pinocchio (LOCAL_WORLD_ALIGNED; a point support's linear
    rows at its offset): an independent computation of JointPD's MuJoCo ones.
    """
    model, data = scene.pin_model, scene.pin_data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    rows = []
    for sup in supports:
        jac = pin.getFrameJacobian(model, data, sup.frame, pin.LOCAL_WORLD_ALIGNED)
        arm = data.oMf[sup.frame].rotation @ np.asarray(sup.offset)
        rows.append(jac if sup.wrench else jac[:3] - pin.skew(arm) @ jac[3:])
    return np.vstack(rows)


def test_gravity_torque_from_mujoco_equals_pinocchio_at_a_random_posture():
    """Feet and a thigh point (the seated supports), tilted base, random joints: the MuJoCo
    CoM/point Jacobians (MuJoCo's velocity coordinates) give Pinocchio's torques.
    """
    scene = Scene(REEMC_ROBOT_YAML, chair=Chair(0.5, -0.1))
    rng = np.random.default_rng(3)
    q = standing_configuration(scene.robot)
    q[7:] += rng.normal(0.0, 0.2, len(q) - 7)
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(0.1, 0.2, 0.3)).coeffs()
    scene.set_state(q)
    supports = tuple(Support(scene.robot.wrench_frames[s]) for s in "lr") + (
        Support(scene.pin_model.getFrameId("leg_left_3_link"), False, tuple(sts.THIGH_CONTACT)),)
    controller = JointPD(scene, supports=supports)
    g = pin.computeGeneralizedGravity(scene.pin_model, scene.pin_data, q)
    jac = pinocchio_support_jacobian(scene, q, supports)
    weights = support_weights(supports)[:, None]
    base = jac[:, :6]
    f = weights * base @ np.linalg.solve(base.T @ (weights * base), g[:6])
    np.testing.assert_allclose(controller.gravity_torque(), g[6:] - jac[:, 6:].T @ f,
                               atol=1e-9)


@pytest.mark.parametrize("trial, chair_height, ankle_distance",
                         [("477_104", 0.477, 0.104), ("498_125", 0.498, 0.125)])
def test_seated_posture_matches_the_real_trials(trial, chair_height, ankle_distance):
    """The thigh-on-cylinder geometry reproduces REEM-C's recorded seated leg angles."""
    scene = Scene(REEMC_ROBOT_YAML, chair=Chair(chair_height, -ankle_distance))
    plan = sts.SitToStandPlan(scene, chair_height, ankle_distance, 0.4, 1.2)
    pos = read_table(STS_EXPERIMENT / trial / "pos.csv")
    for joint, tol in (("leg_left_3_joint", 0.01), ("leg_left_4_joint", 0.01),
                       ("leg_left_5_joint", 0.035)):
        assert plan.q_init[7 + scene.joint_names.index(joint)] == pytest.approx(
            pos.column(joint)[0], abs=tol)
    assert plan.q_init[2] == pytest.approx(pos.column("base_link_tz")[0], abs=0.005)


def test_plan_phases_are_continuous_and_balanced():
    scene = Scene(REEMC_ROBOT_YAML, chair=Chair(0.498, -0.104))
    plan = sts.SitToStandPlan(scene, 0.498, 0.104, 0.35, 1.19)
    before, after = plan.reference(plan.t1 - 1e-6)[0], plan.reference(plan.t1 + 1e-6)[0]
    np.testing.assert_allclose(before, after, atol=1e-4)
    np.testing.assert_allclose(plan.reference(-1.0)[0], plan.q_seated_ref[7:])
    np.testing.assert_allclose(plan.reference(10.0)[0], plan.q_stand[7:], atol=1e-9)
    assert plan._com(plan.q_lean)[0] == pytest.approx(sts.COM_SEAT_OFF, abs=1e-6)
    for t in np.linspace(plan.t1, plan.duration, 7):  # static CoM stays over the feet
        q = plan.q_lean.copy()
        q[7:] = plan.reference(t)[0]
        assert -0.03 < plan._com(plan._on_feet(q))[0] < 0.03


def test_easy_level_stands_up(easy_trial):
    c = easy_trial.condition
    assert c["success"] is True and c["outcome"] == "standing"
    # every time of condition.yaml on the data clock: seat-off after the motion start
    start = c["motion_start_time"]
    assert start < c["seat_off_time"] < start + c["t1_planned"] + c["t2_planned"]
    assert c["fall_time"] is None and c["final_base_height"] == pytest.approx(0.831, abs=0.01)
    rec = easy_trial.recorder.arrays()
    weight = 77.6 * 9.81
    seated = rec["time"] < c["motion_start_time"] - 0.1
    np.testing.assert_allclose((rec["chair_force"][:, 2] + rec["floor_force"][:, 2])[seated][-5:],
                               weight, rtol=0.02)  # chair + floor carry the seated robot
    # the chair carries a steady share at this highest chair (24 % after the settling; the
    # 27-38 % formerly seen here were the swing of the free-fall start, not an equilibrium)
    assert rec["chair_force"][seated, 2][-1] > 0.2 * weight
    assert np.all(rec["chair_force"][-50:, 2] == 0) and np.all(
        rec["foot_wrench"][-50:, :, 2] > 0.3 * weight
    )


def test_hard_level_really_fails_by_hip_saturation():
    level = sts.ladder("P1", 0.415, 8)[7]  # 85 % of the knee height
    c = sts.simulate_trial(level, 1, seed=0, rate_hz=50).condition
    assert c["success"] is False and c["outcome"].startswith("fell")
    assert c["max_torque_ratio"]["hip"] == pytest.approx(1.0)
    assert c["saturation_fraction"]["hip"] > 0.2
    assert c["min_cop_margin"] < 0.005  # the CoP reached the edge of the support polygon


def test_trials_are_deterministic_per_seed_and_repetition(easy_trial):
    level = sts.ladder("P1", 0.415, 1)[0]
    again = sts.simulate_trial(level, 1, seed=0, rate_hz=50)
    assert again.condition == easy_trial.condition
    np.testing.assert_array_equal(again.recorder.arrays()["q"], easy_trial.recorder.arrays()["q"])
    other = sts.simulate_trial(level, 2, seed=0, rate_hz=50).condition
    assert other["chair_height"] != easy_trial.condition["chair_height"]


def test_generate_command_rejects_an_unknown_scenario(capsys):
    from pi_algorithms.cli import main

    with pytest.raises(SystemExit) as exit_:
        main(["generate", "sit-to-sleep"])
    assert exit_.value.code == 2 and "sit-to-stand" in capsys.readouterr().err


def test_generate_command_writes_an_experiment(tmp_path):
    from pi_algorithms.cli import main

    assert SCENARIOS["sit-to-stand"] == "simulation.scenarios.sit_to_stand"
    out = tmp_path / "exp"
    code = main(["generate", "sit-to-stand", "--protocol", "P2", "--quick", "--max-levels", "1",
                 "--repetitions", "1", "--out", str(out)])
    assert code == 0
    assert (tmp_path / "exp.png").stat().st_size > 10_000  # the ladder figure, drawn by default
    summary = yaml.safe_load((out / "summary.yaml").read_text())
    assert summary["score"] == 25 and summary["levels_passed"] == [25]
    run_dir = out / "P2_025_rep1"
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    for key in ("chair_height_pct", "foot_position_pct", "repetition", "success", "seat_off_time"):
        assert key in condition
    assert (condition["chair_height_pct"], condition["foot_position_pct"]) == (120, 25)
    assert (out / "robot.yaml").is_file() and not (run_dir / "robot.yaml").exists()
    from pi_algorithms.model import RobotModel

    run = read_run(run_dir, RobotModel.from_config(out / "robot.yaml"))
    assert run.chair_force.max() > 100 and run.n_frames == pytest.approx(50 * 3.04, abs=2)
