"""Push-recovery and heavy-interaction scenarios: run folders, conditions, ground truth."""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin
import pytest
import yaml

from pi_algorithms.errors import InputError
from pi_algorithms.ingest import load_robot_config, read_run
from pi_algorithms.model import RobotModel
from simulation.scenarios import heavy_interaction, push_recovery
from simulation.scenarios.push_recovery import DEFAULT_ROBOT, Push, run_push


def _truth(run_dir):
    return np.genfromtxt(run_dir / "ground_truth.csv", delimiter=";", names=True)


def test_push_run_folder_is_unified_format_with_truth(tmp_path):
    run_dir = tmp_path / "hyon_12"
    outcome = run_push("hyon", Push(12.0, "backward", start=0.5), run_dir, duration=1.5)
    assert outcome.success
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    assert condition["controller"] == "hyon" and condition["success"] is True
    assert condition["push_impulse"] == 12.0 and condition["push_direction"] == "backward"
    assert condition["push_time"] == 0.5
    assert (run_dir / "robot.yaml").exists() and (run_dir / "reemc_identified.urdf").exists()
    run = read_run(run_dir, RobotModel.from_config(run_dir / "robot.yaml"))
    truth = _truth(run_dir)
    assert len(truth) == len(run.time) == 150
    # the push is backward: the true CoP moves behind its start during the push response
    assert truth["cop_x"][50:80].min() < truth["cop_x"][:40].mean() - 0.01
    # the floor carries the weight while standing (before the push)
    np.testing.assert_allclose(truth["floor_fz"][20:45], 77.6 * 9.81, rtol=0.02)


def test_push_command_series_elastic_ladder_summary_and_energy(tmp_path):
    parser = argparse.ArgumentParser()
    push_recovery.add_arguments(parser)
    args = parser.parse_args(
        [
            "--out",
            str(tmp_path),
            "--controller",
            "series-elastic",
            "--impulse",
            "80",
            "--impulse",
            "8",
            "--duration",
            "1.5",
            "--push-time",
            "0.3",
        ]
    )
    assert push_recovery.run(args) == 0
    experiment = tmp_path / "series-elastic"
    summary = yaml.safe_load((experiment / "summary.yaml").read_text())
    assert summary["max_push_impulse_survived"] == 8.0
    assert "compliance" in yaml.safe_load((experiment / "robot.yaml").read_text())
    assert not (experiment / "forward_8Ns" / "robot.yaml").exists()
    run_dir = experiment / "forward_80Ns"
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    assert condition["success"] is False and condition["outcome"] == "fell"
    assert condition["lyapunov_energy_max"] > condition["trigger_energy_front"] > 0
    energy = _truth(run_dir)["lyapunov_energy"]
    controlled = energy[np.isfinite(energy)]  # NaN once the joints are braked after the fall
    assert controlled[-1] > 10 * max(controlled[0], 1e-3)  # the push injects energy
    assert len(controlled) < len(energy)


def test_push_on_unknown_link_is_an_input_error(tmp_path):
    with pytest.raises(InputError, match="no link 'pelvis'") as err:
        run_push("series-elastic", Push(5.0, body="pelvis"), tmp_path / "run", duration=0.1)
    assert err.value.key == "--body" and err.value.file.name == "reemc_identified.urdf"


def test_table_push_hand_force_matches_condition(tmp_path):
    run_dir = tmp_path / "push_40N"
    returned = heavy_interaction.run_interaction("push", 40.0, run_dir, duration=2.5)
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    assert condition == returned and condition["success"] is True
    assert condition["task"] == "table_push" and condition["hand_force"] == 40.0
    assert condition["protocol"] == "heavy_interaction" and condition["load_time"] == 1.5
    truth = _truth(run_dir)
    # the table pushes back on each hand with about the commanded force (compliance offset)
    for side in ("l", "r"):
        assert -50.0 < truth[f"{side}hand_fx"][-20:].mean() < -30.0  # 40 N ± 25 %
    assert DEFAULT_ROBOT.exists()
    # the contact window is when the simulator's table force on the hands is non-zero: the hands
    # touch after the set-points have covered the 1 cm gap, before the full force, to the end
    force = sum(np.linalg.norm([truth[f"{s}hand_f{a}"] for a in "xyz"], axis=0) for s in "lr")
    touching = truth["time"][force > 0]
    assert (
        condition["hand_contact_start"] == touching[0]
        and condition["hand_contact_end"] == touching[-1]
    )
    np.testing.assert_allclose(np.diff(touching), 0.01)  # one window (100 Hz), no bounce
    assert (
        condition["load_start"] < touching[0] < condition["load_time"]
        and touching[-1] == truth["time"][-1]
    )
    # robot.yaml declares those contacts: the front of each hand sphere, normal -x (the table pushes
    # back), MuJoCo's friction of the hand-table pair (the larger of the geoms': 1.0 and 0.8)
    contacts = load_robot_config(run_dir / "robot.yaml").hand_contacts
    assert [h.frame for h in contacts] == list(heavy_interaction.HAND_FRAMES)
    assert all(h.half_size is None and h.friction == 1.0 for h in contacts)  # points
    robot = RobotModel.from_config(run_dir / "robot.yaml")
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, read_run(run_dir, robot).q[0])
    for h in contacts:
        placement = data.oMf[robot.model.getFrameId(h.frame)]
        np.testing.assert_allclose(
            placement.rotation @ h.point, [heavy_interaction.HAND_RADIUS, 0, 0], atol=1e-6
        )
        np.testing.assert_allclose(placement.rotation @ h.rotation[:, 2], [-1, 0, 0], atol=1e-6)


def test_lift_payload_grasp_carries_its_weight_and_com_moves_back(tmp_path):
    run_dir = tmp_path / "lift_10kg"
    assert heavy_interaction.run_interaction("lift", 10.0, run_dir, duration=2.5)["success"]
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    assert condition["task"] == "payload_lift" and condition["payload_mass"] == 10.0
    assert condition["hand_force"] == pytest.approx(10.0 * 9.81 / 2)  # N per hand
    truth = _truth(run_dir)
    late = slice(-20, None)
    # after the hand-over the two grasps carry the whole weight (payload on hands: downward)
    carried = truth["lgrasp_fz"][late] + truth["rgrasp_fz"][late]
    np.testing.assert_allclose(carried, -10.0 * 9.81, rtol=0.05)
    # the floor carries robot + payload, and the GIWC gradient moved the CoM back (eq. 15)
    np.testing.assert_allclose(truth["floor_fz"][late], (77.6 + 10.0) * 9.81, rtol=0.03)
    # the arms carry the load ahead of the body: the CoM moves back (measured 9 mm with REEM-C's arm
    # limits)
    assert truth["com_x"][late].mean() < truth["com_x"][:40].mean() - 0.005


@pytest.mark.parametrize("scenario", ["sit-to-stand", "push-recovery", "heavy-interaction", "all"])
def test_every_scenario_takes_the_output_folder_as_out(scenario, tmp_path, capsys):
    import importlib

    from simulation.command import SCENARIOS

    parser = argparse.ArgumentParser()
    importlib.import_module(SCENARIOS[scenario]).add_arguments(parser)
    args = parser.parse_args(["--out", str(tmp_path), "--quick"])
    assert args.out == tmp_path and args.quick is True
    with pytest.raises(SystemExit):  # no positional folder: --out is required
        parser.parse_args([str(tmp_path)])
    assert "--out" in capsys.readouterr().err
