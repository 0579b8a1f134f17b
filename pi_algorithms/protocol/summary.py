"""Inter-run aggregation per condition and the protocol score, from EUROBENCH PI values."""

from __future__ import annotations

import math

import numpy as np

from pi_algorithms.errors import InputError
from pi_algorithms.protocol import statistics
from pi_algorithms.protocol.schema import Protocol

#: a run succeeded when its success PI (scalar 0/1) is at least this
SUCCESS_THRESHOLD = 0.5


def _mode(a: np.ndarray, axis: int) -> np.ndarray:
    """Most frequent value along ``axis``, NaN ignored (scipy.stats, imported here: importing it
    costs the service's start-up ~0.3 s and only ``mode`` needs it).
    """
    from scipy import stats

    return stats.mode(a, axis=axis, nan_policy="omit", keepdims=False).mode


_REDUCERS = {
    "mean": np.nanmean,
    "median": np.nanmedian,
    "std": np.nanstd,  # population std (ddof 0), as numpy and the EUROBENCH platform
    "var": np.nanvar,
    "min": np.nanmin,
    "max": np.nanmax,
    "sum": np.nansum,
    "mode": _mode,
}


def aggregate(values: np.ndarray, axis: int, operator: str):
    """One inter-run operator over stacked run values (runs first); NaN values are ignored."""
    if operator == "none":
        return values
    if operator == "abs":
        return np.abs(values)
    if np.all(np.isnan(values)):
        return np.full(np.delete(values.shape, axis), np.nan) if values.ndim > 1 else np.nan
    return _REDUCERS[operator](values, axis=axis)


