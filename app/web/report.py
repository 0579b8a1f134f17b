"""The experiment report (``/experiments/{id}/report``): what one printable page shows, shaped
from the summary and the stored results (the page draws the plots from the same JSON the
experiment and run pages use).
"""

from __future__ import annotations

from sqlalchemy.orm import Session

from app.db.models import ACTIVE_STATUSES
from app.services import results, runs
from app.web import views


def aggregate_rows(summary: dict, protocol: dict) -> dict:
    """Every protocol PI's inter-run aggregates per level: ``{"levels": [...], "rows": [{"name",
    "unit", "cells": [{op: value} per level]}]}`` (ops as the protocol's ``inter_run`` lists them).
    """
    conditions = summary.get("conditions", [])
    units = views.pi_units(protocol)
    rows = []
    for pi in protocol.get("pis", []):
        cells = [
            {
                op: value
                for op, value in c["pis"].get(pi["name"], {}).items()
                if op not in ("unit", "n")
            }
            for c in conditions
        ]
        rows.append({"name": pi["name"], "unit": units[pi["name"]], "cells": cells})
    return {"levels": [c["level"] for c in conditions], "rows": rows}


def run_sections(session: Session, experiment_id: int, protocol: dict) -> list[dict]:
    """Per run of the experiment (retracted ones too, marked): the run, its status, its protocol
    PI rows (``views.pi_rows``), the seat-off time and the URL of its plot data (None without a
    per-frame table).
    """
    out = []
    for run in runs.list_runs(session, experiment_id, 10_000, 0).items:
        status = runs.run_status(run.jobs)
        values = results.run_results(session, run.id)[0] if status not in ACTIVE_STATUSES else {}
        main, _ = views.pi_rows(values, protocol.get("pis", []))
        metrics = views.metrics_file(run)
        out.append(
            {
                "run": {
                    "id": run.id,
                    "condition": run.condition,
                    "retracted_at": run.retracted_at,
                    "retract_reason": run.retract_reason,
                    "status": status,
                },
                "pis": main,
                "seat_off": views.scalar_value(values, views.SEAT_OFF_PI),
                "data_url": f"/runs/{run.id}/plot-data.json?v={metrics.file.sha256[:16]}"
                if metrics
                else None,
            }
        )
    return out
