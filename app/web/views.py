"""Template helpers: Jinja filters and the shaping of service objects into what pages show."""

from __future__ import annotations

import math
from collections.abc import Sequence
from datetime import datetime
from numbers import Real
from typing import Any

from markupsafe import Markup

from app.services.results import METRICS_CSV
from app.services.units import pretty_unit

#: EUROBENCH vector/matrix values longer than this are summarised, not listed
MAX_LISTED = 6
#: the scalar PI (s, kinematic clock) whose instant the run plots mark
SEAT_OFF_PI = "sts_seat_off_time"


def num(value: Any, digits: int = 3) -> Any:
    """A number with ``digits`` significant digits ('—' for None/NaN); other values unchanged."""
    if value is None:
        return "—"
    if isinstance(value, bool) or not isinstance(value, Real):
        return value
    if isinstance(value, int):
        return str(value)
    number = float(value)
    if not math.isfinite(number):
        return "—"
    return f"{number:.{digits}g}" if abs(number) < 1e5 else f"{number:.{digits}e}"


def when(value: datetime | str | None) -> Markup | str:
    """A timestamp (UTC as stored) as ``<time datetime="ISO">YYYY-MM-DD HH:MM</time>``; '—' for
    None.

    The ``<time>`` element is what screenshots freeze (tests/service/test_web_pages.py: ``shoot``).
    """
    if value is None:
        return "—"
    if isinstance(value, str):
        value = datetime.fromisoformat(value)
    return Markup('<time datetime="{}">{}</time>').format(value.isoformat(timespec="seconds"),
                                                          value.strftime("%Y-%m-%d %H:%M"))


def label(key: str) -> str:
    """'chair_height_pct' -> 'Chair height pct'."""
    text = str(key).replace("_", " ").strip()
    return text[:1].upper() + text[1:]


def display_value(pi: dict) -> str:
    """A EUROBENCH PI value as one short string (vectors listed up to MAX_LISTED entries)."""
    kind = pi.get("type")
    if kind == "scalar":
        return num(pi.get("value"), 4)
    if kind == "string":
        return str(pi.get("value"))
    if kind == "vector":
        values = list(pi.get("value") or [])
        labels = pi.get("label") or [None] * len(values)
        if len(values) > MAX_LISTED:
            finite = [v for v in values if isinstance(v, Real) and math.isfinite(v)]
            span = f", {num(min(finite))} … {num(max(finite))}" if finite else ""
            return f"{len(values)} values{span}"
        return ", ".join(
            f"{lab}: {num(v)}" if lab else num(v) for lab, v in zip(labels, values, strict=True)
        )
    if kind == "matrix":
        rows = pi.get("value") or []
        return f"{len(rows)} × {len(rows[0]) if rows else 0} matrix"
    if kind == "vector_of_vector":
        return f"{len(pi.get('values') or [])} vectors"
    if kind == "vector_of_matrix":
        return f"{len(pi.get('value') or [])} matrices"
    return str(pi.get("value", ""))


def pi_rows(results: dict[str, dict], protocol_pis: list[dict]) -> tuple[list[dict], list[dict]]:
    """The PI table: (rows of the protocol's PIs in its order, rows of every other stored PI).

    A row is name, type, display value, unit (the value's own, else the protocol's); a protocol PI
    with no stored value gets the value 'not computed'.
    """
    def row(name: str, pi: dict | None, unit: str = "") -> dict:
        if pi is None:
            return {"name": name, "type": "—", "display": "not computed", "unit": unit}
        return {"name": name, "type": pi.get("type", "?"), "display": display_value(pi),
                "unit": pi.get("unit") or unit}

    listed = [p["name"] for p in protocol_pis]
    main = [row(p["name"], results.get(p["name"]), p.get("unit", "")) for p in protocol_pis]
    others = [row(name, pi) for name, pi in sorted(results.items()) if name not in listed]
    return main, others


