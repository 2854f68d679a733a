"""Validators for every value a request carries outside its JSON body: path, query,
header, form and cookie values (issue 10, docs/security.md).

Two layers:

- typed parameters for the routes (:data:`CaseIdPath`, :data:`Offset`,
  :data:`SafeText`, ...): the OpenAPI document states them and a bad value is a 422
  naming the parameter;
- :class:`RequestGuard`, an ASGI middleware that answers 422 to any request whose
  path, query string or cookies carry a control character (a NUL byte makes
  PostgreSQL refuse the query, which was a 500) before any route sees it, so a route
  that forgets a validator still never passes one to the database.

Reusable by the dashboard: :func:`no_control_chars` (a pydantic ``AfterValidator``)
and :func:`has_control_chars` for form and cookie values.
"""

from __future__ import annotations

import json
import re
import uuid
from collections.abc import Awaitable, Callable, MutableMapping
from typing import Annotated, Any
from urllib.parse import parse_qsl

from fastapi import Path, Query
from pydantic import AfterValidator
from starlette.requests import cookie_parser

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]

CONTROL_CHARS = re.compile(r"[\x00-\x1f\x7f]")
"""C0 controls and DEL. Tab, CR and LF are included: no parameter of this service
carries multi-line text."""

MAX_OFFSET = 1_000_000
"""Largest page offset (list endpoints and the dashboard): far below any SQL integer
limit, far above any tenant's case count."""

GUARDED_HEADERS = {b"x-api-key": "X-API-Key", b"idempotency-key": "Idempotency-Key"}
"""Headers whose values reach the database."""

MAX_PAGE_SIZE = 100
MAX_TEXT_LENGTH = 200
"""Longest free-text parameter (Idempotency-Key, a filter value)."""


def has_control_chars(value: str) -> bool:
    """True when ``value`` contains a C0 control character or DEL (NUL included)."""
    return CONTROL_CHARS.search(value) is not None


def no_control_chars(value: str | None) -> str | None:
    """Pydantic ``AfterValidator``: reject control characters (NUL bytes included)."""
    if value is not None and has_control_chars(value):
        raise ValueError("must not contain control characters")
    return value


def case_id_str(value: uuid.UUID) -> str:
    """A case id as it is stored: the canonical lower-case hyphenated UUID."""
    return str(value)


SafeText = Annotated[str, AfterValidator(no_control_chars)]
"""A string without control characters."""

CaseIdPath = Annotated[uuid.UUID, Path(description="Case id (a UUID).")]
"""A case id in a path: anything but a UUID is a 422 naming ``case_id``."""

Offset = Annotated[
    int, Query(ge=0, le=MAX_OFFSET, description=f"Items to skip (0 to {MAX_OFFSET}).")
]
"""A page offset, bounded (an unbounded one overflowed PostgreSQL's BIGINT: a 500)."""

PageSize = Annotated[
    int, Query(ge=1, le=MAX_PAGE_SIZE, description=f"Page size (1 to {MAX_PAGE_SIZE}).")
]

StatusText = Annotated[
    str | None,
    Query(max_length=32, description="Only cases in this status."),
    AfterValidator(no_control_chars),
]
"""A free-text status filter (the dashboard ignores an unknown one)."""


def _problem_422(path: str, errors: list[dict[str, str]]) -> bytes:
    summary = "; ".join(f"{e['field']}: {e['message']}" for e in errors[:5])
    doc: dict[str, Any] = {
        "type": "about:blank",
        "title": "Unprocessable Content",
        "status": 422,
        "detail": f"Invalid request: {summary}",
    }
    if not has_control_chars(path):
        doc["instance"] = path
    doc["errors"] = errors
    return json.dumps(doc).encode()


def control_char_errors(scope: Scope) -> list[dict[str, str]]:
    """Where a request's path, query string, cookies or key headers carry control characters."""
    message = "must not contain control characters"
    errors: list[dict[str, str]] = []

    def err(field: str, location: str) -> None:
        errors.append(
            {"field": field, "location": location, "message": message, "type": "control_characters"}
        )

    if has_control_chars(scope.get("path", "")):
        err("path", "path")
    raw_query = scope.get("query_string", b"").decode("latin-1")
    for name, value in parse_qsl(raw_query, keep_blank_values=True):
        if has_control_chars(name) or has_control_chars(value):
            err(name if not has_control_chars(name) else "query", "query")
    for name, value in scope.get("headers", ()):
        if name in GUARDED_HEADERS and has_control_chars(value.decode("latin-1")):
            err(GUARDED_HEADERS[name], "header")
        if name == b"cookie":
            for cname, cvalue in cookie_parser(value.decode("latin-1")).items():
                if has_control_chars(cname) or has_control_chars(cvalue):
                    err(cname if not has_control_chars(cname) else "cookie", "cookie")
    return errors


class RequestGuard:
    """ASGI middleware: a control character in the path, the query or a cookie is a
    422 problem+json naming where, before routing, authentication or the database."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        errors = control_char_errors(scope)
        if not errors:
            await self.app(scope, receive, send)
            return
        body = _problem_422(scope.get("path", ""), errors)
        await send(
            {
                "type": "http.response.start",
                "status": 422,
                "headers": [
                    (b"content-type", b"application/problem+json"),
                    (b"content-length", str(len(body)).encode()),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})
