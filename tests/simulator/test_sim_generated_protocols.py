"""``pibench protocol`` on the shipped generated experiments reproduces the generator's own results.

sample_data/generated/heavy_interaction and push_recovery/series-elastic were written with
``pibench generate heavy-interaction --out sample_data/generated/heavy_interaction --quick`` and
``pibench generate push-recovery --out sample_data/generated/push_recovery --controller hyon
--controller series-elastic --quick`` (deterministic). One repetition per level: quota 1.
"""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
import yaml
from helpers.data import SAMPLE_DATA

from pi_algorithms.cli import main
from pi_algorithms.ingest import load_robot_config
from pi_algorithms.outputs import read_pi
from pi_algorithms.stability.lyapunov import in_windows

GENERATED = SAMPLE_DATA / "generated"


@pytest.fixture(scope="module")
def heavy_interaction(tmp_path_factory):
    out = tmp_path_factory.mktemp("heavy") / "out"
    assert main(["protocol", "heavy_interaction", str(GENERATED / "heavy_interaction"), str(out),
                 "--no-progress"]) == 0
    return out


def test_heavy_interaction_scores_lift_and_push_as_the_generator(heavy_interaction):
    summary = json.loads((heavy_interaction / "summary.json").read_text())
    assert not summary.get("errors")
    scores = {g["group"]["task"]: g["value"] for g in summary["score"]["groups"]}
    truths = [
        yaml.safe_load(p.read_text())
        for p in (GENERATED / "heavy_interaction").glob("*/summary.yaml")
    ]
    assert sorted(t["task"] for t in truths) == ["payload_lift", "table_push"]
    for truth in truths:
        assert scores[truth["task"]] == truth["max_hand_force_survived"] is not None
        folder = "lift" if truth["task"] == "payload_lift" else "push"
        for run in truth["runs"]:
            pis = heavy_interaction / folder / run["run"]
            kept = read_pi(pis / "interaction_balance_kept.yaml")["value"]
            assert kept == float(run["success"]), run["run"]
            # both hands hold 2 x hand_force (the payload's weight) from load_time to the end
            held = read_pi(pis / "interaction_max_sustained_force.yaml")["value"]
            assert held == pytest.approx(2 * run["hand_force"] if run["success"] else 0.0)
            # the runs' ext_wrench.csv (table on the hands, payload grasps) replaces the declared
            # hand contacts and the payload model (test_stability_hand_contacts.py checks those)
            notes = read_pi(pis / "cwc_notes.yaml")["value"]
            assert "no hand contact, no payload model" in notes
            if run["success"]:
                assert read_pi(pis / "cwc_inside_pct.yaml")["value"] == 100.0


def test_lift_hand_force_is_what_the_grasps_carry():
    run_dir = GENERATED / "heavy_interaction" / "lift" / "lift_10kg"
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    truth = pd.read_csv(run_dir / "ground_truth.csv", sep=";")
    held = truth[truth["time"] >= condition["load_time"] + 0.1]
    assert condition["hand_force"] == pytest.approx(10.0 * 9.81 / 2)
    for side in "lr":  # each grasp carries half the weight (downward force on the hand)
        assert -held[f"{side}grasp_fz"].mean() == pytest.approx(condition["hand_force"], rel=0.05)


@pytest.fixture(scope="module")
def series_elastic(tmp_path_factory):
    experiment = GENERATED / "push_recovery" / "series-elastic"
    out = tmp_path_factory.mktemp("sea") / "out"
    assert main(["protocol", "push_recovery", str(experiment), str(out), "--no-progress"]) == 0
    return experiment, out


def test_series_elastic_robot_yaml_declares_the_simulated_drives():
    """The appended compliance section parses with the PI core's loader and matches the drives."""
    from simulation.controllers.series_elastic import (
        ELASTIC_JOINTS,
        SAGITTAL_DRIVES,
        ElasticDrive,
        SeriesElasticGains,
    )

    experiment = GENERATED / "push_recovery"
    c = load_robot_config(experiment / "series-elastic" / "robot.yaml").compliance
    assert c.joints == ELASTIC_JOINTS
    np.testing.assert_array_equal(c.stiffness, ElasticDrive().stiffness)
    np.testing.assert_array_equal(c.motor_inertia, ElasticDrive().inertia)
    np.testing.assert_array_equal(c.kp_motor, SeriesElasticGains().k_m1)
    np.testing.assert_array_equal(c.ankle, [j.endswith("_5_joint") for j in ELASTIC_JOINTS])
    assert c.alpha == pytest.approx(876.0, abs=1.0)
    assert [[c.joints[i] for i in dof] for dof in c.dofs] == [
        list(pair) for pair in SAGITTAL_DRIVES
    ]
    assert load_robot_config(experiment / "hyon" / "robot.yaml").compliance is None