#: captions (with units) of the robot facts the service derives; others get label(key)
FACT_LABELS = {
    "robotname": "Name (robot.yaml)",
    "mass_model": "Mass, URDF [kg]",
    "mass_nominal": "Mass, nominal (robot.yaml) [kg]",
    "dof": "Degrees of freedom (nv, incl. 6 of the base)",
    "actuated_joints": "Actuated joints",
    "leg_length": "Leg length [m]",
    "knee_height": "Knee height [m]",
}


def split_facts(facts: dict) -> tuple[list[tuple[str, Any]], list[tuple[str, list]]]:
    """Robot facts as (scalars, lists) of (caption, value): dicts become one scalar per entry
    ('Foot frames left'), lists are kept whole.
    """
    scalars, lists = [], []
    for key, value in facts.items():
        caption = FACT_LABELS.get(key, label(key))
        if isinstance(value, dict):
            scalars += [(f"{caption} {sub}", v) for sub, v in value.items()]
        elif isinstance(value, (list, tuple)):
            lists.append((caption, list(value)))
        else:
            scalars.append((caption, value))
    return scalars, lists


def scalar_value(results: dict[str, dict], name: str) -> float | None:
    """The value of scalar PI ``name`` when present and finite, else None."""
    pi = results.get(name) or {}
    value = pi.get("value")
    if pi.get("type") == "scalar" and isinstance(value, Real) and math.isfinite(value):
        return float(value)
    return None


#: inputs a protocol requires that come with the robot or the condition form, not the run upload
NOT_UPLOADED_WITH_RUN = ("robot.yaml", "*.urdf", "condition.yaml")


def run_files(required: list[str]) -> list[str]:
    """The protocol's required inputs a user uploads per run (robot files and condition
    excluded).
    """
    return [name for name in required if name not in NOT_UPLOADED_WITH_RUN]


def metrics_file(run):
    """The run's ``metrics.csv`` output link, None before a PI program wrote it."""
    return next((f for f in run.files if f.kind == "output" and f.name == METRICS_CSV), None)


def job_rows(jobs) -> list[dict]:
    """The run page's job table: id, program, status, attempts, duration (s, None while
    unknown), exit code, program version, log and error.
    """
    return [{"id": j.id, "pi_program": j.pi_program, "status": j.status, "attempts": j.attempts,
             "duration": (j.finished_at - j.started_at).total_seconds()
             if j.started_at and j.finished_at else None,
             "exit_code": j.exit_code, "program_version": j.program_version, "log": j.log,
             "error": j.error} for j in jobs]


def difficulty(protocol: dict) -> dict:
    """The variable a protocol scores by and its unit: ``{"name", "unit"}``."""
    scoring = protocol.get("scoring", {})
    variables = {v["name"]: v for v in protocol.get("controlled_variables", [])}
    name = scoring.get("variable", "")
    return {"name": name, "unit": scoring.get("unit") or variables.get(name, {}).get("unit", "")}


def plotted_pis(protocol: dict, default_count: int = 4) -> list[str]:
    """The PIs the experiment summary plots against the level: the protocol's ``plot`` list, else
    its first PIs.
    """
    return protocol.get("plot") or [p["name"] for p in protocol.get("pis", [])][:default_count]


def pi_units(protocol: dict) -> dict[str, str]:
    """The protocol's PIs' units as people read them (app.services.units), by PI name."""
    return {p["name"]: pretty_unit(p.get("unit")) for p in protocol.get("pis", [])}


def validation_message(errors: Sequence[Any]) -> str:
    """FastAPI's request validation errors as one sentence: "run_id 'abc': Input should be ..."."""
    parts = []
    for error in errors:
        name = ".".join(str(p) for p in error.get("loc", ()) if p not in ("path", "query", "body"))
        parts.append(f"{name} {error.get('input')!r}: {error.get('msg', 'invalid')}")
    return "; ".join(parts) or "invalid request"


FILTERS = {"num": num, "when": when, "label": label, "unit": pretty_unit}
