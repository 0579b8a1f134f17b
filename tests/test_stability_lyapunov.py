"""Lyapunov margin (eqs. 10, 36): analytic energies and bounds; missing data reported, not fatal."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pandas as pd
import pinocchio as pin
import pytest
import yaml

from conftest import STS_EXPERIMENT
from pi_algorithms.errors import InputError
from pi_algorithms.ingest.compliance import Compliance, parse_compliance
from pi_algorithms.pipeline import compute_run
from pi_algorithms.stability import lyapunov
from pi_algorithms.stability.cop_bound import trigger_energy
from pi_algorithms.stability.programs import lyapunov_pis

JOINTS = ["ank", "knee", "hip"]
RAW = {"joints": JOINTS, "stiffness": [400.0, 300.0, 200.0], "motor_inertia": [0.5, 0.4, 0.3],
       "kp_motor": [100.0, 80.0, 60.0], "ankle_joints": ["ank"], "alpha": 5.0}


def compliance(**changes) -> Compliance:
    return parse_compliance({**RAW, **changes})


def test_energy_is_zero_at_the_equilibrium_and_quadratic_around_it():
    c = compliance()
    q_d = np.array([0.1, -0.2, 0.3])
    g_d = np.array([20.0, -10.0, 5.0])  # joint torques holding q_d, N m
    theta_d = q_d + g_d / c.stiffness
    zero = lyapunov.closed_loop_energy(np.zeros(1), np.zeros((1, 3)), q_d[None], theta_d[None], c, q_d, g_d,
                                       np.array([100.0]), 100.0)
    assert zero[0] == pytest.approx(0.0, abs=1e-12)
    # deflect the ankle link by e (motor at rest at theta_d), moving at speed s, potential unchanged
    e, s = 0.01, 0.2
    q = q_d + [e, 0, 0]
    theta_dot = np.array([[s, 0.0, 0.0]])
    v = lyapunov.closed_loop_energy(np.array([3.0]), theta_dot, q[None], theta_d[None], c, q_d, g_d,
                                    np.array([100.0]), 100.0)
    expected = 3.0 + 0.5 * 0.5 * s**2 + 0.5 * 400.0 * e**2 - e * g_d[0]
    assert v[0] == pytest.approx(expected)


def test_trigger_energies_put_the_cop_bound_on_the_bos_edges():
    c = compliance()
    mass, g, alpha = 30.0, 9.81, 5.0
    drives = lyapunov.sagittal_model(c)
    k = drives.cop_gain(alpha, mass, g)
    P, K = np.diag(c.stiffness), np.diag(c.kp_motor)
    delta = np.linalg.eigvalsh(np.block([[P, -P], [-P, K + P]])).min() - alpha  # eq. 7 with S_m = I
    assert k == pytest.approx(2.0 * 400.0 / (np.sqrt(delta) * mass * g))  # sqrt(2 (1 + 1)) |G P| / ...
    front, rear = 0.12, 0.05
    e_f, e_b = trigger_energy(front, k), trigger_energy(rear, k)
    assert k * np.sqrt(e_f) == pytest.approx(front) and k * np.sqrt(e_b) == pytest.approx(rear)
    assert np.isnan(drives.cop_gain(1e6, mass, g))  # delta <= 0: no guarantee


def test_the_papers_double_support_model():
    """Paper's model (Fig. 1): 3 DoFs (ankle, knee, hip), each driven by both legs' drives (n_max = 2),
    S_m^T P S_m = 2P on each DoF; G selects the ankle DoF: |G S_m^T P| = sqrt(2) P. With equal P and
    K the eigenvalues of T_D are those of [[2P, -sqrt(2)P], [-sqrt(2)P, K + P]] and K + P (the drives'
    difference modes): lambda_min = (3P + K)/2 - sqrt(((P - K)/2)^2 + 2P^2) = (2 - sqrt(2)) P for P = K."""
    P = K = 8000.0
    c = compliance(joints=["l5", "r5", "l4", "r4", "l3", "r3"], stiffness=P, motor_inertia=0.3, kp_motor=K,
                   ankle_joints=["l5", "r5"], dofs=[["l5", "r5"], ["l4", "r4"], ["l3", "r3"]], alpha=876.0)
    drives = lyapunov.sagittal_model(c)
    assert drives.n_max == 2 and drives.ankle.tolist() == [True, False, False]
    assert drives.ankle_gain() == pytest.approx(np.sqrt(2) * P)
    assert drives.lambda_min == pytest.approx(2 * P - np.sqrt(2) * P)  # (3P + K)/2 - sqrt(0 + 2P^2), P = K
    mass, g = 77.6, 9.81
    expected = np.sqrt(6.0) * np.sqrt(2) * P / (np.sqrt(drives.lambda_min - 876.0) * mass * g)
    assert drives.cop_gain(876.0, mass, g) == pytest.approx(expected)


def test_the_generator_uses_the_same_model():
    """The series-elastic controller's eq. 36 (written into condition.yaml as trigger energies) is the
    PI's: the same k from the compliance section it writes into robot.yaml."""
    from simulation.scenarios.push_recovery import DEFAULT_ROBOT, make_series_elastic
    from simulation.scene import SceneOptions

    scene, ctrl = make_series_elastic(DEFAULT_ROBOT, SceneOptions())
    section = yaml.safe_load(scene.robot_yaml_extra)["compliance"]
    c = parse_compliance(section)
    assert c.alpha == pytest.approx(ctrl.sagittal_alpha(), abs=0.05)
    bound = ctrl.cop_bound()
    assert lyapunov.sagittal_model(c).cop_gain(bound["alpha"], ctrl.mass, 9.81) == pytest.approx(bound["k"], rel=1e-12)
    assert bound["lambda_min_TD"] == pytest.approx(lyapunov.sagittal_model(c).lambda_min)


