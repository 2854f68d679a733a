"""Security headers on the API, the dashboard and the docs (issue 10, item 10); the
docs toggle and the docs served without any CDN."""

from __future__ import annotations

import base64
import hashlib
import re

import pytest
from fastapi.testclient import TestClient

from app.docs_ui import ASSETS
from app.main import create_app
from app.security import style_hashes
from tests.api.conftest import RecordingEnqueuer
from tests.api.limits_fixtures import make_settings

COMMON = {
    "x-content-type-options": "nosniff",
    "referrer-policy": "no-referrer",
}


def csp_directives(r) -> dict[str, list[str]]:
    out = {}
    for part in r.headers["content-security-policy"].split(";"):
        name, *values = part.split()
        out[name] = values
    return out


@pytest.mark.parametrize(
    "path",
    ["/healthz", "/v1/cases", "/v1/cases/00000000-0000-4000-8000-000000000000", "/openapi.json"],
)
def test_api_responses_carry_the_headers(client, auth, path):
    r = client.get(path, headers=auth)
    for name, value in COMMON.items():
        assert r.headers[name] == value
    csp = csp_directives(r)
    assert csp["default-src"] == ["'none'"] and csp["frame-ancestors"] == ["'none'"]
    assert "strict-transport-security" not in r.headers  # plain HTTP, not behind TLS


def test_no_store_on_patient_data_only(client, auth):
    for path in ("/v1/cases", "/v1/cases/00000000-0000-4000-8000-000000000000", "/dashboard"):
        r = client.get(path, headers=auth, follow_redirects=False)
        assert r.headers["cache-control"] == "no-store", path
    assert client.get("/v1/cases").headers["cache-control"] == "no-store"  # the 401 too
    assert "no-store" not in client.get("/healthz").headers.get("cache-control", "")


def test_errors_from_the_middlewares_carry_the_headers(settings):
    with TestClient(create_app(settings.model_copy(update={"max_body_bytes": 1024}))) as c:
        r = c.post("/v1/cases", content=b"x" * 2000)
        assert r.status_code == 413 and r.headers["x-content-type-options"] == "nosniff"
        assert r.headers["cache-control"] == "no-store"
        r = c.get("/v1/cases/%00")
        assert r.status_code == 422 and r.headers["referrer-policy"] == "no-referrer"


def test_hsts_over_tls_or_when_the_setting_says_so(settings):
    app = create_app(settings, RecordingEnqueuer())
    with TestClient(app, base_url="https://testserver") as c:
        assert c.get("/healthz").headers["strict-transport-security"].startswith("max-age=")
    behind = create_app(settings.model_copy(update={"behind_tls": True}), RecordingEnqueuer())
    with TestClient(behind) as c:
        assert "max-age=31536000" in c.get("/healthz").headers["strict-transport-security"]


def test_dashboard_csp_allows_exactly_its_inline_styles_and_no_script(client):
    r = client.get("/dashboard/login")
    assert r.status_code == 200
    csp = csp_directives(r)
    assert "script-src" not in csp and csp["default-src"] == ["'none'"]
    assert csp["frame-ancestors"] == ["'none'"] and csp["form-action"] == ["'self'"]
    assert "'unsafe-inline'" not in r.headers["content-security-policy"]
    blocks = re.findall(r"<style[^>]*>(.*?)</style>", r.text, flags=re.S)
    assert blocks, "the login page has its inline style"
    for block in blocks:  # what a browser hashes: the rendered text of the block
        digest = base64.b64encode(hashlib.sha256(block.encode()).digest()).decode()
        assert f"'sha256-{digest}'" in csp["style-src"]
    assert csp["style-src"] == style_hashes()
    assert "<script" not in r.text and " style=" not in r.text
    for name, value in COMMON.items():
        assert r.headers[name] == value


def test_docs_are_served_locally_without_inline_script(client):
    for page in ("/docs", "/redoc"):
        r = client.get(page)
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/html")
        urls = re.findall(r'(?:src|href|spec-url|data-openapi-url)="([^"]+)"', r.text)
        assert urls and all(u.startswith("/") and not u.startswith("//") for u in urls), urls
        assert "http://" not in r.text and "https://" not in r.text
        assert not re.search(r"<script(?![^>]*\bsrc=)[^>]*>", r.text), "inline script"
        for url in urls:
            asset = client.get(url)
            assert asset.status_code == 200, url
            assert len(asset.content) > 0
        csp = csp_directives(r)
        assert csp["script-src"] == ["'self'"] and csp["frame-ancestors"] == ["'none'"]
    js = client.get("/docs/assets/swagger-ui-bundle.js")
    assert js.headers["content-type"].startswith("text/javascript") and len(js.content) > 500_000
    assert b"SwaggerUIBundle" in js.content
    redoc = client.get("/docs/assets/redoc.standalone.js")
    assert len(redoc.content) > 500_000 and b"Redoc" in redoc.content
    init = client.get("/docs/assets/swagger-init.js").text
    assert "validatorUrl: null" in init  # no badge fetched from a validator service
    assert client.get("/docs/assets/../main.py").status_code == 404
    assert client.get("/docs/assets/nope.js").status_code == 404
    assert all(path.is_file() for path, _ in ASSETS.values())


def test_docs_setting_off_is_404_everywhere(settings):
    off = create_app(settings.model_copy(update={"openapi_docs": False}), RecordingEnqueuer())
    with TestClient(off) as c:
        for path in ("/docs", "/redoc", "/openapi.json", "/docs/assets/swagger-ui.css"):
            r = c.get(path)
            assert r.status_code == 404, path
            assert r.headers["content-type"].startswith("application/problem+json")
        assert c.get("/healthz").status_code == 200


def test_settings_helper_builds_working_apps(settings):
    assert make_settings(settings.database_url).openapi_docs is True