def _json(value):
    """Numbers and arrays as JSON-ready Python values (NaN/inf -> None)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        x = float(arr)
        return x if math.isfinite(x) else None
    return [_json(v) for v in arr]


def _numeric(pi: dict) -> np.ndarray | None:
    """The numeric value of a EUROBENCH PI dict (scalar/vector/matrix), None for other types."""
    if pi.get("type") not in ("scalar", "vector", "matrix"):
        return None
    value = pi.get("value")
    return np.asarray(np.nan if value is None else value, dtype=float)


def _level_key(protocol: Protocol, condition: dict, index: int) -> tuple:
    key = []
    for var in protocol.controlled_variables:
        if var.name not in condition:
            if var.name == protocol.scoring.variable or var.name in protocol.scoring.group_by:
                raise InputError(f"run {index}: condition lacks '{var.name}'", key=var.name)
            key.append(None)
            continue
        value = condition[var.name]
        key.append(
            float(value)
            if isinstance(value, (int, float)) and not isinstance(value, bool)
            else value
        )
    return tuple(key)


def _aggregate_pis(protocol: Protocol, pis_of_runs: list[dict]) -> dict:
    out = {}
    for spec in protocol.pis:
        values = [_numeric(p[spec.name]) for p in pis_of_runs if spec.name in p]
        values = [v for v in values if v is not None]
        if not values or len({v.shape for v in values}) != 1:
            out[spec.name] = {"n": len(values)}
            continue
        stacked = np.stack(values)
        entry = {"n": int(np.sum(np.any(np.isfinite(stacked.reshape(len(values), -1)), axis=1)))}
        for axis, op in spec.inter_run:
            entry[op] = _json(aggregate(stacked, axis, op))
        entry["unit"] = spec.unit
        reducing = [op for axis, op in spec.inter_run if axis == 0]
        entry.update(_repetition_statistics(stacked, reducing))
        out[spec.name] = entry
    return out


def _repetition_statistics(stacked: np.ndarray, operators: list[str]) -> dict:
    """``sd`` (sample SD) and ``ci`` (``{operator: [low, high]}``, bootstrap) across the runs of a
    condition for the mean and every reducing inter-run operator of the PI (``statistics``); both
    None with fewer than two runs holding a finite value (rows of NaN only are left out).
    """
    finite = stacked[np.any(np.isfinite(stacked.reshape(len(stacked), -1)), axis=1)]
    if len(finite) < 2:
        return {"sd": None, "ci": None}
    reducing = [op for op in dict.fromkeys(["mean", *operators]) if op in _BOOTSTRAPPED]
    intervals = {op: statistics.bootstrap_interval(finite, _REDUCERS[op]) for op in reducing}
    return {"sd": _json(statistics.sample_sd(finite)),
            "ci": {op: [_json(low), _json(high)] for op, (low, high) in intervals.items()}}


#: inter-run operators whose bootstrap interval is given (``mode`` has no vectorised reducer)
_BOOTSTRAPPED = ("mean", "median", "std", "var", "min", "max", "sum")


def _succeeded(pis: dict, success_pi: str) -> bool:
    value = _numeric(pis.get(success_pi, {}))
    return value is not None and value.ndim == 0 and bool(value >= SUCCESS_THRESHOLD)


def summarize_experiment(protocol: Protocol, runs: list[tuple[dict, dict[str, dict]]]) -> dict:
    """Per-condition inter-run aggregates and the protocol score (JSON-ready).

    ``runs``: ``(condition, pis)`` per run, ``pis`` mapping PI name -> EUROBENCH value dict. Runs
    with equal controlled variables form one condition (``repetition`` and other keys are ignored).
    The score (see :class:`~pi_algorithms.protocol.schema.Scoring`) walks the levels from the
    easiest and stops at the first level not achieved: a level is achieved when every one of its
    runs succeeded (or at least ``min_successes`` when the protocol sets it); its value is the last
    level passed (None when the easiest level fails), per ``group_by`` group.
    """
    scoring = protocol.scoring
    names = [v.name for v in protocol.controlled_variables]
    level_index = names.index(scoring.variable)
    group_index = [names.index(g) for g in scoring.group_by]
    by_condition: dict[tuple, list[dict]] = {}
    for i, (condition, pis) in enumerate(runs):
        by_condition.setdefault(_level_key(protocol, condition, i), []).append(pis)

    reverse = scoring.harder == "lower"  # easiest first
    def order(key: tuple) -> tuple:
        return tuple(str(key[g]) for g in group_index), -key[level_index] if reverse else key[
            level_index
        ]

    ordered = sorted(by_condition, key=order)
    conditions = []
    for key in ordered:
        pis_of_runs = by_condition[key]
        successes = sum(_succeeded(p, scoring.success_pi) for p in pis_of_runs)
        required = len(pis_of_runs) if scoring.min_successes is None else scoring.min_successes
        conditions.append({
            "condition": {n: v for n, v in zip(names, key, strict=True) if v is not None},
            "level": key[level_index],
            "group": {names[g]: key[g] for g in group_index},
            "n_runs": len(pis_of_runs),
            "successes": successes,
            "required": required,
            "achieved": successes >= required,
            "pis": _aggregate_pis(protocol, pis_of_runs),
        })

    quota = "every run" if scoring.min_successes is None else f">= {scoring.min_successes} runs"
    groups: dict[tuple, float | None] = {}
    stopped: set[tuple] = set()
    for c in conditions:
        g = tuple(c["group"].values())
        groups.setdefault(g, None)
        if g in stopped:
            continue
        if c["achieved"]:
            groups[g] = c["level"]
        else:
            stopped.add(g)
    group_scores = [
        {"group": dict(zip(scoring.group_by, g, strict=True)), "value": v}
        for g, v in groups.items()
    ]
    passed = [s["value"] for s in group_scores if s["value"] is not None]
    best = (min(passed) if reverse else max(passed)) if passed else None
    return {
        "protocol": protocol.id,
        "difficulty": {
            "variable": scoring.variable,
            "harder": scoring.harder,
            "unit": scoring.unit,
        },
        "conditions": conditions,
        "score": {
            "value": best,
            "unit": scoring.unit,
            "rule": f"{scoring.rule}: hardest {scoring.variable} with {quota} successful, "
            f"levels walked from the easiest until the first failure",
            "groups": group_scores if scoring.group_by else [],
            "statistics": _score_statistics(protocol, conditions, by_condition, ordered),
        },
        "statistics": statistics.METHOD,
    }


def _score_statistics(protocol: Protocol, conditions: list[dict],
                      by_condition: dict[tuple, list[dict]],
                      ordered: list[tuple]) -> dict:
    """Bootstrap mean, SD and interval of the score (``statistics.score_replicates``): the runs
    of every level resampled, the walk and the quota of ``summarize_experiment`` applied to each
    resample.
    """
    if not conditions:
        return statistics.score_statistics(np.empty(0), 0)
    ladders: dict[tuple, list] = {}
    for key, condition in zip(ordered, conditions, strict=True):
        successes = [_succeeded(p, protocol.scoring.success_pi) for p in by_condition[key]]
        ladders.setdefault(tuple(condition["group"].values()), []).append(
            (condition["level"], np.array(successes), condition["required"]))
    replicates = statistics.score_replicates(list(ladders.values()), protocol.scoring.harder)
    return statistics.score_statistics(replicates, min(c["n_runs"] for c in conditions))
