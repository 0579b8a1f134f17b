"""Statistics across repetitions: sample SD, percentile-bootstrap intervals of the aggregates and
of the protocol score, and the leaderboard's ranks with ties, against analytic cases, scipy's
bootstrap and the scoring rule applied resample by resample.
"""

from __future__ import annotations

import numpy as np
import pytest
from helpers.protocol_runs import sts_runs

from pi_algorithms.protocol import load_protocol, summarize_experiment
from pi_algorithms.protocol.ranking import rank_scores
from pi_algorithms.protocol.report import summary_table
from pi_algorithms.protocol.statistics import (
    CONFIDENCE,
    RESAMPLES,
    SEED,
    bootstrap_interval,
    resample_indices,
    sample_sd,
    score_replicates,
    score_statistics,
)

Z975 = 1.959963984540054  # standard normal quantile at 0.975


def test_interval_of_the_mean_of_normal_samples_has_the_analytic_width():
    """Large n: the bootstrap interval of the mean is mean ± 1.96 s/√n (s the population-form SD
    the bootstrap estimates), i.e. ≈ 2·1.96·σ/√n.
    """
    sigma, n = 2.0, 1500
    x = np.random.default_rng(1).normal(3.0, sigma, n)
    low, high = bootstrap_interval(x, np.mean)
    assert high - low == pytest.approx(2 * Z975 * np.std(x) / np.sqrt(n), rel=0.06)
    assert high - low == pytest.approx(2 * Z975 * sigma / np.sqrt(n), rel=0.1)
    assert (low + high) / 2 == pytest.approx(np.mean(x), abs=0.1 * sigma / np.sqrt(n))


def test_interval_of_the_mean_covers_the_true_mean_at_the_stated_rate():
    """400 data sets of 25 normal samples at once (one column each): the 95 % intervals hold the
    true mean in 92-96 % of them (percentile intervals run slightly narrow at small n).
    """
    mu, sigma, n, sets = 1.0, 0.5, 25, 400
    x = np.random.default_rng(2).normal(mu, sigma, (n, sets))
    low, high = bootstrap_interval(x, np.mean, resamples=1000)
    assert low.shape == high.shape == (sets,)
    coverage = np.mean((low <= mu) & (mu <= high))
    assert 0.90 <= coverage <= 0.97, coverage
    width = np.mean(high - low)
    assert width == pytest.approx(2 * Z975 * sigma * np.sqrt((n - 1) / n) / np.sqrt(n), rel=0.08)


def test_interval_matches_scipy_bootstrap_on_known_data():
    """The same data through scipy.stats.bootstrap (percentile method) with a generator of the same
    seed: scipy draws its resamples as one (resamples, n) integer matrix too, so the bounds are
    the same to rounding, for the mean and for the SD.
    """
    stats = pytest.importorskip("scipy.stats")
    x = np.array([1.52, 1.61, 1.47, 1.58, 1.66, 1.49, 1.55, 1.71, 1.44, 1.60, 1.57, 1.63])
    for statistic in (np.mean, np.std):
        low, high = bootstrap_interval(x, statistic, resamples=2000, seed=SEED)
        ref = stats.bootstrap(
            (x,),
            statistic,
            n_resamples=2000,
            method="percentile",
            confidence_level=CONFIDENCE,
            random_state=np.random.default_rng(SEED),
        )
        assert (low, high) == pytest.approx(
            (ref.confidence_interval.low, ref.confidence_interval.high), rel=1e-12
        )
        assert low < statistic(x) < high


def test_undefined_with_one_run_and_degenerate_with_equal_runs():
    assert (
        bootstrap_interval(np.array([1.5]), np.mean) is None and sample_sd(np.array([1.5])) is None
    )
    assert bootstrap_interval(np.array([2.0, 2.0, 2.0]), np.mean) == (2.0, 2.0)
    assert sample_sd(np.array([1.0, 2.0, 3.0])) == pytest.approx(1.0)
    first, again = resample_indices(3), resample_indices(3)
    assert first.shape == (RESAMPLES, 3) and first is again and not first.flags.writeable


