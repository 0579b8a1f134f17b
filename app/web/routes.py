"""Page routes of the web front end (server-rendered Jinja2; small JS talks to /api/v1).

Route functions only fetch through ``app.services`` and render; uploads, live status and plot
data go from the browser to the REST API. See docs/web.md for the pages.
"""

from __future__ import annotations

import gzip
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Annotated

from fastapi import APIRouter, Depends, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.routing import APIRoute
from fastapi.templating import Jinja2Templates
from jinja2 import pass_context

from app.api.deps import RuntimeDep, SessionDep
from app.core.errors import NotFound, ServiceError
from app.core.packages import package_dir
from app.db.models import ACTIVE_STATUSES, Experiment, Robot
from app.schemas.resources import experiment_out, robot_out, run_out
from app.services import protocols, results, robots, runs, summary
from app.services.access import Principal, readable, readable_run, visible
from app.web import queries, report, views
from app.web.sessions import PAGE_HINTS, page_principal, set_new_session_cookie

HERE = Path(__file__).resolve().parent
STATIC_DIR = HERE / "static"
#: the Plotly bundle shipped inside the installed ``plotly`` package (no CDN)
PLOTLY_JS = "plotly.min.js"
PLOTLY_FILE = package_dir("plotly") / "package_data" / PLOTLY_JS
#: run page: status polling period while jobs are active, ms
POLL_MS = 1000
RECENT_EXPERIMENTS = 10
LIST_LIMIT = 500

templates = Jinja2Templates(directory=HERE / "templates")
templates.env.filters.update(views.FILTERS)


@pass_context
def path_for(context, name: str, **params) -> str:
    """Root-relative path of a route (links keep working behind a proxy, unlike absolute URLs)."""
    return context["request"].app.url_path_for(name, **params)


templates.env.globals["path_for"] = path_for


@pass_context
def plotly_url(context) -> str:
    """The Plotly bundle's path, versioned so that browsers may cache it for good."""
    return f"{path_for(context, 'web_static', path=PLOTLY_JS)}?v={metadata.version('plotly')}"


templates.env.globals["plotly_url"] = plotly_url


@pass_context
def caller(context) -> Principal | None:
    """Who the page is shown to (its header names them; forms carry their CSRF token)."""
    return getattr(context["request"].state, "principal", None)


templates.env.globals["caller"] = caller


class PageRoute(APIRoute):
    """A page route: service errors (404, 422, ...) become an HTML page telling what to do next;
    routes that answer JSON or images answer errors as the API does (``detail`` + ``error``).
    """

    def get_route_handler(self):
        """The route's handler with service errors answered as HTML pages (or JSON for non-HTML
        routes).
        """
        handler = super().get_route_handler()
        html = isinstance(self.response_class, type) and issubclass(
            self.response_class, HTMLResponse
        )

        async def handle(request: Request) -> Response:
            try:
                return set_new_session_cookie(request, await handler(request))
            except ServiceError as exc:
                if html:
                    return page(
                        request,
                        "error.html",
                        status_code=exc.status_code,
                        message=exc.message,
                        status=exc.status_code,
                        hint=PAGE_HINTS.get(exc.status_code),
                    )
                return JSONResponse(
                    {"detail": exc.message, "error": exc.to_dict()}, status_code=exc.status_code
                )
            except RequestValidationError as exc:  # e.g. /runs/abc: a page, not FastAPI's JSON
                if not html:
                    raise
                return page(
                    request,
                    "error.html",
                    status_code=422,
                    message=views.validation_message(exc.errors()),
                    status=422,
                    hint="Check the address: ids in it are whole numbers.",
                )

        return handle


router = APIRouter(include_in_schema=False, route_class=PageRoute)
PrincipalDep = Annotated[Principal, Depends(page_principal)]


def page(request: Request, name: str, status_code: int = 200, **context) -> HTMLResponse:
    """Render the template ``name`` with ``context`` as an HTML answer."""
    return templates.TemplateResponse(request, name, context, status_code=status_code)


def protocol_view(row) -> dict:
    """A protocol row as the pages use it: its YAML definition plus id and name."""
    return {**row.definition, "id": row.id, "name": row.title}


@router.get("/", name="web_home", response_class=HTMLResponse)
def home(request: Request, session: SessionDep, principal: PrincipalDep):
    """Home page: the protocols, their leaderboard leaders and the recent experiments."""
    protocol_rows = protocols.list_protocols(session, LIST_LIMIT, 0).items
    recent = queries.recent_experiments(session, RECENT_EXPERIMENTS, visible(Experiment, principal))
    names = queries.robot_names(session, {e.robot_id for e in recent})
    return page(
        request,
        "home.html",
        nav="home",
        protocols=[protocol_view(p) for p in protocol_rows],
        experiments=[experiment_out(e).model_dump() for e in recent],
        robot_names=names,
    )