def test_trigger_side_needs_position_and_velocity_of_the_same_sign():
    """E_F ahead of X_cop_d unless moving back, E_B behind unless moving forward, none when returning."""
    x = np.array([0.01, 0.01, 0.01, -0.01, -0.01, -0.01])
    rate = np.array([0.1, 0.0, -0.1, -0.1, 0.0, 0.1])
    np.testing.assert_array_equal(lyapunov.selected_trigger(x, rate, 1.0, 2.0), [1.0, 1.0, np.nan, 2.0, 2.0, np.nan])


def test_settled_state_is_the_last_quiet_window_before_the_disturbance():
    t = np.round(np.arange(0.0, 2.0, 0.01), 6)
    com_speed = np.where(t < 0.3, 0.1, 0.002)  # settling until 0.3 s
    joint_speed = np.full(len(t), 0.01)
    kinetic = (t - 0.9) ** 2 + (t - 0.42) ** 2 * (t < 0.6)  # least kinetic energy at 0.9 s (and 0.42 s before)
    ref, end = lyapunov.settled_window(t, com_speed, joint_speed, kinetic, before=1.0)
    assert (t[ref], t[end]) == (0.9, 1.0)  # the window [0.8, 1.0] just before the push at 1.0 s
    ref, end = lyapunov.settled_window(t, com_speed, joint_speed, (t - 0.42) ** 2)  # no disturbance
    assert (t[ref], t[end]) == (0.42, 0.5)  # the first quiet window [0.3, 0.5]
    joint_speed[::15] = 0.06  # never 0.2 s quiet
    assert lyapunov.settled_window(t, com_speed, joint_speed, kinetic, before=1.0) is None
def test_motor_state_from_spring_torque():
    t = np.linspace(0, 1, 11)
    q = np.tile([0.1, 0.2, 0.3], (11, 1))
    tau = np.outer(t, [40.0, 30.0, 20.0])
    theta, theta_dot = lyapunov.motor_state(q, np.zeros_like(q), tau, t, compliance().stiffness)
    np.testing.assert_allclose(theta[-1], [0.2, 0.3, 0.4])
    np.testing.assert_allclose(theta_dot, np.tile([0.1, 0.1, 0.1], (11, 1)))