def test_summary_gives_sd_and_intervals_of_every_aggregate():
    p1 = load_protocol("sts_chair_height")
    runs = sts_runs({120: [1, 1, 1], 115: [1]})
    loads = [410.0, 455.0, 430.0]
    for (_, pis), load in zip(runs[:3], loads, strict=True):
        pis["chair_max_load"] = {"type": "scalar", "value": load}
    summary = summarize_experiment(p1, runs)
    assert summary["statistics"] == {
        "method": "percentile bootstrap",
        "resamples": RESAMPLES,
        "confidence": CONFIDENCE,
        "seed": summary["statistics"]["seed"],
        "sd": "sample standard deviation (n - 1 in the denominator)",
    }
    top, single = summary["conditions"]
    load = top["pis"]["chair_max_load"]
    assert load["sd"] == pytest.approx(np.std(loads, ddof=1)) and load["mean"] == pytest.approx(
        np.mean(loads)
    )
    assert set(load["ci"]) == {"mean", "max"}  # the mean, and the protocol's inter-run operators
    expected = bootstrap_interval(np.array(loads), np.nanmean)
    assert load["ci"]["mean"] == pytest.approx(list(expected))
    assert (
        min(loads) <= load["ci"]["mean"][0] < np.mean(loads) < load["ci"]["mean"][1] <= max(loads)
    )
    assert load["ci"]["max"][1] == max(loads)  # a resample's max is one of the loads
    assert (
        single["pis"]["sts_duration"]["sd"] is None and single["pis"]["sts_duration"]["ci"] is None
    )
    assert summary["score"]["value"] == 115.0
    assert summary["score"]["statistics"] == {"n": 1, "mean": None, "sd": None, "ci": None}  # "n=1"
    rows = summary_table(summary)  # summary.csv of `pibench protocol`: interval bounds as columns
    assert rows[0]["chair_max_load_mean_ci_low"] == load["ci"]["mean"][0]
    assert rows[0]["chair_max_load_sd"] == load["sd"]
    assert "sts_duration_mean_ci_high" not in rows[1]  # n=1: no interval (an empty cell)


def test_score_resamples_follow_the_scoring_rule():
    """Each bootstrap score equals summarize_experiment's score of the runs that resample drew;
    a level with 2 successes of 3 passes in (2/3)^3 of the resamples under the every-run rule.
    """
    p1 = load_protocol("sts_chair_height")
    outcomes = {120: [1, 1, 1], 115: [1, 1, 0], 110: [1, 1, 1], 105: [0, 1, 1]}
    runs = sts_runs(outcomes)
    ladder = [(float(level), np.array(ok, dtype=bool), 3) for level, ok in outcomes.items()]
    replicates = score_replicates([ladder], "lower")
    indices = resample_indices(3)
    for b in range(20):
        drawn = [
            (dict(runs[3 * k + i][0], repetition=j + 1), runs[3 * k + i][1])
            for k in range(len(outcomes))
            for j, i in enumerate(indices[b])
        ]
        expected = summarize_experiment(p1, drawn)["score"]["value"]
        assert replicates[b] == (np.inf if expected is None else expected)
    passing = (2 / 3) ** 3
    assert np.mean(replicates <= 110) == pytest.approx(
        passing, abs=3 * np.sqrt(passing * (1 - passing) / RESAMPLES)
    )
    stats = summarize_experiment(p1, runs)["score"]["statistics"]
    assert stats["n"] == 3 and stats["ci"] == [105.0, 120.0]
    assert stats["mean"] == pytest.approx(np.mean(replicates)) and stats["sd"] == pytest.approx(
        np.std(replicates, ddof=1)
    )
    # every level passed by every run: nothing varies
    assert summarize_experiment(p1, sts_runs({120: [1, 1], 115: [1, 1]}))["score"][
        "statistics"
    ] == {"n": 2, "mean": 115.0, "sd": 0.0, "ci": [115.0, 115.0]}
    # the easiest level failing in some resamples: the bound is "no level passed"
    assert score_statistics(
        score_replicates([[(120.0, np.array([1, 0, 1], bool), 3)]], "lower"), 3
    )["ci"] == [120.0, None]


def test_ranks_tie_equal_scores_and_overlapping_intervals():
    # lower is harder: 100 [95, 105] and 105 [100, 110] overlap -> tie;
    # 120 [115, 120] is clearly worse
    assert rank_scores(
        [105.0, 100.0, 120.0], [[100.0, 110.0], [95.0, 105.0], [115.0, 120.0]], "lower"
    ) == [(1, True), (1, True), (3, False)]
    # intervals undefined (n=1): only equal scores tie; no score -> no rank
    assert rank_scores([30.0, 50.0, 30.0, None], [None] * 4, "higher") == [
        (2, True),
        (1, False),
        (2, True),
        (None, False),
    ]
    # an interval reaching "no level passed" overlaps every worse score
    assert rank_scores([100.0, 120.0], [[100.0, None], [120.0, 120.0]], "lower") == [
        (1, True),
        (1, True),
    ]
