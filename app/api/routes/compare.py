"""``GET /api/v1/compare``: runs side by side (app.services.compare)."""

from __future__ import annotations

from typing import Annotated, Literal

import orjson
from fastapi import APIRouter, Query
from fastapi.responses import Response

from app.api.auth import ReaderDep
from app.api.deps import RuntimeDep, SessionDep
from app.services import compare as service

router = APIRouter(prefix="/compare", tags=["compare"])


@router.get("", responses={200: {"content": {"application/json": {}}}})
def compare_runs(
    session: SessionDep,
    runtime: RuntimeDep,
    principal: ReaderDep,
    runs: Annotated[
        str, Query(description="2 to 12 run ids separated by commas, e.g. 1,5,9", max_length=300)
    ],
    align: Literal[tuple(service.ALIGN_EVENTS)] = "auto",  # type: ignore[valid-type]  # built from the events
    reference: Annotated[
        int | None,
        Query(
            ge=1, le=2**63 - 1, description="run the differences are taken to (default: the first)"
        ),
    ] = None,
    points: Annotated[int, Query(ge=10, le=service.MAX_POINTS)] = service.DEFAULT_POINTS,
    pis: Literal[service.PI_SETS] = "protocol",  # type: ignore[valid-type]  # built from the sets
):
    """Runs side by side (any robots, experiments, protocols the caller may read; another run is
    a 404): per-frame CoM, ZMP, CoP, BoS distances and centroidal momentum on one time grid
    aligned at an event (``align``: seat-off, motion start, push, first frame; ``auto`` picks per
    run), downsampled to at most ``points``; each run's base of support; the scalar PIs side by
    side with their differences to the reference run (``pis``: the protocols' PIs, or all).
    """
    document = service.compare_runs(
        session,
        runtime.store,
        principal,
        service.parse_run_ids(runs),
        align,
        reference,
        points,
        pis,
    )
    return Response(
        orjson.dumps(document, option=orjson.OPT_SERIALIZE_NUMPY), media_type="application/json"
    )