@pytest.mark.parametrize("changes,key", [
    ({"joints": ["ank", "ank"]}, "compliance.joints[1]"),
    ({"stiffness": [1.0, 2.0]}, "compliance.stiffness"),
    ({"kp_motor": [1.0, -2.0, 3.0]}, "compliance.kp_motor[1]"),
    ({"ankle_joints": ["other"]}, "compliance.ankle_joints"),
    ({"alpha": -1}, "compliance.alpha"),
    ({"alpha": "hessian"}, "compliance.alpha"),
    ({"alpha": None}, "compliance.alpha"),
    ({"equilibrium_time": 0.0}, "compliance.equilibrium_time"),
    ({"dofs": [["ank", "knee"]]}, "compliance.dofs"),
    ({"dofs": [["ank", "knee"], ["hip", "toe"]]}, "compliance.dofs[1]"),
])
def test_bad_compliance_sections_name_the_key(changes, key):
    with pytest.raises(InputError) as err:
        compliance(**changes)
    assert err.value.key == key


def test_reemc_without_compliance_says_so():
    result = compute_run(STS_EXPERIMENT / "robot.yaml", STS_EXPERIMENT / "477_104")
    pis = lyapunov_pis(result)
    assert pis == {"lyapunov_status": {"type": "string",
                                       "value": "not available: robot.yaml has no 'compliance' section"}}


@pytest.fixture(scope="module")
def pushes(tmp_path_factory):
    """MuJoCo pushes of REEM-C with series-elastic legs (simulation.controllers.series_elastic, which
    logs its own V_T and writes its compliance section into robot.yaml), 2.5 s, the push at 0.6 s for
    0.1 s; condition.yaml declares the push as a disturbance window. ``pushes(impulse)`` -> run folder."""
    from simulation.scenarios.push_recovery import Push, run_push

    root, made = tmp_path_factory.mktemp("series_elastic"), {}

    def make(impulse: float):
        if impulse not in made:
            push, run_dir = Push(impulse, "forward", start=0.6), root / f"forward_{impulse:g}Ns"
            run_push("series-elastic", push, run_dir, duration=2.5)  # at rest >= 1.5 s after 10 N s
            condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
            condition.setdefault("disturbance_windows", [[push.start, push.start + push.duration]])
            (run_dir / "condition.yaml").write_text(yaml.safe_dump(condition))
            made[impulse] = run_dir
        return made[impulse]
    return make


@pytest.fixture(scope="module")
def series_elastic_push(pushes):
    from simulation.controllers.series_elastic import SeriesElasticGains
    from simulation.scene import SceneOptions

    return pushes(10.0), {"kp": SeriesElasticGains().kp, "armature": SceneOptions().armature}


def test_energy_matches_the_simulated_controller(series_elastic_push):
    """V_T from the recorded files alone equals the controller's eq. 10 over the elastic joints (its
    ``lyapunov_energy_elastic`` log, what the compliance section describes) within 1 mJ at every
    frame, settling and push alike (measured 0.44 mJ: the CSV files' 6 significant digits); with
    the rigid joints' terms the section does not model (PD springs 1/2 K_p q~_R^2, joint armature,
    gravity -g_d,R^T q~_R with g_d,R their measured torques at the equilibrium) it equals the full
    ``lyapunov_energy`` log within 1 mJ too."""
    run_dir, rigid = series_elastic_push
    result = compute_run(run_dir / "robot.yaml", run_dir)
    assert lyapunov_pis(result)["lyapunov_status"]["value"].startswith("ok")
    run, robot = result.run, result.robot
    c = robot.config.compliance
    idx = np.array([robot.joint_names.index(j) for j in c.joints])
    q, tau = run.q[:, robot.joint_q_indices[idx]], run.tau[:, idx]
    theta, theta_dot = lyapunov.motor_state(q, run.v[:, robot.joint_v_indices[idx]], tau, run.time, c.stiffness)
    data = robot.model.createData()
    kinetic = np.array([pin.computeKineticEnergy(robot.model, data, qk, vk) for qk, vk in zip(run.q, run.v)])
    potential = result.quantities.mass * 9.81 * result.quantities.com[:, 2]
    v_t = lyapunov.closed_loop_energy(kinetic, theta_dot, q, theta, c, q[0], tau[0], potential, potential[0])
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    elastic, full = truth["lyapunov_energy_elastic"].to_numpy(), truth["lyapunov_energy"].to_numpy()
    assert np.ptp(elastic) > 0.15 and np.ptp(full) > 0.4  # the push injects energy, settling removes it
    np.testing.assert_allclose(v_t, elastic, atol=1e-3)
    others = np.setdiff1d(np.arange(len(robot.joint_names)), idx)
    q_rigid = run.q[:, robot.joint_q_indices[others]] - run.q[0, robot.joint_q_indices[others]]
    rigid_terms = (0.5 * rigid["kp"] * np.sum(q_rigid**2, axis=1) + 0.5 * rigid["armature"] * np.sum(run.v[:, 6:]**2, axis=1)
                   - q_rigid @ run.tau[0, others])
    assert np.ptp(rigid_terms) > 0.1
    np.testing.assert_allclose(v_t + rigid_terms, full, atol=1e-3)


