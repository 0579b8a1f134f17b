"""``/compare``: runs side by side (issue 15). The page holds the controls; its script draws the
overlays and the PI table from ``GET /api/v1/compare`` (app.services.compare), so that the page and
the API show the same aligned data and the access checks are the API's.
"""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Query, Request
from fastapi.responses import HTMLResponse

from app.services.compare import ALIGN_EVENTS, MAX_RUNS, PI_SETS
from app.web.routes import PageRoute, PrincipalDep, page

router = APIRouter(include_in_schema=False, route_class=PageRoute)

#: the per-frame quantities the overlay can draw: key -> label
POINTS = {"com": "CoM", "zmp": "ZMP", "cop": "CoP"}
#: the BoS distances the distance plot can show: metrics column suffix -> label
DISTANCES = {"zmp": "ZMP", "cop": "CoP", "cp": "capture point", "fpe": "FPE"}


def _ids(runs: str, run: list[str]) -> list[str]:
    """The run ids of ``?runs=1,5`` and of ``?run=1&run=5`` (a plain form), in order, as given
    (the API checks and names bad ones).
    """
    given = [part.strip() for part in runs.split(",")] + [part.strip() for part in run]
    return list(dict.fromkeys(part for part in given if part))


@router.get("/compare", name="web_compare", response_class=HTMLResponse)
def compare_page(
    request: Request,
    principal: PrincipalDep,
    runs: Annotated[str, Query(max_length=300)] = "",
    run: Annotated[list[str], Query(max_length=MAX_RUNS * 2)] = [],  # noqa: B006 (FastAPI copies it)
    align: str = "auto",
    reference: str = "",
    pis: str = "protocol",
):
    """The controls (runs, alignment event, reference run, PI set) and the places the script
    draws into; ``principal``: the page's viewer (its session authorises the script's API call).
    """
    ids = _ids(runs, list(run))
    context: dict[str, Any] = {
        "runs": ids,
        "align": align if align in ALIGN_EVENTS else "auto",
        "reference": reference if reference in ids else (ids[0] if ids else ""),
        "pis": pis if pis in PI_SETS else "protocol",
        "api_url": "/api/v1/compare",
        "points": POINTS,
        "distances": DISTANCES,
    }
    return page(
        request,
        "compare.html",
        nav="compare",
        ids=ids,
        events=ALIGN_EVENTS,
        max_runs=MAX_RUNS,
        points=POINTS,
        distances=DISTANCES,
        context_json=context,
        **{k: context[k] for k in ("align", "reference", "pis")},
    )
