"""ASGI middleware answering fresh cached run views before routing.

``GET /api/v1/runs/{id}``, ``/results[?format=json|csv]`` and ``/metrics[?format=json]`` are the
views polled by dashboards and scripts (app.services.views). When the view's cached body is fresh
(checked less than a TTL ago; ``ViewCache.peek``), this middleware sends it straight away: no
routing, dependencies or thread pool (~0.05 ms instead of ~0.4 ms of server CPU per request). Any
other request, or a view that must be re-checked, goes through the app as usual, whose route
re-checks the view and refills the cache.
"""

from __future__ import annotations

import re

_RUN_VIEW = re.compile(rb"/api/v1/runs/([0-9]{1,18})(/results|/metrics)?")
JSON = b"application/json"
CSV = b"text/csv; charset=utf-8"  # what Starlette's Response sends for media type text/csv
#: (path suffix, query string) -> (view name, content type, metrics cache?)
HOT_VIEWS = {
    (b"", b""): ("run", JSON, False),
    (b"/results", b""): ("results", JSON, False),
    (b"/results", b"format=json"): ("results", JSON, False),
    (b"/results", b"format=csv"): ("results.csv", CSV, False),
    (b"/metrics", b""): ("metrics", JSON, True),
    (b"/metrics", b"format=json"): ("metrics", JSON, True),
}


class CachedViews:
    """ASGI middleware answering GETs of cached run views without entering FastAPI."""
    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send):
        """ASGI entry: a fresh cached body is sent at once; everything else goes to the app."""
        if scope["type"] == "http" and scope["method"] == "GET":
            body, media_type = self._fresh(scope)
            if body is not None:
                await send({"type": "http.response.start", "status": 200,
                            "headers": [(b"content-length", str(len(body)).encode()),
                                        (b"content-type", media_type)]})
                await send({"type": "http.response.body", "body": body})
                return
        await self.app(scope, receive, send)

    @staticmethod
    def _fresh(scope) -> tuple[bytes | None, bytes]:
        match = _RUN_VIEW.fullmatch(scope.get("raw_path") or scope["path"].encode())
        hot = match and HOT_VIEWS.get((match[2] or b"", scope.get("query_string", b"")))
        runtime = getattr(scope["app"].state, "runtime", None) if hot else None
        if runtime is None or not hot or match is None:
            return None, b""
        name, media_type, metrics = hot
        cache = runtime.metrics_views if metrics else runtime.views
        return cache.peek((name, int(match[1]))), media_type