def test_alpha_is_required():
    with pytest.raises(InputError, match="required key missing") as err:
        parse_compliance({k: v for k, v in RAW.items() if k != "alpha"})
    assert err.value.key == "compliance.alpha"


def test_a_recovered_push_keeps_the_cop_within_the_bound_and_a_fall_does_not(pushes):
    """Eq. 36 from the settled state before the push (detected), outside the push pulse: the robot that
    recovers from 10 N s keeps its CoP within k sqrt(V_T + E_0) in >= 90 % of the frames (measured
    97.3 %: the misses are a few frames where V_T, which leaves out the rigid joints' PD energy, dips
    while the CoP is ahead), more than the robot that falls from 40 N s (89.3 %: once fallen its feet
    carry no load). A 20 N s push the robot stands through without coming to rest in the recording
    ('moving', a failure of the scenario's at-rest rule) also keeps its CoP within the bound (100 %):
    the bound is a guarantee while the robot stands on its feet, not a prediction of the outcome."""
    scores = {}
    for impulse in (10.0, 20.0, 40.0):
        run_dir = pushes(impulse)
        pis = lyapunov_pis(compute_run(run_dir / "robot.yaml", run_dir))
        status = pis["lyapunov_status"]["value"]
        # the frame of least kinetic energy in the last settled 0.2 s before the push at 0.6 s
        reference = float(status.removeprefix("ok: reference at ").split(" s ")[0])
        assert 0.4 <= reference < 0.6 and "(settled: the last 0.2 s before" in status, status
        assert "11 in condition.yaml disturbance_windows left out" in status
        outcome = yaml.safe_load((run_dir / "condition.yaml").read_text())["outcome"]
        scores[outcome] = pis["lyapunov_cop_within_bound_pct"]["value"]
        assert pis["lyapunov_energy_min"]["value"] > -0.005  # J: V_T >= 0 (eq. 10) to the settled state's E_0
    assert set(scores) == {"recovered", "moving", "fell"}
    assert scores["recovered"] >= 90.0 and scores["recovered"] > scores["fell"]
    assert scores["moving"] >= 90.0


def test_alpha_from_the_model_is_the_generators_at_the_settled_state(pushes, tmp_path):
    """``alpha: model``: the sagittal gravity Hessian at the PI's reference (the settled state, a
    fraction of a mm below the generator's q_d) is the generator's 876.0 N m/rad within 1 %."""
    run_dir = pushes(10.0)
    doc = yaml.safe_load((run_dir / "robot.yaml").read_text())
    doc["compliance"]["alpha"] = "model"
    shutil.copy(run_dir / doc["robotmodel"], tmp_path)
    (tmp_path / "robot.yaml").write_text(yaml.safe_dump(doc))
    status = lyapunov_pis(compute_run(tmp_path / "robot.yaml", run_dir))["lyapunov_status"]["value"]
    alpha = float(re.search(r"alpha from the model \(.*\): ([0-9.]+) N m/rad", status).group(1))
    assert alpha == pytest.approx(876.0, rel=0.01)
