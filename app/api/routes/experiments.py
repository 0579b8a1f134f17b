"""``/api/v1/experiments``: create and list experiments (a robot on a protocol), their runs,
results table (JSON or CSV) and score summary.
"""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal

from fastapi import APIRouter, Query, Request
from fastapi.responses import Response
from starlette.concurrency import run_in_threadpool

from app.api.auth import ReaderDep, WriterDep
from app.api.deps import PageDep, RuntimeDep, SessionDep, upload_bytes
from app.api.forms import RUN_FORM_OPENAPI, read_run_form
from app.db.models import Experiment
from app.schemas.common import Page
from app.schemas.resources import (
    ExperimentIn,
    ExperimentOut,
    OwnedUpdate,
    RunBrief,
    RunOut,
    experiment_out,
    run_brief,
    run_out,
)
from app.services import experiments as service
from app.services import moderation, quotas
from app.services import results as results_service
from app.services import runs as runs_service
from app.services.access import readable, visible, writable
from app.services.export import results_csv, results_table_csv
from app.services.lookup import MAX_DB_INT
from app.services.summary import experiment_summary

router = APIRouter(prefix="/experiments", tags=["experiments"])


@router.post("", status_code=201, response_model=ExperimentOut)
def create_experiment(body: ExperimentIn, session: SessionDep, principal: WriterDep):
    """An experiment of the caller's lab (unpublished) on a robot it may read."""
    return experiment_out(service.create_experiment(session, principal, body.protocol_id,
                                                    body.robot_id, body.name, body.metadata))


@router.get("", response_model=Page[ExperimentOut])
def list_experiments(
    session: SessionDep,
    page: PageDep,
    principal: ReaderDep,
    robot_id: Annotated[int | None, Query(ge=-MAX_DB_INT - 1, le=MAX_DB_INT)] = None,
    protocol_id: Annotated[str | None, Query()] = None,
    created_after: Annotated[datetime | None, Query()] = None,
    created_before: Annotated[datetime | None, Query()] = None,
):
    """The experiments the caller may read: published ones and its lab's."""
    result = service.list_experiments(session, page.limit, page.offset, robot_id, protocol_id,
                                      created_after, created_before, visible(Experiment, principal))
    return Page(items=[experiment_out(e) for e in result.items], total=result.total,
                limit=result.limit, offset=result.offset)


@router.get("/{experiment_id}", response_model=ExperimentOut)
def get_experiment(experiment_id: int, session: SessionDep, principal: ReaderDep):
    """One experiment the caller may read (published, or of their lab)."""
    return experiment_out(readable(session, principal, Experiment, experiment_id, "experiment"))


@router.patch("/{experiment_id}", response_model=ExperimentOut)
def update_experiment(experiment_id: int, body: OwnedUpdate, session: SessionDep,
                      runtime: RuntimeDep, principal: WriterDep):
    """Rename, label or (un)publish an experiment of the caller's lab (any for an admin); a
    published experiment needs a published robot.
    """
    experiment = moderation.update_experiment(session, principal, experiment_id, body.name,
                                              body.published, body.label)
    for run_id in runs_service.run_ids(session, experiment_id):  # their cached views' audience
        runtime.views.expire_run(run_id)
        runtime.metrics_views.expire_run(run_id)
    return experiment_out(experiment)


@router.post("/{experiment_id}/runs", status_code=201, response_model=RunOut,
             openapi_extra=RUN_FORM_OPENAPI)
async def upload_run(
    experiment_id: int, request: Request, runtime: RuntimeDep, principal: WriterDep
):
    """Upload a run's files (repeatable ``files``, or one zip) and its condition as form fields
    into an experiment of the caller's lab; validated with the PI core's reader, then one job
    per PI program of the protocol is queued. Counts against the lab's quotas.
    """

    def check() -> None:
        with runtime.sessions() as session:
            experiment = writable(session, principal, Experiment, experiment_id, "experiment")
            quotas.check_upload(session, runtime.settings, experiment.lab_id,
                                upload_bytes(request, runtime), is_run=True)

    await run_in_threadpool(check)
    uploads, condition = await read_run_form(request, runtime.settings)

    def store() -> RunOut:
        with runtime.sessions() as session:
            run = runs_service.create_run(session, runtime.store, runtime.settings, principal,
                                          experiment_id, uploads, condition)
            return run_out(run, runs_service.run_status(run.jobs))

    out = await run_in_threadpool(store)
    runtime.backend.enqueue([job.id for job in out.jobs])
    return out


@router.get("/{experiment_id}/runs", response_model=Page[RunBrief])
def list_runs(experiment_id: int, session: SessionDep, page: PageDep, principal: ReaderDep):
    """The experiment's runs, retracted ones included (``retracted_at`` set)."""
    readable(session, principal, Experiment, experiment_id, "experiment")
    result = runs_service.list_runs(session, experiment_id, page.limit, page.offset)
    return Page(items=[run_brief(r, runs_service.run_status(r.jobs)) for r in result.items],
                total=result.total, limit=result.limit, offset=result.offset)


@router.get("/{experiment_id}/summary")
def get_summary(experiment_id: int, session: SessionDep, principal: ReaderDep) -> dict:
    """Inter-run aggregates per condition and the protocol score (succeeded, unretracted runs)."""
    readable(session, principal, Experiment, experiment_id, "experiment")
    return experiment_summary(session, experiment_id)


@router.get("/{experiment_id}/results", responses={200: {"content": {"text/csv": {}}}})
def export_results(experiment_id: int, session: SessionDep, principal: ReaderDep,
                   format: Literal["json", "csv", "table"] = "json"):
    """Every PI value of every run of the experiment. ``csv``: one row per value (run, condition
    columns, program, PI, type, unit, value); ``table``: one row per run, one column per scalar
    PI or vector entry headed ``name [unit]``. Condition keys are columns; cells are escaped
    against formulas.
    """
    readable(session, principal, Experiment, experiment_id, "experiment")
    rows = results_service.experiment_rows(session, experiment_id)
    if format == "json":
        return {"experiment_id": experiment_id, "results": rows}
    units = results_service.condition_units(session, experiment_id)
    text = results_csv(rows, units) if format == "csv" else results_table_csv(rows, units)
    suffix = "results" if format == "csv" else "table"
    return Response(text, media_type="text/csv", headers={
        "Content-Disposition": f'attachment; filename="experiment_{experiment_id}_{suffix}.csv"'})
