"""Statistics across the repetitions of a condition: sample SD and bootstrap confidence intervals.

The bootstrap is the percentile method (Efron & Tibshirani 1993, ch. 13): the runs of a condition
are resampled with replacement ``RESAMPLES`` times, the statistic is recomputed on every resample
and the interval is the ``(1 - CONFIDENCE) / 2`` and ``(1 + CONFIDENCE) / 2`` quantiles of those
values. All resamples are drawn at once as one ``(RESAMPLES, n)`` index matrix from a generator
seeded with ``SEED`` (the same ``n`` always gives the same resamples, so a summary is reproducible
and every PI of a condition is resampled over the same runs); statistics are reduced along the runs
axis of the ``(RESAMPLES, n, ...)`` array, with no Python loop over the resamples.

With fewer than two runs nothing varies between resamples: the SD and the interval are undefined
(None), shown as "n=1".
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from functools import lru_cache

import numpy as np

RESAMPLES = 2000
CONFIDENCE = 0.95
SEED = 20260115
#: what a summary states about its intervals (``summarize_experiment``'s ``statistics``)
METHOD = {
    "method": "percentile bootstrap",
    "resamples": RESAMPLES,
    "confidence": CONFIDENCE,
    "seed": SEED,
    "sd": "sample standard deviation (n - 1 in the denominator)",
}


@lru_cache(maxsize=64)
def resample_indices(n: int, resamples: int = RESAMPLES, seed: int = SEED) -> np.ndarray:
    """``(resamples, n)`` run indices drawn with replacement (read-only, cached per arguments)."""
    indices = np.random.default_rng(seed).integers(0, n, size=(resamples, n))
    indices.setflags(write=False)
    return indices


def sample_sd(values: np.ndarray) -> np.ndarray | float | None:
    """Sample standard deviation (ddof 1) over the runs axis 0, NaN ignored; None for n < 2."""
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        return None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a column with < 2 finite values -> NaN
        return np.nanstd(values, axis=0, ddof=1)


def bootstrap_interval(
    values: np.ndarray,
    statistic: Callable[..., np.ndarray],
    resamples: int = RESAMPLES,
    confidence: float = CONFIDENCE,
    seed: int = SEED,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Percentile-bootstrap interval ``(low, high)`` of ``statistic`` over the runs axis 0.

    Args:
        values: ``(n, ...)`` one row per run; trailing axes are treated element by element (a
            ``(n, k)`` array gives ``k`` intervals at once).
        statistic: a reducer called as ``statistic(array, axis=1)`` on the ``(resamples, n, ...)``
            resampled values, e.g. ``np.nanmean``.
        resamples: resamples drawn (``RESAMPLES``).
        confidence: coverage of the interval (``CONFIDENCE``).
        seed: seed of the resampling generator (``SEED``).

    Returns:
        ``(low, high)`` of shape ``values.shape[1:]``, None when ``n < 2``.
    """
    values = np.asarray(values, dtype=float)
    n = len(values)
    if n < 2:
        return None
    tail = (1.0 - confidence) / 2.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # resamples of NaN only give NaN, skipped
        replicates = statistic(values[resample_indices(n, resamples, seed)], axis=1)
        low, high = np.nanquantile(replicates, [tail, 1.0 - tail], axis=0)
    return low, high


def score_replicates(
    ladders: list[list[tuple[float, np.ndarray, int]]],
    harder: str,
    resamples: int = RESAMPLES,
    seed: int = SEED,
) -> np.ndarray:
    """The protocol score (hardest level passed) of every bootstrap resample, ``(resamples,)``.

    Args:
        ladders: one list per ``group_by`` group of ``(level, successes, required)`` per level,
            easiest first; ``successes`` ``(n,)`` bool per run of the level, ``required`` the runs
            that must succeed for the level to pass.
        harder: ``lower`` or ``higher`` (the protocol's ``scoring.harder``).
        resamples: resamples drawn (``RESAMPLES``).
        seed: seed of the resampling generator (``SEED``).

    The runs of each level are resampled (``resample_indices``); a resample's level passes when
    its resampled runs hold at least ``required`` successes, its group's walk stops at the first
    level that does not pass, and its score is the best group's last level passed: the rule of
    ``summarize_experiment`` applied to every resample. A resample in which no level passed
    scores the worst value, ``+inf`` when lower is harder, ``-inf`` when higher is harder.
    """
    worst = np.inf if harder == "lower" else -np.inf
    better = np.minimum if harder == "lower" else np.maximum
    best = np.full(resamples, worst)
    for ladder in ladders:
        walking = np.ones(resamples, dtype=bool)
        reached = np.full(resamples, worst)
        for level, successes, required in ladder:
            counts = np.asarray(successes, dtype=bool)[
                resample_indices(len(successes), resamples, seed)
            ].sum(axis=1)
            walking &= counts >= required
            reached = np.where(walking, level, reached)
        best = better(best, reached)
    return best


def score_statistics(replicates: np.ndarray, n_min: int, confidence: float = CONFIDENCE) -> dict:
    """Mean, SD and percentile interval of the bootstrap scores (``score_replicates``).

    ``n_min``: the fewest runs of any level; below 2 everything but ``n`` is None. The mean and SD
    are over the resamples in which a level passed; the interval is ``[low, high]`` in level
    values, a bound of None meaning "no level passed" (the quantile fell on such resamples).
    """
    if n_min < 2:
        return {"n": n_min, "mean": None, "sd": None, "ci": None}
    tail = (1.0 - confidence) / 2.0
    bounds = np.quantile(replicates, [tail, 1.0 - tail], method="inverted_cdf")  # observed levels
    passed = replicates[np.isfinite(replicates)]
    return {
        "n": n_min,
        "mean": float(np.mean(passed)) if len(passed) else None,
        "sd": float(np.std(passed, ddof=1)) if len(passed) > 1 else None,
        "ci": [float(b) if np.isfinite(b) else None for b in np.sort(bounds)],
    }
