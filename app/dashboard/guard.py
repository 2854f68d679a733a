"""The dashboard's POST guards: the Origin check (Referer as fallback) and a bounded,
tolerant reader of the urlencoded form (see ``docs/security-dashboard.md``)."""

from __future__ import annotations

from urllib.parse import parse_qs, urlsplit

from fastapi import Request

from app.settings import Settings

MAX_FORM_BYTES = 4096
"""A login or logout form is a key or a CSRF token: far below this."""
MAX_FORM_FIELDS = 8
DEFAULT_PORTS = {"http": 80, "https": 443}


class FormTooLarge(Exception):
    pass


class FormMalformed(Exception):
    pass


def normalize_origin(url: str) -> str | None:
    """``scheme://host[:port]`` of an Origin or Referer value, lower case, default port
    dropped; None if it is not an http(s) URL with a host."""
    try:
        parts = urlsplit(url.strip())
        port = parts.port
    except ValueError:  # a bad port or IPv6 literal
        return None
    scheme = parts.scheme.lower()
    host = parts.hostname
    if scheme not in DEFAULT_PORTS or not host:
        return None
    if ":" in host:
        host = f"[{host}]"
    if port is None or port == DEFAULT_PORTS[scheme]:
        return f"{scheme}://{host}"
    return f"{scheme}://{host}:{port}"


def allowed_origins(request: Request, settings: Settings) -> set[str]:
    """The request's own origin (its Host under its scheme, and under https too when
    cookies are Secure, i.e. TLS ends at a proxy) plus the configured ones."""
    out = set()
    host = request.headers.get("host")
    if host:
        schemes = {request.url.scheme} | ({"https"} if settings.secure_cookies else set())
        for scheme in schemes:
            own = normalize_origin(f"{scheme}://{host}")
            if own:
                out.add(own)
    for item in settings.dashboard_allowed_origins.split(","):
        configured = normalize_origin(item) if item.strip() else None
        if configured:
            out.add(configured)
    return out


def origin_ok(request: Request, settings: Settings) -> bool:
    """A state-changing dashboard POST comes from the dashboard's own origin: its Origin
    header (else its Referer's origin) is allowed. Neither header: refused unless
    ``dashboard_allow_missing_origin``. ``Origin: null`` (a sandboxed or privacy-
    stripped request) is refused."""
    origin = request.headers.get("origin")
    if origin is None:
        referer = request.headers.get("referer")
        if referer is None:
            return settings.dashboard_allow_missing_origin
        origin = referer
    normalized = normalize_origin(origin)
    return normalized is not None and normalized in allowed_origins(request, settings)


async def read_form(request: Request) -> dict[str, str]:
    """The urlencoded body as {field: first value}, read up to :data:`MAX_FORM_BYTES`
    (:class:`FormTooLarge` beyond it, before reading the rest); undecodable bytes are
    replaced, so a value may hold anything: the callers check their fields' shape."""
    declared = request.headers.get("content-length")
    if declared is not None:
        if not declared.isascii() or not declared.isdigit():
            raise FormMalformed("bad Content-Length")
        if int(declared) > MAX_FORM_BYTES:
            raise FormTooLarge()
    body = bytearray()
    async for chunk in request.stream():
        body += chunk
        if len(body) > MAX_FORM_BYTES:
            raise FormTooLarge()
    try:
        fields = parse_qs(bytes(body).decode("utf-8", "replace"), max_num_fields=MAX_FORM_FIELDS)
    except ValueError as exc:  # too many fields
        raise FormMalformed(str(exc)) from exc
    return {name: values[0] for name, values in fields.items() if values}
