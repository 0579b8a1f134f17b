"""``/api/v1/runs``: one run, its PI results and its per-frame metrics table."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Query
from fastapi.responses import FileResponse, Response
from starlette.concurrency import run_in_threadpool

from app.api.auth import ReaderDep, WriterDep
from app.api.deps import RuntimeDep, SessionDep
from app.runtime import Runtime
from app.schemas.resources import RetractIn, RunOut, RunResults, run_out
from app.services import moderation, views
from app.services import results as service
from app.services.access import Principal, readable_run_experiment
from app.services.runs import run_status

router = APIRouter(prefix="/runs", tags=["runs"])
#: the audit log's reason of a DELETE sent without one
NO_REASON = "deleted by its owner (no reason given)"


async def _view(runtime: Runtime, principal: Principal, name: str, run_id: int, media_type: str,
                cache=None) -> Response:
    """A cached run view: from memory when public and fresh, else after an access check."""
    cache = cache or runtime.views
    body = views.cached_view(cache, name, run_id)
    if body is None:
        body = await run_in_threadpool(_checked_view, runtime, principal, cache, name, run_id)
    return Response(body, media_type=media_type)


def _checked_view(runtime: Runtime, principal: Principal, cache, name: str, run_id: int) -> bytes:
    try:
        with runtime.sessions() as session:
            experiment = readable_run_experiment(session, principal, run_id)
            public = runtime.settings.public_read and experiment.published
    except BaseException:
        cache.release((name, run_id))  # a re-check this request claimed: let the next one try
        raise
    return views.view(cache, runtime.sessions, runtime.store, name, run_id, public)


@router.get("/{run_id}", response_model=RunOut)
async def read_run(run_id: int, runtime: RuntimeDep, principal: ReaderDep):
    """The run with its status (from its jobs; may lag by up to 1 s), files and jobs."""
    return await _view(runtime, principal, "run", run_id, "application/json")


@router.get("/{run_id}/results", response_model=RunResults,
            responses={200: {"content": {"text/csv": {}}}})
async def read_results(run_id: int, runtime: RuntimeDep, principal: ReaderDep,
                       format: Literal["json", "csv"] = "json"):
    """Every PI value of the run (EUROBENCH documents, type preserved), or escaped CSV."""
    if format == "csv":
        return await _view(runtime, principal, "results.csv", run_id, "text/csv")
    return await _view(runtime, principal, "results", run_id, "application/json")


PARQUET = "application/vnd.apache.parquet"


@router.get("/{run_id}/metrics", responses={200: {"content": {"text/csv": {}, PARQUET: {}}}})
async def read_metrics(run_id: int, runtime: RuntimeDep, principal: ReaderDep,
                       format: Literal["json", "csv", "parquet"] = "json"):
    """The per-frame metrics table (SI units, see pi_algorithms.outputs.metrics_table): the stored
    CSV, columnar JSON ``{run_id, frames, columns: {name: [values]}}`` (NaN as null) or Parquet
    (float64 columns, the CSV's values); JSON and Parquet are cached.
    """
    if format == "csv":
        stored = await run_in_threadpool(_metrics_file, runtime, principal, run_id)
        return FileResponse(runtime.store.path(stored.storage_key), media_type="text/csv")
    if format == "parquet":
        return await _view(
            runtime, principal, "metrics.parquet", run_id, PARQUET, runtime.metrics_views
        )
    return await _view(
        runtime, principal, "metrics", run_id, "application/json", runtime.metrics_views
    )


def _metrics_file(runtime: Runtime, principal: Principal, run_id: int):
    with runtime.sessions() as session:
        readable_run_experiment(session, principal, run_id)
        return service.metrics_file(session, run_id)


@router.get("/{run_id}/files/{name}")
def read_file(
    run_id: int, name: str, session: SessionDep, runtime: RuntimeDep, principal: ReaderDep
):
    """An input file of the run, or a file its PI programs wrote."""
    readable_run_experiment(session, principal, run_id)
    link = service.run_file(session, run_id, name)
    return FileResponse(runtime.store.path(link.file.storage_key), media_type=link.file.media_type,
                        filename=link.name)


@router.post("/{run_id}/retract", response_model=RunOut)
def retract(run_id: int, body: RetractIn, session: SessionDep, runtime: RuntimeDep,
            principal: WriterDep):
    """Retract a run of the caller's lab (any run for an admin): it stays stored and readable,
    marked, and leaves its experiment's summary and the leaderboards.
    """
    run = moderation.retract_run(session, principal, run_id, body.reason)
    return _changed(runtime, run)


@router.delete("/{run_id}", response_model=RunOut)
def delete_run(run_id: int, session: SessionDep, runtime: RuntimeDep, principal: WriterDep,
               reason: Annotated[str | None, Query(min_length=1, max_length=1000,
                                                   description="why (in the audit log)")] = None):
    """Retract the run (as ``POST /runs/{id}/retract``): nothing stored is deleted; the run stays
    readable, marked retracted, and leaves summaries and leaderboards. Undo: ``/restore``.
    """
    run = moderation.retract_run(session, principal, run_id, reason or NO_REASON)
    return _changed(runtime, run)


@router.post("/{run_id}/restore", response_model=RunOut)
def restore(run_id: int, session: SessionDep, runtime: RuntimeDep, principal: WriterDep):
    """Undo a retraction."""
    return _changed(runtime, moderation.restore_run(session, principal, run_id))


def _changed(runtime: Runtime, run) -> RunOut:
    runtime.views.expire_run(run.id)
    runtime.metrics_views.expire_run(run.id)
    return run_out(run, run_status(run.jobs))
