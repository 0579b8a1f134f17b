"""Synthetic experiment results for the protocol summary tests: runs of a sit-to-stand ladder
with chosen successes, as ``summarize_experiment`` takes them.
"""

from __future__ import annotations


def pi(value):
    return {"type": "scalar", "value": value}


def sts_runs(successes: dict[int, list[int]], variable="chair_height_pct"):
    runs = []
    for level, outcome in successes.items():
        for rep, ok in enumerate(outcome, start=1):
            condition = {
                "chair_height_pct": 120,
                "foot_position_pct": 25,
                variable: level,
                "repetition": rep,
            }
            runs.append((condition, {"sts_success": pi(ok), "sts_duration": pi(1.5 + 0.01 * rep),
                                     "computation_notes": {"type": "string", "value": "x"}}))
    return runs
