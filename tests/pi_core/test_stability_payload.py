"""A payload carried in the hands in the wrench-cone margin: the analytic static case, the load
model against the simulator's grasp forces, and the generated payload lifts against MuJoCo's CoP.
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pandas as pd
import pytest
from helpers.data import SAMPLE_DATA, module_experiment_without_ext_wrench

from pi_algorithms.cli import main
from pi_algorithms.errors import InputError
from pi_algorithms.metrics import signed_distance_to_hull
from pi_algorithms.outputs import read_pi
from pi_algorithms.pipeline import compute_run
from pi_algorithms.stability import payload as payload_module
from pi_algorithms.stability.contacts import active_contacts
from pi_algorithms.stability.payload import Payload, carried_payload, load_share
from pi_algorithms.stability.programs import contact_margin
from pi_algorithms.stability.wrench_cone import Contact, margin_over_frames, point_force_wrench

G = np.array([0.0, 0.0, -9.81])
M, M_P = 60.0, 20.0  # robot, payload (kg)
X, Y, MU = 0.0775, 0.053, 0.7
FEET = [Contact.rectangle([0.0, dy, 0.0], np.eye(3), X, Y, MU) for dy in (0.1, -0.1)]
HOLD = np.array([0.3, 0.0, 1.0])  # payload CoM in front of the robot (m)
LIFT = SAMPLE_DATA / "generated" / "heavy_interaction" / "lift"


@pytest.fixture(scope="module", autouse=True)
def _without_ext_wrench(tmp_path_factory):
    """The hand-contact and payload models apply without ext_wrench.csv: the runs without it."""
    with module_experiment_without_ext_wrench(sys.modules[__name__], "LIFT", tmp_path_factory):
        yield


def static_margins(com_x: np.ndarray, payload_mass: float) -> np.ndarray:
    """Margins (N) of a robot standing still with its CoM at (com_x, 0, 0.9), holding
    ``payload_mass`` kg still at HOLD.
    """
    n = len(com_x)
    com = np.column_stack([com_x, np.zeros(n), np.full(n, 0.9)])
    zeros = np.zeros_like(com)
    load = point_force_wrench(np.tile(payload_mass * G, (n, 1)), np.tile(HOLD, (n, 1)))
    return margin_over_frames(M, com, zeros, zeros, [FEET] * n, G, load).margin


def test_static_robot_holding_a_mass_is_balanced_while_the_joint_zmp_is_on_the_feet():
    """Static robot + payload: the CoP faces change sign where the ZMP of both,
    (M x + m_p x_p) / (M + m_p), crosses the heel or the toe (+-X, to the 1 mm cone geometry).
    """
    eps = 1.5e-3  # m of ZMP: the canonical cone geometry puts the edges within 0.5 mm
    zmp = np.array([-X - eps, -X + eps, X - eps, X + eps])
    com_x = ((M + M_P) * zmp - M_P * HOLD[0]) / M
    np.testing.assert_array_equal(static_margins(com_x, M_P) > 0, [False, True, True, False])
    # left out, the payload's weight would judge the same states on the robot's CoM alone (|x| < X)
    np.testing.assert_array_equal(static_margins(com_x, 0.0) > 0, [False, False, True, True])


def test_load_share_ramps_the_weight_in_from_load_start_to_load_time():
    t = np.array([0.0, 0.5, 0.75, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(load_share(t, 0.5, 1.5), [0, 0, 0.25, 0.5, 1, 1])
    np.testing.assert_allclose(load_share(t, None, 1.0), [0, 0, 0, 1, 1, 1])
    np.testing.assert_allclose(load_share(t, 0.75, None), [0, 0, 1, 1, 1, 1])
    np.testing.assert_allclose(load_share(t, None, None), [1, 1, 1, 1, 1, 1])


def test_payload_force_includes_the_hands_acceleration():
    """Hands moving up and down sinusoidally: m_p (g - p_dd) with the analytic p_dd (finite
    differences, 2 ms steps: within 0.1 %), the weight share applied.
    """
    t = np.arange(0.0, 1.0, 0.002)
    z = 0.05 * np.sin(2 * np.pi * 2 * t)
    hands = np.stack([np.column_stack([t * 0, t * 0 + dy, 1.0 + z]) for dy in (0.2, -0.2)], axis=1)
    share = np.clip(t / 0.5, 0.0, 1.0)
    p = Payload(mass=10.0, share=share, carried=np.ones(len(t), dtype=bool), holds=[])
    force = p.force(t, hands, G)
    expected_z = 10.0 * (share * G[2] + 0.05 * (2 * np.pi * 2) ** 2 * np.sin(2 * np.pi * 2 * t))
    inner = slice(2, -2)  # one-sided differences at the ends
    np.testing.assert_allclose(force[inner, 2], expected_z[inner], atol=0.001 * 10 * 9.81 + 0.02)
    np.testing.assert_allclose(force[:, :2], 0.0, atol=1e-9)


def grasp_force(run_dir) -> np.ndarray:
    """Force (N, 3) N, world, the payload applies to both hands (the simulator's ground truth)."""
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    return sum(truth[[f"{s}grasp_f{a}" for a in "xyz"]].to_numpy() for s in "lr")


#: the 40 kg lift: with REEM-C's arm limits (arm_*_2/4: 22.3/17.9 N m, wrists 3-6.6 N m) the arms
#: give way under the payload from 1.1 s and the robot falls from 1.2 s (MuJoCo's grasp forces and
#: the hands' motion part from the model's quasi-rigid grasp there)
LIFT_40KG_HELD = 1.05


@pytest.mark.parametrize("name, window, tolerance", [("lift_10kg", (0.55, 3.0), 1.0),
                                                      ("lift_40kg", (0.55, LIFT_40KG_HELD), 2.5)])
def test_payload_load_matches_the_simulated_grasp_forces(name, window, tolerance):
    """From 50 ms after the grasp (its transient) to the end or, for the run that falls, while the
    arms hold the payload, the modelled load agrees with MuJoCo's grasp forces to ~1 % of the
    payload's weight (measured 1.0 / 1.7 N); before load_start it is zero.
    """
    result = compute_run(LIFT / "robot.yaml", LIFT / name)
    active = active_contacts(result)
    truth, t = grasp_force(LIFT / name), result.run.time
    before = t < result.run.condition["load_start"]
    assert (
        before.sum() == 50 and np.all(active.load_force[before] == 0) and np.all(truth[before] == 0)
    )
    held = (t >= window[0]) & (t <= window[1])
    assert np.linalg.norm(active.load_force[held] - truth[held], axis=1).max() < tolerance
    assert f"payload {result.run.condition['payload_mass']:g} kg at the hands" in "; ".join(
        active.notes
    )


@pytest.mark.parametrize("name, held_until", [("lift_10kg", np.inf), ("lift_40kg", LIFT_40KG_HELD)])
def test_lift_margin_sign_agrees_with_the_simulated_cop_while_standing(name, held_until):
    """While the robot is up (CoM above 0.95 of its start height) and its arms hold the payload, the
    margin is positive exactly where MuJoCo's CoP lies inside the cone's support polygon (the soles
    the generated robot.yaml declares in ``contacts``; frames more than 5 mm from its edge).
    """
    result = compute_run(LIFT / "robot.yaml", LIFT / name)
    margin, _ = contact_margin(result)
    fq, robot = result.quantities, result.robot
    soles = robot.config.contacts
    polygon = np.concatenate([fq.foot_points(s, soles.foot(s).polygon) for s in ("l", "r")], axis=1)
    cop = pd.read_csv(LIFT / name / "ground_truth.csv", sep=";")[["cop_x", "cop_y"]].to_numpy()
    d_bos = np.array(
        [signed_distance_to_hull(cop[k : k + 1], polygon[k, :, :2])[0] for k in range(len(cop))]
    )
    up = (fq.com[:, 2] > 0.95 * fq.com[0, 2]) & (result.run.time <= held_until)
    clear = up & (np.abs(d_bos) > 0.005)
    assert clear.sum() > 0.9 * up.sum()
    np.testing.assert_array_equal(margin.margin[clear] > 0, d_bos[clear] > 0)
    # 40 kg held at 0.27 m brings the CoP within 2 cm of the toe before the arms give way
    if name == "lift_40kg":
        assert d_bos[clear].min() < 0.025


def test_run_pi_keeps_the_survived_lift_inside_the_cone(tmp_path):
    run_dir = LIFT / "lift_10kg"
    inputs = [*(run_dir / f"{n}.csv" for n in ("pos", "vel", "acc", "trq", "ftl", "ftr")),
              run_dir / "condition.yaml", LIFT / "robot.yaml", LIFT / "reemc_identified.urdf"]
    assert main(["run_pi", "wrench_cone_margin", *map(str, inputs), str(tmp_path)]) == 0
    assert read_pi(tmp_path / "cwc_inside_pct.yaml")["value"] == 100.0
    assert read_pi(tmp_path / "cwc_margin_min.yaml")["value"] > 15.0
    assert "payload 10 kg at the hands" in read_pi(tmp_path / "cwc_notes.yaml")["value"]


def test_payload_errors_name_the_key(monkeypatch):
    result = compute_run(LIFT / "robot.yaml", LIFT / "lift_10kg")
    run = dataclasses.replace(
        result.run, condition={**result.run.condition, "payload_mass": "heavy"}
    )
    with pytest.raises(InputError) as err:
        carried_payload(result.robot, run)
    assert err.value.key == "payload_mass"
    monkeypatch.setattr(payload_module, "DEFAULT_HAND_FRAMES", ("no_such_hand_link",))
    with pytest.raises(InputError) as err:
        carried_payload(result.robot, result.run)
    assert err.value.key == "hand_contacts" and "no_such_hand_link" in str(err.value)
