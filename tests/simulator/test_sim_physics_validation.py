"""Physics validation on the bundled generated sit-to-stand data (sample_data/generated/):
the PI core's model-based ZMP and F/T CoP equal the simulator's contact CoP, and its CoM equals
MuJoCo's, wherever the floor carries the robot alone (standing and the slow rise).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers.data import SAMPLE_DATA

from pi_algorithms.model import RobotModel
from pi_algorithms.pipeline import compute_run

GENERATED = SAMPLE_DATA / "generated"
EXPERIMENTS = {"P1": GENERATED / "sit_to_stand_P1", "P2": GENERATED / "sit_to_stand_P2"}
#: ground_truth.csv phase codes (simulation.scenarios.sit_to_stand._phase): 2 rise, 3 standing
RISE, STANDING = 2, 3


def runs(protocol: str, success: bool | None = None) -> list[Path]:
    out = []
    for run_dir in sorted(p for p in EXPERIMENTS[protocol].iterdir() if p.is_dir()):
        condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
        if success is None or condition["success"] is success:
            out.append(run_dir)
    return out


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_config(EXPERIMENTS["P1"] / "robot.yaml")


@pytest.fixture(scope="module")
def computed(robot):
    """(metrics, ground truth) of every successful run of both ladders."""
    return {run_dir.name: (compute_run(robot, run_dir).metrics,
                           pd.read_csv(run_dir / "ground_truth.csv", sep=";"))
            for protocol in EXPERIMENTS for run_dir in runs(protocol, success=True)}


def floor_only(truth: pd.DataFrame, phases) -> np.ndarray:
    return truth.phase.isin(phases).to_numpy() & (truth.chair_fz.to_numpy() == 0)


@pytest.mark.parametrize(
    "phases", [(STANDING,), (RISE, STANDING)], ids=["standing", "rise+standing"]
)
def test_model_zmp_matches_contact_cop_within_5mm_rms(computed, phases):
    assert len(computed) >= 8
    for name, (metrics, truth) in computed.items():
        np.testing.assert_allclose(metrics.time, truth.time, atol=1e-9)
        sel = floor_only(truth, phases)
        assert sel.sum() >= 40, name
        err = np.hypot(metrics.zmp_x[sel] - truth.cop_x[sel], metrics.zmp_y[sel] - truth.cop_y[sel])
        assert np.sqrt(np.mean(err**2)) < 0.005, name  # measured: ~0.01 mm (CSV rounding)


def test_force_torque_cop_matches_contact_cop(computed):
    for name, (metrics, truth) in computed.items():
        sel = floor_only(truth, (RISE, STANDING))
        err = np.hypot(metrics.cop_x[sel] - truth.cop_x[sel], metrics.cop_y[sel] - truth.cop_y[sel])
        assert np.nanmax(err) < 1e-3, name


def test_pinocchio_com_equals_mujoco_com(computed):
    for name, (metrics, truth) in computed.items():
        diff = (
            metrics[["com_x", "com_y", "com_z"]].to_numpy()
            - truth[["com_x", "com_y", "com_z"]].to_numpy()
        )
        assert np.abs(diff).max() < 5e-6, name  # 6 significant digits in the CSV files


def test_ladders_end_with_a_real_failure():
    for protocol, expected in (("P1", 95), ("P2", 30)):
        summary = yaml.safe_load((EXPERIMENTS[protocol] / "summary.yaml").read_text())
        assert summary["score"] == expected
        last = summary["levels"][-1]
        assert last["success"] is False and len(last["runs"]) == summary["repetitions"] == 3
        for run in last["runs"]:  # every repetition of the first failed level falls, hips saturated
            assert run["outcome"].startswith("fell") and run["max_torque_ratio"]["hip"] == 1.0
        failed = runs(protocol, success=False)
        assert [p.name for p in failed] == [run["run"] for run in last["runs"]]
