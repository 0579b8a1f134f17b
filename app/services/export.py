"""CSV export of PI results, cells escaped against formula injection (CSV/spreadsheet injection)."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable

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


def results_csv(rows: Iterable[dict]) -> str:
    """One row per (run, program, PI): run_id, condition, program, pi, type, unit, value (JSON
    for non-scalars).
    """
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    header = ["run_id", "condition", "program", "pi", "type", "unit", "value"]
    writer.writerow(header)
    for row in rows:
        doc = row["value"]
        value = doc.get("value", doc.get("values"))
        writer.writerow(
            [
                escape_cell(row["run_id"]),
                escape_cell(row["condition"]),
                escape_cell(row["program"]),
                escape_cell(row["pi"]),
                escape_cell(doc.get("type")),
                escape_cell(doc.get("unit")),
                escape_cell(value),
            ]
        )
    return out.getvalue()
