"""``pibench protocol`` end to end: generated experiment with ground truth, the real REEM-C
sample.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest
import yaml
from helpers.data import SAMPLE_DATA, STS_EXPERIMENT

from pi_algorithms.cli import main
from pi_algorithms.errors import InputError
from pi_algorithms.outputs import read_pi
from pi_algorithms.protocol import load_protocol
from pi_algorithms.protocol.runner import compute_runs, find_runs

GENERATED_P1 = SAMPLE_DATA / "generated" / "sit_to_stand_P1"


@pytest.fixture(scope="module")
def generated_result(tmp_path_factory):
    """P1 as shipped on the generated experiment (1 repetition per level: every run = 1 of 1)."""
    if not GENERATED_P1.is_dir():
        pytest.skip("sample_data/generated/sit_to_stand_P1 not generated")
    out = tmp_path_factory.mktemp("p1") / "out"
    assert main(["protocol", "sts_chair_height", str(GENERATED_P1), str(out), "--no-progress"]) == 0
    return out


def test_generated_experiment_score_and_events_match_the_simulator(generated_result):
    out = generated_result
    truth = yaml.safe_load((GENERATED_P1 / "summary.yaml").read_text())
    assert read_pi(out / "aggregates" / "protocol_score.yaml")["value"] == truth["score"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["score"]["value"] == truth["score"]
    for run_dir in sorted(GENERATED_P1.glob("P1_*")):
        condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
        pis = {p.stem: read_pi(p) for p in (out / run_dir.name).glob("*.yaml")}
        assert pis["sts_success"]["value"] == float(condition["success"]), run_dir.name
        # seat-off (T1 from the recorded motion start) vs the simulator's chair force reaching 0
        # (both on the data clock); 50 Hz data and the 5 % threshold put ours up to ~1 frame earlier
        t1 = condition["seat_off_time"] - condition["motion_start_time"]
        assert pis["sts_phase1_duration"]["value"] == pytest.approx(t1 - 0.01, abs=0.015)


def test_generated_experiment_report_files(generated_result):
    out = generated_result
    table = pd.read_csv(out / "summary.csv")
    assert list(table["chair_height_pct"]) == [120, 115, 110, 105, 100, 95, 90]
    assert list(table["achieved"]) == [True] * 6 + [False]
    means = read_pi(out / "aggregates" / "sts_duration_mean.yaml")
    assert means["label"][0] == "chair_height_pct=120, foot_position_pct=25"
    assert means["value"][:6] == pytest.approx(table["sts_duration_mean"][:6].tolist())
    assert (out / "summary.png").stat().st_size > 10_000
    # feet, and the seat contacts of robot.yaml's chair_contact while seated (docs/protocols.md §5)
    assert read_pi(out / "P1_120_rep1" / "cwc_inside_pct.yaml")["value"] >= 99.0


def test_runs_in_two_processes_write_the_serial_files(generated_result, tmp_path):
    """Three runs of P1 computed by a pool of 2 workers give, byte for byte, the PI files of the
    serial ``pibench protocol`` run, and return the protocol's PIs as those files hold them.
    """
    protocol = load_protocol("sts_chair_height")
    runs = compute_runs(protocol, find_runs(GENERATED_P1, protocol)[:3], tmp_path, jobs=2)
    for run in runs:
        files = sorted((tmp_path / run.name).glob("*.yaml"))
        assert len(files) > 50 and len(run.pis) > 5 and not run.errors
        for file in files:
            assert file.read_bytes() == (generated_result / run.name / file.name).read_bytes()
        written = {name: read_pi(tmp_path / run.name / f"{name}.yaml") for name in run.pis}
        assert json.dumps(run.pis, sort_keys=True) == json.dumps(written, sort_keys=True)  # NaN too


def test_real_reemc_sample_reproduces_the_documented_results(tmp_path, capsys):
    """docs/protocols.md, 'The two REEM-C trials': 498_125 is P2 at 30 % (Table 1: 1.66 s)."""
    assert (
        main(["protocol", "sts_foot_position", str(STS_EXPERIMENT), str(tmp_path), "--no-progress"])
        == 0
    )
    assert "1 runs" in capsys.readouterr().out  # 477_104 belongs to P1 and is left out
    summary = json.loads((tmp_path / "summary.json").read_text())
    (condition,) = summary["conditions"]
    assert condition["condition"] == {"chair_height_pct": 120.0, "foot_position_pct": 30.0}
    pis = condition["pis"]
    assert pis["sts_duration"]["mean"] == pytest.approx(1.66, abs=0.01)
    assert pis["sts_phase1_duration"]["mean"] == pytest.approx(0.318, abs=0.005)
    assert pis["sts_phase2_duration"]["mean"] == pytest.approx(1.342, abs=0.005)
    assert pis["chair_max_load"]["mean"] == pytest.approx(662.1, abs=0.5)
    assert pis["foot_max_impact_force"]["mean"] == pytest.approx(942.7, abs=0.5)
    assert summary["score"]["value"] == 30.0  # its one repetition succeeded: 1 of 1


def test_min_successes_option(tmp_path, capsys):
    """--min-successes K overrides the protocol's 'every run': 2 of the one run cannot pass; a word
    other than 'all' is an error naming the option.
    """
    assert (
        main(
            [
                "protocol",
                "sts_foot_position",
                str(STS_EXPERIMENT),
                str(tmp_path / "a"),
                "--no-progress",
                "--min-successes",
                "2",
            ]
        )
        == 0
    )
    assert json.loads((tmp_path / "a" / "summary.json").read_text())["score"]["value"] is None
    assert (
        main(
            [
                "protocol",
                "sts_foot_position",
                str(STS_EXPERIMENT),
                str(tmp_path / "b"),
                "--no-progress",
                "--min-successes",
                "most",
            ]
        )
        == 2
    )
    assert "key '--min-successes': expected 'all' or an integer >= 1" in capsys.readouterr().err


def test_experiment_errors(tmp_path, capsys):
    with pytest.raises(InputError, match="no run folder"):
        find_runs(tmp_path)
    assert (
        main(["protocol", "sts_chair_height", str(tmp_path / "missing"), str(tmp_path / "o")]) == 2
    )
    assert "experiment folder not found" in capsys.readouterr().err
    with pytest.raises(InputError, match="for protocol push_recovery"):
        find_runs(STS_EXPERIMENT, load_protocol("push_recovery"))


def test_generated_push_experiment_max_survived_impulse(tmp_path):
    experiment = SAMPLE_DATA / "generated" / "push_recovery"
    if not experiment.is_dir():
        pytest.skip("sample_data/generated/push_recovery not generated")
    assert (
        main(
            [
                "protocol",
                "push_recovery",
                str(experiment),
                str(tmp_path / "out"),
                "--no-progress",
                "--jobs",
                "2",
            ]
        )
        == 0
    )
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    for truth_file in experiment.glob("*/summary.yaml"):
        truth = yaml.safe_load(truth_file.read_text())
        group = {"controller": truth["controller"], "push_direction": truth["push_direction"]}
        (score,) = [g["value"] for g in summary["score"]["groups"] if g["group"] == group]
        assert score == truth["max_push_impulse_survived"]
        for run in truth["runs"]:
            recovered = read_pi(
                tmp_path / "out" / truth["controller"] / run["run"] / "push_recovered.yaml"
            )
            assert recovered["value"] == float(run["success"])