@router.get("/robots", name="web_robots", response_class=HTMLResponse)
def robot_list(request: Request, session: SessionDep, principal: PrincipalDep):
    """Page of the robots the caller may read."""
    items = robots.list_robots(session, LIST_LIMIT, 0, visible=visible(Robot, principal)).items
    return page(
        request, "robots.html", nav="robots", robots=[robot_out(r).model_dump() for r in items]
    )


@router.get("/robots/{robot_id}", name="web_robot", response_class=HTMLResponse)
def robot_page(request: Request, robot_id: int, session: SessionDep, principal: PrincipalDep):
    """Page of one robot: facts, files, kinematic tree, versions; manage forms for its lab."""
    row = readable(session, principal, Robot, robot_id, "robot")
    robot = robot_out(row).model_dump()
    scalars, lists = views.split_facts(robot["facts"])
    versions = [robot_out(r).model_dump()
                for r in robots.versions(session, row, visible(Robot, principal))]
    return page(request, "robot.html", nav="robots", robot=robot, facts_scalar=scalars,
                facts_lists=lists, versions=versions, can_change=principal.owns(row))


@lru_cache(maxsize=32)
def _tree_svg(urdf_path: Path, labels: tuple[tuple[str, str], ...]) -> str:
    from app.web.kinematic_tree import render_kinematic_tree_svg

    return render_kinematic_tree_svg(urdf_path, dict(labels))


@router.get("/robots/{robot_id}/kinematic-tree.svg", name="web_robot_tree")
def robot_tree(robot_id: int, session: SessionDep, runtime: RuntimeDep, principal: PrincipalDep):
    """SVG of the robot's kinematic tree (links and joints of its URDF), feet labelled."""
    robot = readable(session, principal, Robot, robot_id, "robot")
    urdf = next((f for f in robot.files if f.role == "urdf"), None)
    if urdf is None:
        raise NotFound(f"robot {robot_id} has no URDF", robot_id=robot_id)
    feet = robot.facts.get("foot_frames", {})
    labels = tuple((name, f"{side} foot") for side, name in sorted(feet.items()) if name)
    svg = _tree_svg(runtime.store.path(urdf.file.storage_key), labels)
    return Response(svg, media_type="image/svg+xml", headers={"Cache-Control": "max-age=3600"})


@router.get("/experiments/new", name="web_experiment_new", response_class=HTMLResponse)
def experiment_new(request: Request, session: SessionDep, principal: PrincipalDep,
                   protocol_id: str | None = None, robot_id: int | None = None):
    """Form creating an experiment (protocol and robot preselected when given)."""
    return page(
        request,
        "experiment_new.html",
        nav="new",
        protocols=[
            protocol_view(p) for p in protocols.list_protocols(session, LIST_LIMIT, 0).items
        ],
        robots=[
            robot_out(r).model_dump()
            for r in robots.list_robots(
                session, LIST_LIMIT, 0, visible=visible(Robot, principal)
            ).items
        ],
        selected_protocol=protocol_id,
        selected_robot=robot_id,
    )


@router.get("/experiments/{experiment_id}", name="web_experiment", response_class=HTMLResponse)
def experiment_page(request: Request, experiment_id: int, session: SessionDep, runtime: RuntimeDep,
                    principal: PrincipalDep):
    """Page of one experiment: its runs, score summary and the form adding a run."""
    experiment = readable(session, principal, Experiment, experiment_id, "experiment")
    protocol = protocol_view(protocols.get_protocol(session, experiment.protocol_id))
    run_rows = [run_out(r, runs.run_status(r.jobs)).model_dump()
                for r in runs.list_runs(session, experiment_id, LIST_LIMIT, 0).items]
    robot = robot_out(robots.get_robot(session, experiment.robot_id)).model_dump()
    context = {"summary_url": f"/api/v1/experiments/{experiment_id}/summary",
               "plot_pis": views.plotted_pis(protocol), "poll_ms": 2 * POLL_MS,
               "units": views.pi_units(protocol)}
    return page(
        request,
        "experiment.html",
        experiment=experiment_out(experiment).model_dump(),
        can_change=principal.owns(experiment),
        protocol=protocol,
        robot=robot,
        runs=run_rows,
        difficulty=views.difficulty(protocol),
        context_json=context,
        max_file_bytes=runtime.settings.max_file_bytes,
        required_files=views.run_files(protocol.get("input_files", {}).get("required", [])),
    )


@router.get("/experiments/{experiment_id}/report", name="web_experiment_report",
            response_class=HTMLResponse)
