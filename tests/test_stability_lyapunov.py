"""Lyapunov margin (eqs. 10, 36): analytic energies and bounds; missing data reported, not fatal."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

from conftest import STS_EXPERIMENT
from pi_algorithms.errors import InputError
from pi_algorithms.pipeline import compute_run
from pi_algorithms.stability import lyapunov
from pi_algorithms.stability.programs import lyapunov_pis

JOINTS = ["ank", "knee", "hip"]
RAW = {"joints": JOINTS, "stiffness": [400.0, 300.0, 200.0], "motor_inertia": [0.5, 0.4, 0.3],
       "kp_motor": [100.0, 80.0, 60.0], "ankle_joints": ["ank"]}


def compliance(**changes) -> lyapunov.Compliance:
    return lyapunov.parse_compliance({**RAW, **changes}, JOINTS + ["other"])


def test_energy_is_zero_at_the_equilibrium_and_quadratic_around_it():
    c = compliance()
    q_d = np.array([0.1, -0.2, 0.3])
    g_d = np.array([20.0, -10.0, 5.0])  # generalized gravity at q_d, N m
    theta_d = q_d - g_d / c.stiffness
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
    ({"joints": ["nope"]}, "compliance.joints[0]"),
    ({"stiffness": [1.0, 2.0]}, "compliance.stiffness"),
    ({"kp_motor": [1.0, -2.0, 3.0]}, "compliance.kp_motor"),
    ({"ankle_joints": ["other"]}, "compliance.ankle_joints"),
    ({"alpha": -1}, "compliance.alpha"),
])
def test_bad_compliance_sections_name_the_key(changes, key):
    with pytest.raises(InputError) as err:
        compliance(**changes)
    assert err.value.key == key


@pytest.fixture(scope="module")
def reemc_trial(tmp_path_factory):
    """The REEM-C trial 477_104 with a robot.yaml copy that declares series-elastic legs."""
    folder = tmp_path_factory.mktemp("compliant")
    shutil.copy(STS_EXPERIMENT / "reemc_identified.urdf", folder)
    doc = yaml.safe_load((STS_EXPERIMENT / "robot.yaml").read_text())
    legs = [f"leg_{s}_{i}_joint" for s in ("left", "right") for i in (3, 4, 5)]
    doc["compliance"] = {"joints": legs, "stiffness": 3000.0, "motor_inertia": 0.05, "kp_motor": 2000.0,
                         "ankle_joints": ["leg_left_5_joint", "leg_right_5_joint"]}
    (folder / "robot.yaml").write_text(yaml.safe_dump(doc))
    return folder / "robot.yaml"


def test_reemc_without_compliance_says_so():
    result = compute_run(STS_EXPERIMENT / "robot.yaml", STS_EXPERIMENT / "477_104")
    pis = lyapunov_pis(result)
    assert pis == {"lyapunov_status": {"type": "string",
                                       "value": "not available: robot.yaml has no 'compliance' section"}}


def test_reemc_with_declared_compliance(reemc_trial):
    pis = lyapunov_pis(compute_run(reemc_trial, STS_EXPERIMENT / "477_104"))
    assert pis["lyapunov_status"]["value"].startswith("ok")
    e_f, e_b = pis["lyapunov_trigger_energy_front"]["value"], pis["lyapunov_trigger_energy_rear"]["value"]
    assert e_f > 0 and e_b > 0
    # standing up is far from the seated equilibrium: the energy exceeds both triggers ...
    assert pis["lyapunov_energy_max"]["value"] > max(e_f, e_b)
    assert pis["lyapunov_margin_min"]["value"] < 0
    # ... and the bound of eq. 36, conservative, still holds for the measured CoP at every frame
    assert pis["lyapunov_cop_within_bound_pct"]["value"] == 100.0
