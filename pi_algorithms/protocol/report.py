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

import csv
import json
import math
from pathlib import Path

import numpy as np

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


def summary_table(summary: dict) -> list[dict]:
    """One row (column -> value) per condition of a ``summarize_experiment`` result: controlled
    variables, runs, successes, achieved, then the scalar aggregates ``<pi>_<operator>`` (NaN when
    undefined) and the bootstrap interval of each as ``<pi>_<operator>_ci_low`` / ``_ci_high``
    (only where there is one).
    """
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
                if op not in ("n", "unit", "ci") and not isinstance(value, list):
                    row[f"{pi}_{op}"] = _float_or_nan(value)
            for op, bounds in (entry.get("ci") or {}).items():  # bootstrap intervals (n >= 2)
                if not isinstance(bounds[0], list):
                    row[f"{pi}_{op}_ci_low"], row[f"{pi}_{op}_ci_high"] = map(_float_or_nan, bounds)
        rows.append(row)
    return rows


def write_summary_csv(rows: list[dict], path: Path) -> Path:
    """``summary_table`` rows as CSV: the columns in the order they first appear, an empty cell
    for a missing or NaN value (as pandas writes them).
    """
    columns = list(dict.fromkeys(key for row in rows for key in row))

    def cell(value) -> str:
        return "" if isinstance(value, float) and math.isnan(value) else str(value)

    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([cell(row.get(name, math.nan)) for name in columns] for row in rows)
    return path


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
        doc = vector(
            [_float_or_nan(g["value"]) for g in score["groups"]],
            label=[_label(g["group"]) for g in score["groups"]],
            unit=score["unit"],
        )
    else:
        doc = scalar(_float_or_nan(score["value"]), unit=score["unit"])
    paths.append(write_pi(folder, "protocol_score", doc))
    paths.append(write_pi(folder, "protocol_score_rule", string(score["rule"])))
    return paths


def plot_summary(summary: dict, protocol: Protocol, path: Path) -> Path:
    """PNG of the protocol's ``plot`` PIs (mean +- std, one colour per group) against the
    difficulty level, the score as a dashed line (``outputs.raster``).
    """
    from pi_algorithms.outputs.raster import COLORS, Canvas, Panel, limits

    names = list(protocol.plot) or [protocol.pis[0].name]
    canvas = Canvas(420 * len(names), 340)
    groups: dict[str, list[dict]] = {}
    for c in summary["conditions"]:
        groups.setdefault(_label(c["group"]), []).append(c)
    difficulty, score = summary["difficulty"], summary["score"]
    levels = [float(c["level"]) for c in summary["conditions"]]
    xlim = limits(
        np.array(levels + ([score["value"]] if isinstance(score["value"], (int, float)) else []))
    )
    if difficulty["harder"] == "lower":
        xlim = xlim[::-1]
    for k, name in enumerate(names):
        spec = protocol.pi(name)
        series = []
        for label, conditions in groups.items():
            level = np.array([c["level"] for c in conditions], dtype=float)
            mean = np.array([_float_or_nan(c["pis"].get(name, {}).get("mean")) for c in conditions])
            std = np.nan_to_num(
                np.array([_float_or_nan(c["pis"].get(name, {}).get("std")) for c in conditions])
            )
            series.append((label, level, mean, std))
        ylim = limits(*(m - s for _, _, m, s in series), *(m + s for _, _, m, s in series))
        panel = Panel(canvas, (70 + 420 * k, 58, 330, 222), xlim, ylim)
        panel.grid()
        if isinstance(score["value"], (int, float)):
            panel.vline(float(score["value"]), dash=5.0)
        for (_, level, mean, std), color in zip(series, COLORS, strict=False):
            panel.error_bars(level, mean - std, mean + std, color)
            panel.line(level, mean, color, 1.5)
            panel.markers(level, mean, color)
        panel.finish(
            f"{difficulty['variable']} [{difficulty['unit']}]", title=f"{name} [{spec.unit}]"
        )
        if any(groups):
            canvas.legend(
                (70 + 420 * k + 326, 62),
                [
                    (label, color, "line")
                    for (label, *_), color in zip(series, COLORS, strict=False)
                ],
                columns=1,
                points=7,
            )
    canvas.text(
        (canvas.width / 2, 4),
        f"{protocol.name}: score {score['value']} {score['unit']}",
        10,
        anchor="mt",
    )
    return canvas.save(path)


def write_report(
    summary: dict, protocol: Protocol, out_dir: str | Path, errors: dict[str, list[str]]
) -> list[Path]:
    """All result files of a protocol (module docstring); returns their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = write_aggregates(summary, protocol, out_dir)
    table = out_dir / "summary.csv"
    write_summary_csv(summary_table(summary), table)
    doc = out_dir / "summary.json"
    doc.write_text(json.dumps({**summary, "errors": errors}, indent=1))
    return [*paths, table, doc, plot_summary(summary, protocol, out_dir / "summary.png")]
