"""Limits (issue 10, docs/security.md): the request-body cap and the per-tenant
submission limits.

- :class:`BodyLimit`, a pure ASGI middleware, reads at most ``max_body_bytes`` of a
  request body before anything else runs (routing, the API key check, JSON parsing).
  A ``Content-Length`` above the cap is a 413 without reading a byte; a body that
  streams past the cap (chunked, or a lying length) is a 413 as soon as it does. What
  passes is buffered (at most the cap) and replayed to the app.
- :func:`check_submission_limits`: a tenant may submit at most
  ``submission_rate_limit`` cases per ``submission_rate_window_s`` and hold at most
  ``max_unfinished_cases`` queued or running cases; both are 429 with
  ``Retry-After``. Both are counted in the database, so every API process sees the
  same numbers (concurrent requests may overshoot by the number in flight).
"""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime, timedelta

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from app.db import as_utc, db_time
from app.models import Case
from app.problems import ProblemError
from app.schemas import FieldError
from app.settings import Settings
from app.validation import ASGIApp, Message, Receive, Scope, Send
from solver.vocabulary import CaseState

UNFINISHED = (CaseState.QUEUED.value, CaseState.RUNNING.value)
UNFINISHED_RETRY_AFTER_S = 30
"""Retry-After of the unfinished-cases cap: about the time a 1D case takes."""


class BodyTooLarge(Exception):
    pass


def _problem(status: int, title: str, detail: str, path: str) -> bytes:
    return json.dumps(
        {
            "type": "about:blank",
            "title": title,
            "status": status,
            "detail": detail,
            "instance": path,
        }
    ).encode()


class BodyLimit:
    """ASGI middleware: a request body over ``max_bytes`` is a 413 problem+json,
    answered before the app runs; memory held per request is at most ``max_bytes``."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def _reply(self, send: Send, status: int, title: str, detail: str, path: str) -> None:
        body = _problem(status, title, detail, path)
        await send(
            {
                "type": "http.response.start",
                "status": status,
                "headers": [
                    (b"content-type", b"application/problem+json"),
                    (b"content-length", str(len(body)).encode()),
                    (b"connection", b"close"),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path = scope.get("path", "")
        too_large = f"The request body exceeds {self.max_bytes} bytes."
        lengths = [v for k, v in scope.get("headers", ()) if k == b"content-length"]
        if lengths:
            try:
                declared = int(lengths[0])
            except ValueError:
                declared = -1
            if declared < 0 or any(v != lengths[0] for v in lengths):
                await self._reply(send, 400, "Bad Request", "Invalid Content-Length.", path)
                return
            if declared > self.max_bytes:
                await self._reply(send, 413, "Content Too Large", too_large, path)
                return
        chunks: list[bytes] = []
        size = 0
        tail: list[Message] = []
        while True:
            message = await receive()
            if message["type"] != "http.request":  # the client went away
                tail.append(message)
                break
            chunk = message.get("body", b"")
            size += len(chunk)
            if size > self.max_bytes:
                await self._reply(send, 413, "Content Too Large", too_large, path)
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        body = b"".join(chunks)
        chunks.clear()
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if not replayed:
                replayed = True
                if tail:
                    return tail.pop(0)
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)


def is_replay(session: Session, tenant_id: str, idempotency_key: str | None) -> bool:
    """The tenant already has a case under this Idempotency-Key (a replay is never limited)."""
    if idempotency_key is None:
        return False
    found = session.scalar(
        select(Case.id).where(Case.tenant_id == tenant_id, Case.idempotency_key == idempotency_key)
    )
    return found is not None


def _too_many(detail: str, field: str, retry_after_s: int, type_: str) -> ProblemError:
    return ProblemError(
        429,
        detail,
        [FieldError(field=field, location="tenant", message=detail, type=type_)],
        headers={"Retry-After": str(max(1, retry_after_s))},
    )


def check_submission_limits(session: Session, tenant_id: str, settings: Settings) -> None:
    """Raise a 429 :class:`ProblemError` (with Retry-After) when the tenant is over its
    submission rate or its cap on unfinished cases."""
    if settings.max_unfinished_cases > 0:
        unfinished = (
            session.scalar(
                select(func.count())
                .select_from(Case)
                .where(Case.tenant_id == tenant_id, Case.status.in_(UNFINISHED))
            )
            or 0
        )
        if unfinished >= settings.max_unfinished_cases:
            raise _too_many(
                f"This tenant has {unfinished} unfinished (queued or running) cases, the most "
                f"allowed is {settings.max_unfinished_cases}: retry when some have finished.",
                "unfinished_cases",
                UNFINISHED_RETRY_AFTER_S,
                "unfinished_cases_limit",
            )
    if settings.submission_rate_limit > 0:
        window = timedelta(seconds=settings.submission_rate_window_s)
        now = db_time(session, datetime.now(UTC))
        recent = (
            select(Case.created_at)
            .where(Case.tenant_id == tenant_id, Case.created_at >= now - window)
            .order_by(Case.created_at.desc())
            .limit(settings.submission_rate_limit)
            .subquery()
        )
        count, oldest = session.execute(
            select(func.count(), func.min(recent.c.created_at)).select_from(recent)
        ).one()
        if count >= settings.submission_rate_limit:
            # the window frees a slot when the oldest of the last `limit` cases leaves it
            wait = (as_utc(oldest) + window - as_utc(now)).total_seconds() if oldest else 1.0
            raise _too_many(
                f"This tenant submitted {count} cases in the last "
                f"{settings.submission_rate_window_s} s, the most allowed is "
                f"{settings.submission_rate_limit}.",
                "submission_rate",
                math.ceil(wait),
                "submission_rate_limit",
            )
