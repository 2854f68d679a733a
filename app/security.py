"""Security headers on every response, API and dashboard alike (issue 10,
docs/security.md).

- ``Content-Security-Policy``: nothing may load by default (``default-src 'none'``),
  no page may be framed (``frame-ancestors 'none'``), no script runs on the API or
  the dashboard. The dashboard's inline ``<style>`` blocks are allowed by their
  SHA-256 hashes, computed from its templates at start-up (so only those exact blocks
  apply, and an edited block is picked up without touching this file). The API docs
  pages load their script and styles from this service only (``app/docs_ui.py``).
- ``X-Content-Type-Options: nosniff``, ``Referrer-Policy: no-referrer``.
- ``Strict-Transport-Security`` when the request came over TLS (``scope["scheme"]``
  is ``https``: uvicorn with TLS, or behind a proxy with ``--proxy-headers``), or
  when ``COROFLOW_BEHIND_TLS`` says so.
- ``Cache-Control: no-store`` on every response that may carry patient data
  (``/v1/cases*``, ``/dashboard*``), errors included.
"""

from __future__ import annotations

import base64
import hashlib
import re
from collections.abc import Iterable
from pathlib import Path

from app.validation import ASGIApp, Message, Receive, Scope, Send

DASHBOARD_TEMPLATES = Path(__file__).parent / "dashboard" / "templates"
PATIENT_DATA_PREFIXES = ("/v1/cases", "/dashboard")
DOCS_PREFIXES = ("/docs", "/redoc")
HSTS = "max-age=31536000; includeSubDomains"

STYLE_BLOCK = re.compile(r"<style[^>]*>(.*?)</style>", re.S | re.I)

API_CSP = "default-src 'none'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'"
"""JSON and CSV responses: nothing to load, nothing to frame."""

DOCS_CSP = (
    "default-src 'none'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
    "img-src 'self' data:; font-src 'self' data:; connect-src 'self'; worker-src blob:; "
    "frame-ancestors 'none'; base-uri 'none'; form-action 'none'"
)
"""Swagger UI and ReDoc: scripts from this service only (no inline script, no CDN);
inline styles are allowed because ReDoc injects its styles at run time. These pages
carry no patient data."""


def style_hashes(templates: Path = DASHBOARD_TEMPLATES) -> list[str]:
    """CSP sources (``'sha256-...'``) of every inline ``<style>`` block in the templates.

    A block must be literal text (no template expression), as the browser hashes
    what it receives."""
    out: set[str] = set()
    for path in sorted(templates.glob("*.html")):
        for block in STYLE_BLOCK.findall(path.read_text(encoding="utf-8")):
            if "{{" in block or "{%" in block:
                raise ValueError(f"{path.name}: a <style> block with a template expression")
            digest = base64.b64encode(hashlib.sha256(block.encode()).digest()).decode()
            out.add(f"'sha256-{digest}'")
    return sorted(out)


def dashboard_csp(hashes: Iterable[str]) -> str:
    """The dashboard's policy: server-rendered HTML with inline SVG, no script."""
    styles = " ".join(hashes) or "'none'"
    return (
        f"default-src 'none'; style-src {styles}; img-src 'self' data:; "
        "form-action 'self'; frame-ancestors 'none'; base-uri 'none'"
    )


class SecurityHeaders:
    """ASGI middleware adding the security headers to every HTTP response."""

    def __init__(self, app: ASGIApp, behind_tls: bool = False) -> None:
        self.app = app
        self.behind_tls = behind_tls
        self.dashboard_csp = dashboard_csp(style_hashes())

    def headers_for(self, scope: Scope) -> list[tuple[bytes, bytes]]:
        path: str = scope.get("path", "")
        if path.startswith("/dashboard"):
            csp = self.dashboard_csp
        elif path.startswith(DOCS_PREFIXES):
            csp = DOCS_CSP
        else:
            csp = API_CSP
        out = [
            (b"content-security-policy", csp.encode()),
            (b"x-content-type-options", b"nosniff"),
            (b"referrer-policy", b"no-referrer"),
            (b"x-frame-options", b"DENY"),
        ]
        if self.behind_tls or scope.get("scheme") == "https":
            out.append((b"strict-transport-security", HSTS.encode()))
        if path.startswith(PATIENT_DATA_PREFIXES):
            out.append((b"cache-control", b"no-store"))
            out.append((b"pragma", b"no-cache"))
        return out

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        extra = self.headers_for(scope)
        names = {name for name, _ in extra}

        async def send_with_headers(message: Message) -> None:
            if message["type"] == "http.response.start":
                kept = [(k, v) for k, v in message.get("headers", []) if k.lower() not in names]
                message["headers"] = kept + extra
            await send(message)

        await self.app(scope, receive, send_with_headers)
