"""Why a generated run failed, in one line, from the condition.yaml its worker wrote.

``pibench generate`` prints it under the progress bar for every failed run, so that a ladder
that stops at its first failed level says which level and why (instead of a bar left at "7/8").
Keys read (all optional, as the scenarios write them): ``outcome``, ``fall_time`` (s, data
clock), ``max_torque_ratio`` and ``saturation_fraction`` (per joint group: max |τ|/τ_max and the
share of the motion's control steps at the limit), ``min_cop_margin`` (m, ≤ 0: the CoP reached
the sole edge), ``qp_relaxed_updates`` (control updates whose wrench-distribution QP was
infeasible and solved relaxed).
"""

from __future__ import annotations

import sys
from pathlib import Path

import yaml
from tqdm import tqdm

#: outcomes whose word alone does not say what went wrong
EXPLAINED = {"moving": "moving at the end (the CoM not at rest)"}
#: max |τ|/τ_max from which a joint group counts as at its torque limit
AT_LIMIT = 0.999


def failure_reason(condition: dict) -> str:
    """One line on why the run of this condition.yaml content failed (its outcome first)."""
    outcome = str(condition.get("outcome") or "failed")
    parts = [EXPLAINED.get(outcome, outcome)]
    if condition.get("fall_time") is not None:
        parts[0] += f" at t = {condition['fall_time']:.2f} s"
    ratios = condition.get("max_torque_ratio") or {}
    saturated = condition.get("saturation_fraction") or {}
    limits = [
        f"{group} {saturated[group]:.0%} of the motion" if group in saturated else group
        for group, ratio in ratios.items()
        if ratio is not None and ratio >= AT_LIMIT
    ]
    if limits:
        parts.append("at the torque limit: " + ", ".join(limits))
    margin = condition.get("min_cop_margin")
    if margin is not None and margin <= 0:
        parts.append("CoP reached the sole edge")
    if condition.get("qp_relaxed_updates"):
        parts.append(f"wrench QP infeasible in {condition['qp_relaxed_updates']} control updates")
    return "; ".join(parts)


def run_failure(run_dir: Path) -> str:
    """``<run folder name>: <failure_reason>`` from the run's condition.yaml."""
    condition = yaml.safe_load((run_dir / "condition.yaml").read_text())
    return f"{run_dir.name}: {failure_reason(condition)}"


def report_failure(label: str, run_dir: Path) -> None:
    """Print ``<label>: <run_failure>`` to stderr above the progress bars (stdout keeps the
    results: scores, figure paths).
    """
    tqdm.write(f"{label}: {run_failure(run_dir)}", file=sys.stderr)