def test_lyapunov_margin_energy_matches_the_controller_log(series_elastic):
    experiment, out = series_elastic
    summary = json.loads((out / "summary.json").read_text())
    truth = yaml.safe_load((experiment / "summary.yaml").read_text())
    (score,) = [g["value"] for g in summary["score"]["groups"]]
    assert score == truth["max_push_impulse_survived"] == 10.0
    checked = exceeded = 0
    for run in truth["runs"]:
        condition = yaml.safe_load((experiment / run["run"] / "condition.yaml").read_text())
        pis = {p.stem: read_pi(p)["value"] for p in (out / run["run"]).glob("lyapunov_*.yaml")}
        assert pis["lyapunov_status"].startswith("ok"), pis["lyapunov_status"]
        assert read_pi(out / run["run"] / "push_recovered.yaml")["value"] == float(run["success"])
        # the trigger energies (eq. 36) are those of the documented BoS edges: positive, front <
        # rear
        assert 0 < pis["lyapunov_trigger_energy_front"] < pis["lyapunov_trigger_energy_rear"] < 0.1
        if condition["outcome"] == "fell":  # after the fall the controller is off: no logged V_T
            continue
        # V_T from the recorded files (theta = q + tau / P from trq.csv, theta_dot differentiated)
        # about the PI's reference (the settled state) vs the controller's own eq. 10, logged at
        # every frame, taken about the same frame, over the frames the PI evaluates: the whole
        # robot's when robot.yaml gives the rigid joints' gains, else over the elastic joints
        t_ref = float(re.search(r"reference at ([0-9.]+) s", pis["lyapunov_status"]).group(1))
        truth_run = pd.read_csv(experiment / run["run"] / "ground_truth.csv", sep=";")
        whole = load_robot_config(experiment / "robot.yaml").compliance.rigid_kp is not None
        time = truth_run["time"].to_numpy()
        logged = truth_run["lyapunov_energy" if whole else "lyapunov_energy_elastic"].to_numpy()
        windows = np.array(condition.get("disturbance_windows", []), dtype=float).reshape(-1, 2)
        evaluated = (time >= t_ref - 1e-6) & ~in_windows(time, windows)
        logged_about_ref = logged - logged[np.argmin(np.abs(time - t_ref))]
        assert pis["lyapunov_energy_max"] == pytest.approx(
            logged_about_ref[evaluated].max(), abs=0.005
        )
        # a push drives V_T above the trigger energies (the bound is conservative), unless the CoP
        # only ever returns towards X_cop_d after the push window: then no trigger side is selected
        # and the margin is undefined in every evaluated frame (NaN, lyapunov.py "Trigger side")
        margin = pis["lyapunov_margin_min"]
        assert margin < 0 or np.isnan(margin)
        exceeded += margin < 0
        checked += 1
    assert checked == 3 and exceeded >= 2


def test_lyapunov_cop_bound_separates_the_recovered_push_on_the_shipped_series(series_elastic):
    """The shipped series-elastic pushes (1.0 s, 2.5 s runs), MuJoCo's truth (ground_truth.csv):
    10 N s stands on flat feet (4 contact points per sole in every frame) and recovers; 20 and
    30 N s tip the feet onto their toes (<= 2 contact points per sole from 1.07-1.10 s on, 'moving'
    at the end); 40 N s falls. ``lyapunov_cop_within_bound_pct``: 10 N s >= 90 % (measured 100 %)
    and above every failed push (40.0, 0.7, 0.8 %); the tipping frames the PI counts match the
    MuJoCo frames after the push with a sole on an edge (measured 84 / 139 / 120 for 81 / 140 /
    120).
    """
    experiment, out = series_elastic
    scores = {}
    for run in yaml.safe_load((experiment / "summary.yaml").read_text())["runs"]:
        pis = {p.stem: read_pi(p)["value"] for p in (out / run["run"]).glob("lyapunov_*.yaml")}
        truth = pd.read_csv(experiment / run["run"] / "ground_truth.csv", sep=";")
        contacts = np.minimum(truth["lfoot_contacts"], truth["rfoot_contacts"]).to_numpy()
        on_edge = int((contacts[truth["time"].to_numpy() > 1.1] <= 2).sum())  # after the push
        tipping = pis["lyapunov_feet_tipping_frames"]
        assert on_edge - 5 <= tipping <= on_edge + 10, (run["run"], on_edge, tipping)
        scores[run["run"]] = (contacts.min() == 4, pis["lyapunov_cop_within_bound_pct"])
    (recovered,) = [pct for flat, pct in scores.values() if flat]
    failed = [pct for flat, pct in scores.values() if not flat]
    assert len(failed) == 3 and recovered >= 90.0 and recovered > max(failed), scores
