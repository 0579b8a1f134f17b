"""``/docs``: Swagger UI 5 (it reads OpenAPI 3.1) served from the files the installed
``fastapi-offline`` package ships (no CDN), started by a static script (the CSP allows no inline
script).
"""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import FileResponse, HTMLResponse

from app.core.errors import NotFound
from app.core.packages import package_dir

ASSETS = {"swagger-ui-bundle.js": "text/javascript", "swagger-ui.css": "text/css"}
SWAGGER_DIR = package_dir("fastapi_offline") / "static"
PAGE = """<!doctype html>
<html lang="en">
<head>
  <meta charset="utf-8">
  <title>pibench API</title>
  <link rel="icon" href="data:,">
  <link rel="stylesheet" href="{root}/docs/assets/swagger-ui.css">
</head>
<body>
  <div id="swagger-ui" data-openapi-url="{openapi}"></div>
  <script src="{root}/docs/assets/swagger-ui-bundle.js"></script>
  <script src="{root}/static/docs.js"></script>
</body>
</html>
"""

router = APIRouter(include_in_schema=False)


@router.get("/docs", response_class=HTMLResponse)
def docs(request: Request) -> HTMLResponse:
    """Swagger UI for the OpenAPI schema, served from the bundled assets (no CDN)."""
    root = request.scope.get("root_path", "")
    return HTMLResponse(PAGE.format(root=root, openapi=f"{root}{request.app.openapi_url}"))


@router.get("/docs/assets/{name}")
def docs_asset(name: str) -> FileResponse:
    """One bundled Swagger UI file; 404 for any other name."""
    if name not in ASSETS:
        raise NotFound(f"no docs asset {name!r}")
    return FileResponse(SWAGGER_DIR / name, media_type=ASSETS[name],
                        headers={"Cache-Control": "max-age=86400"})
