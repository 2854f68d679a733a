"""The OpenAPI docs pages, served without any CDN (issue 10, docs/security.md).

``/docs`` (Swagger UI) and ``/redoc`` (ReDoc) load their scripts and styles from
``/docs/assets/`` on this service: the Swagger UI and ReDoc distributions shipped in
the ``fastapi-offline`` wheel (locked in ``uv.lock``), plus a small initialiser of
our own, so the pages run no inline script and work without internet. With
``COROFLOW_OPENAPI_DOCS=false`` none of these routes, nor ``/openapi.json``, exist
(404).
"""

from __future__ import annotations

from html import escape
from pathlib import Path

import fastapi_offline
from fastapi import FastAPI
from fastapi.responses import FileResponse, HTMLResponse, Response

from app.problems import ProblemError

ASSETS_URL = "/docs/assets"
VENDOR = Path(fastapi_offline.__file__).parent / "static"
"""Swagger UI 5 and ReDoc 2 distributions (``swagger-ui-bundle.js``, ``swagger-ui.css``,
``redoc.standalone.js``, ``favicon.png``)."""

ASSETS: dict[str, tuple[Path, str]] = {
    "swagger-ui-bundle.js": (VENDOR / "swagger-ui-bundle.js", "text/javascript"),
    "swagger-ui.css": (VENDOR / "swagger-ui.css", "text/css"),
    "redoc.standalone.js": (VENDOR / "redoc.standalone.js", "text/javascript"),
    "favicon.png": (VENDOR / "favicon.png", "image/png"),
}

SWAGGER_INIT_JS = """\
// Starts Swagger UI on the OpenAPI document named by the page (no inline script).
window.addEventListener("DOMContentLoaded", function () {
  var root = document.getElementById("swagger-ui");
  window.ui = SwaggerUIBundle({
    url: root.dataset.openapiUrl,
    dom_id: "#swagger-ui",
    deepLinking: true,
    validatorUrl: null,
    presets: [SwaggerUIBundle.presets.apis, SwaggerUIBundle.SwaggerUIStandalonePreset],
    layout: "BaseLayout",
  });
});
"""

SWAGGER_HTML = """\
<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title} - Swagger UI</title>
<link rel="icon" type="image/png" href="{assets}/favicon.png">
<link rel="stylesheet" href="{assets}/swagger-ui.css">
</head>
<body>
<div id="swagger-ui" data-openapi-url="{openapi}"></div>
<script src="{assets}/swagger-ui-bundle.js"></script>
<script src="{assets}/swagger-init.js"></script>
</body>
</html>
"""

REDOC_HTML = """\
<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title} - ReDoc</title>
<link rel="icon" type="image/png" href="{assets}/favicon.png">
</head>
<body>
<redoc spec-url="{openapi}"></redoc>
<script src="{assets}/redoc.standalone.js"></script>
</body>
</html>
"""


def install_docs(app: FastAPI, openapi_url: str = "/openapi.json") -> None:
    """Add ``/docs``, ``/redoc`` and their assets (the app is built with
    ``docs_url=None, redoc_url=None``)."""
    fill = {"title": escape(app.title), "assets": ASSETS_URL, "openapi": escape(openapi_url)}

    @app.get("/docs", include_in_schema=False)
    def swagger_ui() -> HTMLResponse:
        return HTMLResponse(SWAGGER_HTML.format(**fill))

    @app.get("/redoc", include_in_schema=False)
    def redoc() -> HTMLResponse:
        return HTMLResponse(REDOC_HTML.format(**fill))

    @app.get(ASSETS_URL + "/{name}", include_in_schema=False)
    def asset(name: str) -> Response:
        if name == "swagger-init.js":
            return Response(SWAGGER_INIT_JS, media_type="text/javascript")
        if name not in ASSETS:
            raise ProblemError(404, "No such docs asset.")
        path, media_type = ASSETS[name]
        return FileResponse(path, media_type=media_type, headers={"Cache-Control": "max-age=86400"})
