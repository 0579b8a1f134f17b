"""Lyapunov margin (eqs. 10, 36): analytic energies and bounds; missing data reported, not fatal."""

from __future__ import annotations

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
from pi_algorithms.stability.programs import lyapunov_pis

JOINTS = ["ank", "knee", "hip"]
RAW = {"joints": JOINTS, "stiffness": [400.0, 300.0, 200.0], "motor_inertia": [0.5, 0.4, 0.3],
       "kp_motor": [100.0, 80.0, 60.0], "ankle_joints": ["ank"]}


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
    k = lyapunov.cop_bound_coefficient(c, alpha, mass, g)
    delta = np.linalg.eigvalsh(c.td_matrix).min() - alpha
    assert k == pytest.approx(2.0 * 400.0 / (np.sqrt(delta) * mass * g))  # sqrt(2 (1 + 1)) |G P| / ...
    front, rear = 0.12, 0.05
    e_f, e_b = lyapunov.trigger_energy(front, k), lyapunov.trigger_energy(rear, k)
    assert k * np.sqrt(e_f) == pytest.approx(front) and k * np.sqrt(e_b) == pytest.approx(rear)
    margin = lyapunov.energy_margin(np.array([1.0, 1.0]), np.array([0.01, -0.01]), 0.0, e_f, e_b)
    np.testing.assert_allclose(margin, [e_f - 1.0, e_b - 1.0])
    assert np.isnan(lyapunov.cop_bound_coefficient(c, 1e6, mass, g))  # delta <= 0: no guarantee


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
    ({"kp_motor": [1.0, -2.0, 3.0]}, "compliance.kp_motor"),
    ({"ankle_joints": ["other"]}, "compliance.ankle_joints"),
    ({"alpha": -1}, "compliance.alpha"),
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
def series_elastic_push(tmp_path_factory):
    """A MuJoCo push on REEM-C with series-elastic legs (simulation.controllers.series_elastic), which
    logs its own V_T; robot.yaml gets the matching compliance section."""
    from simulation.controllers.series_elastic import ELASTIC_JOINTS, ElasticDrive, SeriesElasticGains
    from simulation.scenarios.push_recovery import Push, run_push
    from simulation.scene import SceneOptions

    run_dir = tmp_path_factory.mktemp("series_elastic") / "forward_10Ns"
    run_push("series-elastic", Push(10.0, "forward", start=0.5), run_dir, duration=1.5)
    drive, gains = ElasticDrive(), SeriesElasticGains()
    doc = yaml.safe_load((run_dir / "robot.yaml").read_text())
    doc["compliance"] = {"joints": list(ELASTIC_JOINTS), "stiffness": drive.stiffness,
                         "motor_inertia": drive.inertia, "kp_motor": gains.k_m1,
                         "ankle_joints": ["leg_left_5_joint", "leg_right_5_joint"]}
    (run_dir / "robot.yaml").write_text(yaml.safe_dump(doc))
    rigid_terms = {"kp": gains.kp, "armature": SceneOptions().armature}
    return run_dir, rigid_terms


def test_energy_matches_the_simulated_controller(series_elastic_push):
    """V_T from the recorded files alone equals the controller's eq. 10 over the elastic joints (its
    ``lyapunov_energy_elastic`` log, what the compliance section describes) within 1 mJ at every
    frame, settling and push alike (measured 0.44 mJ: the CSV files' 6 significant digits); with
    the rigid joints' terms the section does not model (PD springs 1/2 K_p q~_R^2, joint armature,
    gravity -g_d,R^T q~_R with g_d,R their measured torques at the equilibrium) it equals the full
    ``lyapunov_energy`` log within 1 mJ too."""
    run_dir, rigid = series_elastic_push
    result = compute_run(run_dir / "robot.yaml", run_dir)
    pis = lyapunov_pis(result)
    assert pis["lyapunov_status"]["value"].startswith("ok")
    run, robot = result.run, result.robot
    c = robot.config.compliance
    idx = np.array([robot.joint_names.index(j) for j in c.joints])
    q, tau = run.q[:, robot.joint_q_indices[idx]], run.tau[:, idx]
    theta, theta_dot = lyapunov.motor_state(q, run.v[:, robot.joint_v_indices[idx]], tau, run.time, c.stiffness)
    data = robot.model.createData()
    kinetic = np.array([pin.computeKineticEnergy(robot.model, data, qk, vk) for qk, vk in zip(run.q, run.v)])
    potential = result.quantities.mass * 9.81 * result.quantities.com[:, 2]
    v_t = lyapunov.closed_loop_energy(kinetic, theta_dot, q, theta, c, q[0], tau[0], potential, potential[0])
    assert pis["lyapunov_energy_max"]["value"] == pytest.approx(v_t.max())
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
