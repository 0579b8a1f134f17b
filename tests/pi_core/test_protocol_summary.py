"""Inter-run aggregation and the protocol score from EUROBENCH PI values."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from helpers.protocol_runs import pi, sts_runs

from pi_algorithms.errors import InputError
from pi_algorithms.protocol import load_protocol, summarize_experiment
from pi_algorithms.protocol.summary import aggregate


def test_p1_score_is_the_last_level_before_the_first_failure():
    p1 = load_protocol("sts_chair_height")
    # REEM-C in the paper: every level down to 100 % passes -> 100
    assert (
        summarize_experiment(
            p1,
            sts_runs(
                {120: [1, 1, 1], 110: [1, 1, 1], 105: [1, 1, 1], 100: [1, 1, 1], 115: [1, 1, 1]}
            ),
        )["score"]["value"]
        == 100.0
    )
    # every repetition must succeed: 2 of 3 fails the level and stops the walk
    runs = sts_runs({120: [1, 1, 1], 115: [1, 0, 1], 110: [0, 0, 1], 105: [1, 1, 1]})
    summary = summarize_experiment(p1, runs)
    assert summary["score"]["value"] == 120.0 and "every run" in summary["score"]["rule"]
    assert [c["level"] for c in summary["conditions"]] == [120.0, 115.0, 110.0, 105.0]
    assert [c["achieved"] for c in summary["conditions"]] == [True, False, False, True]
    assert [c["required"] for c in summary["conditions"]] == [3, 3, 3, 3]
    # a protocol file saying min_successes: 2 lets 2 of 3 pass; a failed level still stops the walk
    two = replace(p1, scoring=replace(p1.scoring, min_successes=2))
    assert summarize_experiment(two, runs)["score"]["value"] == 115.0
    assert summarize_experiment(p1, sts_runs({120: [0, 0, 1]}))["score"]["value"] is None
    # one repetition per level (the generated ladders): 1 of 1
    assert (
        summarize_experiment(p1, sts_runs({120: [1], 115: [1], 110: [0]}))["score"]["value"]
        == 115.0
    )
    json.dumps(summary)  # JSON-ready


def test_p2_harder_is_higher_and_aggregates_are_exact():
    p2 = load_protocol("sts_foot_position")
    summary = summarize_experiment(
        p2,
        sts_runs(
            {25: [1, 1, 1], 30: [1, 1, 1], 35: [1, 1, 0], 40: [1, 1, 1]},
            variable="foot_position_pct",
        ),
    )
    assert summary["score"]["value"] == 30.0
    first = summary["conditions"][0]
    assert first["condition"] == {"chair_height_pct": 120.0, "foot_position_pct": 25.0}
    durations = [1.51, 1.52, 1.53]
    assert first["pis"]["sts_duration"]["mean"] == pytest.approx(np.mean(durations))
    assert first["pis"]["sts_duration"]["std"] == pytest.approx(np.std(durations))
    assert first["pis"]["sts_success"] == {"n": 3, "sum": 3.0, "mean": 1.0, "unit": "1", "sd": 0.0,
                                           "ci": {"mean": [1.0, 1.0], "sum": [3.0, 3.0]}}
    assert first["pis"]["chair_max_load"] == {"n": 0}  # not computed: reported as missing


def test_nan_values_and_missing_success_count_as_failures():
    p1 = load_protocol("sts_chair_height")
    runs = sts_runs({120: [1, 1, 1]})
    runs[0][1]["sts_duration"] = pi(float("nan"))
    del runs[1][1]["sts_success"]
    summary = summarize_experiment(p1, runs)
    c = summary["conditions"][0]
    assert c["successes"] == 2 and not c["achieved"]  # a missing success PI fails the level
    assert c["pis"]["sts_duration"]["n"] == 2
    assert c["pis"]["sts_duration"]["mean"] == pytest.approx(1.525)


def test_push_recovery_score_per_controller():
    protocol = load_protocol("push_recovery")
    runs = []
    for controller, survived in (("hyon", 30), ("abi-farraj", 50)):
        for impulse in (10, 20, 30, 40, 50, 60):
            for rep in range(3):
                ok = impulse <= survived
                runs.append(
                    (
                        {
                            "controller": controller,
                            "push_impulse": impulse,
                            "push_direction": "forward",
                            "repetition": rep,
                        },
                        {
                            "push_recovered": pi(float(ok)),
                            "push_com_excursion": pi(0.001 * impulse),
                        },
                    )
                )
    score = summarize_experiment(protocol, runs)["score"]
    assert {g["group"]["controller"]: g["value"] for g in score["groups"]} == {
        "hyon": 30.0,
        "abi-farraj": 50.0,
    }
    assert score["value"] == 50.0


def test_condition_without_the_difficulty_variable_is_an_input_error():
    with pytest.raises(InputError) as err:
        summarize_experiment(load_protocol("sts_chair_height"), [({"repetition": 1}, {})])
    assert err.value.key == "chair_height_pct"


def test_inter_run_operators_on_known_values():
    runs = np.array([[1.0, 2.0], [1.0, np.nan], [3.0, 2.0], [np.nan, 5.0]])
    np.testing.assert_array_equal(aggregate(runs, 0, "mode"), [1.0, 2.0])  # NaN ignored
    np.testing.assert_allclose(aggregate(runs, 0, "mean"), [5 / 3, 3.0])
    np.testing.assert_allclose(aggregate(runs, 0, "std"), [np.std([1, 1, 3]), np.std([2, 2, 5])])


def test_importing_the_protocol_package_does_not_import_scipy_stats():
    code = "import sys, pi_algorithms.protocol; print('scipy.stats' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "False"
