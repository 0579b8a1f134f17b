"""Stored PI values and output files of runs, as JSON or escaped CSV.

Every value is kept per program. The bundled PI programs write disjoint PI names
(tests/pi_core/test_protocol_program_names.py); should two programs still write the same name (a
lab's own program, say), the merged view takes it from the protocol's programs in ``pi_algo`` order
first, then from the service's base programs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import orjson
from sqlalchemy import select
from sqlalchemy.orm import Session

from app.core.errors import NotFound
from app.db.models import Experiment, Protocol, Result, Run, RunFile, StoredFile
from app.services.experiments import get_experiment
from app.services.runs import get_run
from app.storage.names import safe_name
from pi_algorithms.outputs.metrics_table import read_metrics_csv

METRICS_CSV = "metrics.csv"


def precedence(session: Session, run: Run) -> list[str]:
    """The run's programs, most authoritative first."""
    protocol_id = session.scalar(
        select(Experiment.protocol_id).where(Experiment.id == run.experiment_id)
    )
    preferred = session.get_one(Protocol, protocol_id).pi_programs
    return [*preferred, *(j.pi_program for j in run.jobs if j.pi_program not in preferred)]


def merge(by_program: dict[str, dict[str, dict]], order: list[str]) -> dict[str, dict]:
    """One value per PI name: the first program of ``order`` that wrote it wins."""
    merged: dict[str, dict] = {}
    for program in order:
        for name, value in by_program.get(program, {}).items():
            merged.setdefault(name, value)
    return dict(sorted(merged.items()))


def _by_program(session: Session, run_ids: list[int]) -> dict[int, dict[str, dict[str, dict]]]:
    out: dict[int, dict[str, dict[str, dict]]] = {rid: {} for rid in run_ids}
    stmt = select(Result).where(Result.run_id.in_(run_ids)).order_by(Result.pi_name)
    for row in session.scalars(stmt):
        out[row.run_id].setdefault(row.pi_program, {})[row.pi_name] = row.value
    return out


def run_results(
    session: Session, run_id: int
) -> tuple[dict[str, dict], dict[str, dict[str, dict]]]:
    """``(merged PI values, values by program)`` of a run (EUROBENCH documents, type kept)."""
    run = get_run(session, run_id)
    by_program = _by_program(session, [run_id])[run_id]
    return merge(by_program, precedence(session, run)), by_program


def merged_results(session: Session, runs: list[Run]) -> dict[int, dict[str, dict]]:
    """Merged PI values of several runs (one query)."""
    if not runs:
        return {}
    by_run = _by_program(session, [r.id for r in runs])
    return {run.id: merge(by_run[run.id], precedence(session, run)) for run in runs}


def _rows(session: Session, runs: list[Run]) -> list[dict[str, Any]]:
    conditions = {run.id: run.condition for run in runs}
    stmt = (select(Result).where(Result.run_id.in_(list(conditions)))
            .order_by(Result.run_id, Result.pi_program, Result.pi_name))
    return [{"run_id": r.run_id, "condition": conditions[r.run_id], "program": r.pi_program,
             "pi": r.pi_name, "value": r.value} for r in session.scalars(stmt)]


def condition_units(session: Session, experiment_id: int) -> dict[str, str]:
    """The units of the controlled variables of the experiment's protocol, by name."""
    protocol = session.get_one(Protocol, get_experiment(session, experiment_id).protocol_id)
    variables = protocol.definition.get("controlled_variables", [])
    return {v["name"]: v.get("unit", "") for v in variables}


def run_rows(session: Session, run_id: int) -> list[dict[str, Any]]:
    """The results table rows (one per PI value) of run ``run_id``."""
    return _rows(session, [get_run(session, run_id)])


def experiment_rows(session: Session, experiment_id: int) -> list[dict[str, Any]]:
    """The results table rows of every run of experiment ``experiment_id``."""
    get_experiment(session, experiment_id)
    return _rows(
        session, list(session.scalars(select(Run).where(Run.experiment_id == experiment_id)))
    )


def run_file(session: Session, run_id: int, name: str) -> RunFile:
    """A file of the run by name: the input, else the output of the most authoritative program."""
    name = safe_name(name, field="name")
    run = get_run(session, run_id)
    rank = {program: i for i, program in enumerate(precedence(session, run))}
    programs = {job.id: job.pi_program for job in run.jobs}
    matches = sorted((f for f in run.files if f.name == name),
                     key=lambda f: -1 if f.kind == "input" or f.job_id is None
                     else rank[programs[f.job_id]])
    if not matches:
        raise NotFound(f"run {run_id} has no file {name!r}", run_id=run_id, file=name)
    return matches[0]


def metrics_file(session: Session, run_id: int) -> StoredFile:
    """The run's authoritative ``metrics.csv`` (404 while no program has written it)."""
    try:
        return run_file(session, run_id, METRICS_CSV).file
    except NotFound:
        get_run(session, run_id)
        raise NotFound(
            f"run {run_id} has no per-frame metrics table (yet)", run_id=run_id
        ) from None


def metrics_json(path: Path, run_id: int) -> bytes:
    """``metrics.csv`` as columnar JSON ``{"run_id", "frames", "columns": {name: [...]}}``; NaN and
    infinities become null. Values are the CSV's floats.
    """
    frame = read_metrics_csv(path)  # an InputError names a bad row and column
    columns = {name: np.ascontiguousarray(frame[name].to_numpy(dtype=float)) for name in frame}
    return orjson.dumps({"run_id": run_id, "frames": len(frame), "columns": columns},
                        option=orjson.OPT_SERIALIZE_NUMPY)


def metrics_parquet(path: Path) -> bytes:
    """``metrics.csv`` as a Parquet file (float64 columns in the CSV's order, the CSV's floats)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    frame = read_metrics_csv(path)
    sink = pa.BufferOutputStream()
    pq.write_table(pa.table({name: frame[name].to_numpy(dtype=float) for name in frame}), sink)
    return sink.getvalue().to_pybytes()
