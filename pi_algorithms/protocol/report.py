"""Files of a protocol result: EUROBENCH YAML aggregates, summary.csv, summary.json and a PNG plot.

Layout of ``out_dir``:

- ``<run>/<pi>.yaml``: the per-run PIs (written by the programs, see ``runner``);
- ``aggregates/<pi>_<operator>.yaml``: a EUROBENCH ``vector`` per inter-run operator of each PI,
  one value per condition, labelled ``variable=value, ...`` (scalar PIs; NaN when undefined);
- ``aggregates/protocol_score.yaml``: the score (``scalar``; one ``vector`` entry per group when
  the protocol groups, e.g. per controller) and ``protocol_score_rule.yaml`` (``string``);
- ``summary.csv``: one row per condition (controlled variables, runs, successes, achieved, then
  ``<pi>_<operator>`` columns); ``summary.json``: ``summarize_experiment``'s dict plus run errors;
- ``summary.png``: the protocol's ``plot`` PIs (mean +- std over repetitions) against the level.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from pi_algorithms.outputs import scalar, string, vector, write_pi
from pi_algorithms.protocol.schema import Protocol


def _label(condition: dict) -> str:
    return ", ".join(
        f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in condition.items()
    )


def _float_or_nan(value) -> float:
    return (
        float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else np.nan
    )


def summary_table(summary: dict) -> pd.DataFrame:
    """One row per condition of a ``summarize_experiment`` result (scalar aggregates only)."""
    rows = []
    for c in summary["conditions"]:
        row = {
            **c["condition"],
            "n_runs": c["n_runs"],
            "successes": c["successes"],
            "achieved": c["achieved"],
        }
        for pi, entry in c["pis"].items():
            for op, value in entry.items():
                if op not in ("n", "unit") and not isinstance(value, list):
                    row[f"{pi}_{op}"] = _float_or_nan(value)
        rows.append(row)
    return pd.DataFrame(rows)


def write_aggregates(summary: dict, protocol: Protocol, out_dir: Path) -> list[Path]:
    """EUROBENCH YAML files of the inter-run aggregates and the score (see module docstring)."""
    folder = Path(out_dir) / "aggregates"
    labels = [_label(c["condition"]) for c in summary["conditions"]]
    paths = []
    for spec in protocol.pis:
        for _, op in spec.inter_run:
            values = [
                _float_or_nan(c["pis"].get(spec.name, {}).get(op)) for c in summary["conditions"]
            ]
            unit = f"({spec.unit})^2" if op == "var" else spec.unit
            paths.append(
                write_pi(folder, f"{spec.name}_{op}", vector(values, label=labels, unit=unit))
            )
    score = summary["score"]
    if score["groups"]:
        doc = vector([_float_or_nan(g["value"]) for g in score["groups"]],
                     label=[_label(g["group"]) for g in score["groups"]], unit=score["unit"])
    else:
        doc = scalar(_float_or_nan(score["value"]), unit=score["unit"])
    paths.append(write_pi(folder, "protocol_score", doc))
    paths.append(write_pi(folder, "protocol_score_rule", string(score["rule"])))
    return paths


def plot_summary(summary: dict, protocol: Protocol, path: Path) -> Path:
    """PNG of the protocol's ``plot`` PIs (mean +- std) against the difficulty level, per group."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(protocol.plot) or [protocol.pis[0].name]
    fig, axes = plt.subplots(1, len(names), figsize=(4.2 * len(names), 3.4), squeeze=False)
    groups: dict[str, list[dict]] = {}
    for c in summary["conditions"]:
        groups.setdefault(_label(c["group"]), []).append(c)
    variable = summary["difficulty"]["variable"]
    for ax, name in zip(axes[0], names, strict=True):
        spec = protocol.pi(name)
        for label, conditions in groups.items():
            level = np.array([c["level"] for c in conditions], dtype=float)
            mean = np.array([_float_or_nan(c["pis"].get(name, {}).get("mean")) for c in conditions])
            std = np.array([_float_or_nan(c["pis"].get(name, {}).get("std")) for c in conditions])
            ax.errorbar(
                level, mean, yerr=np.nan_to_num(std), marker="o", capsize=3, label=label or None
            )
        if summary["difficulty"]["harder"] == "lower":
            ax.invert_xaxis()
        score = summary["score"]["value"]
        if score is not None and not isinstance(score, str):
            ax.axvline(score, color="0.5", linestyle="--", linewidth=1)
        ax.set_xlabel(f"{variable} [{summary['difficulty']['unit']}]")
        ax.set_title(f"{name} [{spec.unit}]", fontsize=9)
        ax.grid(alpha=0.3)
        if any(groups):
            ax.legend(fontsize=7)
    fig.suptitle(
        f"{protocol.name}: score {summary['score']['value']} {summary['score']['unit']}",
        fontsize=10,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def write_report(
    summary: dict, protocol: Protocol, out_dir: str | Path, errors: dict[str, list[str]]
) -> list[Path]:
    """All result files of a protocol (module docstring); returns their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = write_aggregates(summary, protocol, out_dir)
    table = out_dir / "summary.csv"
    summary_table(summary).to_csv(table, index=False)
    doc = out_dir / "summary.json"
    doc.write_text(json.dumps({**summary, "errors": errors}, indent=1))
    return [*paths, table, doc, plot_summary(summary, protocol, out_dir / "summary.png")]
