"""Ranks of protocol scores with ties: a robot is ranked below only the robots clearly better.

``rank = 1 + (number of entries clearly better)``, where an entry is clearly better than another
when its score is harder and, when both have a bootstrap interval
(``statistics.score_statistics``), the two intervals do not overlap. Equal scores, and scores
whose intervals overlap, thus share a rank: a tie. Entries without a score (no level passed) get
no rank. The rank does not depend on the order of the entries.
"""

from __future__ import annotations

import math


def _interval(ci: list | None) -> tuple[float, float] | None:
    """``[low, high]`` with None bounds ("no level passed", the worst end) as -inf / +inf."""
    if ci is None:
        return None
    low, high = ci
    return (-math.inf if low is None else low, math.inf if high is None else high)


def _clearly_better(a: tuple, b: tuple, harder_lower: bool) -> bool:
    (score_a, ci_a), (score_b, ci_b) = a, b
    harder = score_a < score_b if harder_lower else score_a > score_b
    if not harder:
        return False
    if ci_a is None or ci_b is None:
        return True
    return ci_a[1] < ci_b[0] or ci_b[1] < ci_a[0]


def rank_scores(
    scores: list[float | None], intervals: list[list | None], harder: str
) -> list[tuple[int | None, bool]]:
    """``(rank, tie)`` per entry, in the order given: ``rank`` None for an entry without a score,
    ``tie`` True when another entry has the same rank.
    """
    harder_lower = harder == "lower"
    entries = [(s, _interval(ci)) for s, ci in zip(scores, intervals, strict=True)]
    ranks = [
        None
        if s is None
        else 1
        + sum(
            other[0] is not None and _clearly_better(other, (s, ci), harder_lower)
            for other in entries
        )
        for s, ci in entries
    ]
    return [(r, r is not None and ranks.count(r) > 1) for r in ranks]