def experiment_report(request: Request, experiment_id: int, session: SessionDep,
                      principal: PrincipalDep):
    """One printable page: the score, the levels, every PI aggregate per level, the main PIs
    against the level and, per run in the summary, its plots and PI table (app.web.report).
    """
    experiment = readable(session, principal, Experiment, experiment_id, "experiment")
    protocol = protocol_view(protocols.get_protocol(session, experiment.protocol_id))
    robot = robot_out(robots.get_robot(session, experiment.robot_id)).model_dump()
    summary_doc = summary.experiment_summary(session, experiment_id)
    sections = report.run_sections(session, experiment_id, protocol)
    context = {"summary": summary_doc, "plot_pis": views.plotted_pis(protocol),
               "units": views.pi_units(protocol),
               "runs": [{"run_id": r["run"]["id"], "seat_off": r["seat_off"],
                         "data_url": r["data_url"]} for r in sections if r["data_url"]]}
    return page(request, "report.html", experiment=experiment_out(experiment).model_dump(),
                protocol=protocol, robot=robot, summary=summary_doc,
                aggregates=report.aggregate_rows(summary_doc, protocol), sections=sections,
                context_json=context)


@router.get("/runs/{run_id}", name="web_run", response_class=HTMLResponse)
def run_page(request: Request, run_id: int, session: SessionDep, principal: PrincipalDep):
    """Page of one run: status, PI values, plots over the base of support, files."""
    run = readable_run(session, principal, run_id)
    status = runs.run_status(run.jobs)
    experiment = session.get_one(Experiment, run.experiment_id)
    protocol = protocol_view(protocols.get_protocol(session, experiment.protocol_id))
    values = results.run_results(session, run_id)[0] if status not in ACTIVE_STATUSES else {}
    main_pis, other_pis = views.pi_rows(values, protocol.get("pis", [])) if values else ([], [])
    seat_off = views.scalar_value(values, views.SEAT_OFF_PI)
    metrics = views.metrics_file(run)
    data_url = request.app.url_path_for("web_run_plot_data", run_id=run_id)
    context = {"run_id": run_id, "status": status, "poll_ms": POLL_MS, "seat_off": seat_off,
               # the content address in the URL makes the cached data immutable
               "data_url": f"{data_url}?v={metrics.file.sha256[:16]}" if metrics else None}
    return page(
        request,
        "run.html",
        run=run_out(run, status).model_dump(),
        experiment=experiment_out(experiment).model_dump(),
        jobs=views.job_rows(run.jobs),
        pis=main_pis,
        other_pis=other_pis,
        seat_off=seat_off,
        has_metrics=metrics is not None,
        can_change=principal.owns(run),
        context_json=context,
    )


@router.get("/runs/{run_id}/plot-data.json", name="web_run_plot_data")
def run_plot_data(run_id: int, session: SessionDep, runtime: RuntimeDep, principal: PrincipalDep):
    """What the run plots draw: metrics columns incl. chair force, base of support
    (app.web.queries).
    """
    run = readable_run(session, principal, run_id)
    metrics = views.metrics_file(run)
    if metrics is None:
        raise NotFound(f"run {run_id} has no per-frame metrics table (yet)", run_id=run_id)
    robot = robots.get_robot(session, session.get_one(Experiment, run.experiment_id).robot_id)
    text = queries.plot_data(
        runtime.store,
        metrics.file.storage_key,
        tuple(robot.file_keys()),
        tuple(run.input_keys()),
    )
    return Response(text, media_type="application/json", headers={"Cache-Control": "max-age=86400"})


@router.get(
    "/protocols/{protocol_id}/leaderboard", name="web_leaderboard", response_class=HTMLResponse
)
def leaderboard_page(
    request: Request, protocol_id: str, session: SessionDep, principal: PrincipalDep
):
    """Page of a protocol's leaderboard: robots ranked by their best experiment's score."""
    protocol = protocol_view(protocols.get_protocol(session, protocol_id))
    board = summary.leaderboard(session, protocol_id, visible(Experiment, principal))
    return page(request, "leaderboard.html", protocol=protocol, board=board,
                units=views.pi_units(protocol))


@lru_cache(maxsize=1)
def _plotly_gzip() -> bytes:
    """The Plotly bundle gzip-compressed once per process (4.8 MB -> 1.5 MB, ~0.3 s)."""
    return gzip.compress(PLOTLY_FILE.read_bytes(), compresslevel=6)


@router.get("/static/{path}", name="web_static")
def static(path: str, request: Request):
    """The pages' CSS/JS from app/web/static, and Plotly from the installed package (gzip when the
    client accepts it; immutable: its URL carries the package version, see ``plotly_url``).
    """
    if path == PLOTLY_JS:
        headers = {
            "Cache-Control": "public, max-age=31536000, immutable",
            "Vary": "Accept-Encoding",
        }
        if "gzip" in request.headers.get("accept-encoding", ""):
            return Response(_plotly_gzip(), media_type="text/javascript",
                            headers={**headers, "Content-Encoding": "gzip"})
        return FileResponse(PLOTLY_FILE, media_type="text/javascript", headers=headers)
    file = STATIC_DIR / path
    if "/" in path or not file.is_file():
        raise NotFound(f"no static file {path!r}")
    return FileResponse(file, headers={"Cache-Control": "max-age=300"})
