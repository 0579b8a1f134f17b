"""CSV export of PI results, cells escaped against formula injection (CSV/spreadsheet injection).

Two layouts, both with the run's condition as one column per key (``chair_height_pct [% knee
height]``, ``repetition``), never as JSON inside a cell:

* long (``results_csv``): one row per (run, program, PI) with its type, unit and value (JSON for
  vectors and matrices): every stored value, losslessly;
* table (``results_table_csv``): one row per run, one column per scalar PI named ``name [unit]``
  and per entry of a labelled vector PI (``name[label] [unit]``), units as people read them
  (app.services.units); matrices and strings stay in the long layout.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable

from app.services.units import pretty_unit

_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def escape_cell(value) -> str:
    """A cell as text; text starting like a formula gets a leading ``'`` (numbers stay as is)."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, (int, float)):
        return repr(value)
    text = value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))
    return "'" + text if text.startswith(_FORMULA_START) else text


def header(name: str, unit: str | None) -> str:
    """``name [unit]`` (the unit as people read it), or ``name`` without a unit."""
    shown = pretty_unit(unit)
    return f"{name} [{shown}]" if shown else name


def _condition_keys(rows: list[dict]) -> list[str]:
    """The condition keys of the rows, in order of first appearance."""
    return list(dict.fromkeys(key for row in rows for key in (row["condition"] or {})))


def _write(head: list[str], body: Iterable[list]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([escape_cell(h) for h in head])
    writer.writerows([escape_cell(cell) for cell in row] for row in body)
    return out.getvalue()


def results_csv(rows: Iterable[dict], condition_units: dict[str, str] | None = None) -> str:
    """The long layout: ``run_id, <condition keys [unit]>, program, pi, type, unit, value``."""
    rows = list(rows)
    keys, units = _condition_keys(rows), condition_units or {}
    body = []
    for row in rows:
        doc = row["value"]
        body.append(
            [
                row["run_id"],
                *((row["condition"] or {}).get(k) for k in keys),
                row["program"],
                row["pi"],
                doc.get("type"),
                doc.get("unit"),
                doc.get("value", doc.get("values")),
            ]
        )
    return _write(
        [
            "run_id",
            *(header(k, units.get(k)) for k in keys),
            "program",
            "pi",
            "type",
            "unit",
            "value",
        ],
        body,
    )


def _columns(doc: dict, name: str) -> dict[str, object]:
    """The table columns of one PI value: ``{header: value}`` (empty for matrices and strings)."""
    if doc.get("type") == "scalar":
        return {header(name, doc.get("unit")): doc.get("value")}
    if doc.get("type") == "vector":
        values = doc.get("value") or []
        labels = doc.get("label") or [str(i) for i in range(len(values))]
        unit = doc.get("unit")
        pairs = zip(labels, values, strict=False)
        return {header(f"{name}[{label}]", unit): v for label, v in pairs}
    return {}


def results_table_csv(rows: Iterable[dict], condition_units: dict[str, str] | None = None) -> str:
    """The table layout: ``run_id, <condition keys [unit]>, <PI [unit]>...``, one row per run
    (PIs of every program, the first program's value where two wrote the same name).
    """
    rows = list(rows)
    keys, units = _condition_keys(rows), condition_units or {}
    runs: dict[int, dict] = {}
    for row in rows:
        entry = runs.setdefault(row["run_id"], {"condition": row["condition"] or {}, "values": {}})
        for column, value in _columns(row["value"], row["pi"]).items():
            entry["values"].setdefault(column, value)
    columns = sorted({c for entry in runs.values() for c in entry["values"]})
    body = [
        [
            run_id,
            *(entry["condition"].get(k) for k in keys),
            *(entry["values"].get(c) for c in columns),
        ]
        for run_id, entry in runs.items()
    ]
    return _write(["run_id", *(header(k, units.get(k)) for k in keys), *columns], body)
