"""The FastAPI application: ``create_app(settings=None)``; OpenAPI at /docs (Swagger UI served
locally, app.web.docs), API under /api/v1.
"""

from __future__ import annotations

from contextlib import asynccontextmanager

from fastapi import FastAPI

from app.api.auth import WriteGuard
from app.api.errors import install_error_handlers
from app.api.fastpath import CachedViews
from app.api.limits import BodySizeLimit
from app.api.routes import api_router
from app.api.security_headers import SecurityHeaders
from app.core.config import Settings
from app.runtime import Runtime


def create_app(settings: Settings | None = None, runtime: Runtime | None = None) -> FastAPI:
    """Build the app. The runtime (database migrated, protocols synced, workers started) is made
    on startup unless one is given.
    """
    settings = settings or (runtime.settings if runtime else Settings())

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        rt = runtime or Runtime.create(settings)
        app.state.runtime = rt
        rt.backend.start()
        try:
            yield
        finally:
            rt.close()

    app = FastAPI(
        title="pibench",
        version="0.1.0",
        lifespan=lifespan,
        docs_url=None,
        redoc_url=None,
        description="Humanoid benchmarking service: robots, protocols, experiments, runs, "
        "PI jobs and results (EUROBENCH formats).",
    )
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_request_bytes)
    app.add_middleware(WriteGuard)  # origin, caller, CSRF, rate: before any body is read
    app.add_middleware(CachedViews)  # fresh public run views skip everything below
    app.add_middleware(SecurityHeaders)  # outermost: on every response
    app.include_router(api_router)
    from app.web.auth_pages import router as login_router
    from app.web.compare_pages import router as compare_router
    from app.web.docs import router as docs_router
    from app.web.routes import router as web_router  # the web pages (issue 6), see docs/web.md

    app.include_router(web_router)
    app.include_router(login_router)
    app.include_router(compare_router)
    app.include_router(docs_router)

    install_error_handlers(app)
    return app
