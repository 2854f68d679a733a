"""The one logging set-up of the API and the worker.

:func:`setup_logging` puts one handler on the root logger (JSON lines or plain text,
``COROFLOW_LOG_FORMAT``) and routes uvicorn's loggers through it. Every line carries
``timestamp``, ``level``, ``logger``, ``message`` and, when known, ``case_id``,
``tenant_id``, ``task``, ``task_id`` and ``stage``: context fields held in a
contextvar, set per request by :class:`LogContextMiddleware` (the case id from the
path, the tenant by whoever authenticates the request, through
:func:`bind_log_context`) and per task by the worker (:func:`log_context`).

:class:`RedactFilter`, on the handler, removes secrets from every record before it
is formatted (message, arguments, exception and stack text): API keys
(``cf_<key id>_<secret>``: the key id stays, it is no secret), dashboard session
tokens (``cfs_...``), the values of the ``X-API-Key``, ``Cookie``, ``Set-Cookie``
and ``Authorization`` headers in whatever shape they are printed (``name: value``,
a dict, ASGI's byte tuples), and passwords in URLs. See ``docs/security-dashboard.md``.
"""

from __future__ import annotations

import json
import logging
import re
import sys
import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar, Token
from datetime import UTC, datetime
from typing import IO, Any

from starlette.types import ASGIApp, Receive, Scope, Send

CONTEXT_FIELDS = ("case_id", "tenant_id", "task", "task_id", "stage")
UVICORN_LOGGERS = ("uvicorn", "uvicorn.error", "uvicorn.access", "uvicorn.asgi")
LEVELS = {"trace": 5, "debug": 10, "info": 20, "warning": 30, "error": 40, "critical": 50}

_context: ContextVar[dict[str, str] | None] = ContextVar("coroflow_log_context", default=None)

# --- context -----------------------------------------------------------------------


def set_log_context(**fields: object) -> Token[dict[str, str] | None]:
    """Start a context with these fields (added to the current ones); returns the token
    for :func:`reset_log_context`. ``None`` values are left out."""
    current = _context.get() or {}
    return _context.set({**current, **_clean(fields)})


def reset_log_context(token: Token[dict[str, str] | None]) -> None:
    _context.reset(token)


@contextmanager
def log_context(**fields: object) -> Iterator[None]:
    token = set_log_context(**fields)
    try:
        yield
    finally:
        reset_log_context(token)


def bind_log_context(**fields: object) -> None:
    """Add fields to the current context in place, so that they reach the enclosing
    request's later lines too (FastAPI runs sync dependencies in a copy of the
    context: a new contextvar value set there would not be seen outside it)."""
    current = _context.get()
    if current is None:
        _context.set(_clean(fields))
    else:
        current.update(_clean(fields))


def current_log_context() -> dict[str, str]:
    return dict(_context.get() or {})


def _clean(fields: dict[str, object]) -> dict[str, str]:
    return {k: str(v)[:200] for k, v in fields.items() if v is not None}


# --- redaction ---------------------------------------------------------------------

REDACTED = "[REDACTED]"
_SECRET_HEADERS = r"x-api-key|cookie|set-cookie|authorization|proxy-authorization"
_PATTERNS: tuple[tuple[re.Pattern[str], str], ...] = (
    # a quoted header and its quoted value: "{'cookie': 'v'}", "(b'x-api-key', b'v')"
    (
        re.compile(
            r"""(?i)(b?(['"])(?:""" + _SECRET_HEADERS + r""")\2\s*[:,]\s*b?(['"]))"""
            r"""(?:(?!\3).)*"""
        ),
        r"\1" + REDACTED,
    ),
    # a header line or a setting: "X-API-Key: v", "cookie=v" (to the end of the line)
    (
        re.compile(r"""(?i)((?<![\w'"-])(?:""" + _SECRET_HEADERS + r""")\s*[:=]\s*)[^\r\n]+"""),
        r"\1" + REDACTED,
    ),
    # API keys: cf_<16 hex>_<secret>; anything else that looks like one
    (re.compile(r"\b(cf_[0-9a-f]{16}_)[A-Za-z0-9_\-]+"), r"\1" + REDACTED),
    (re.compile(r"\bcf_[A-Za-z0-9\-]{8,}_[A-Za-z0-9_\-]+"), "cf_" + REDACTED),
    # dashboard session tokens
    (re.compile(r"\bcfs_[A-Za-z0-9_\-]+"), "cfs_" + REDACTED),
    # a password in a URL: scheme://user:password@host
    (re.compile(r"(\b[a-zA-Z][\w+.\-]*://[^:/@\s'\"]*:)[^@\s'\"]+(@)"), r"\1" + REDACTED + r"\2"),
)


def redact(text: str) -> str:
    """``text`` with every secret the module knows replaced by ``[REDACTED]``."""
    for pattern, replacement in _PATTERNS:
        text = pattern.sub(replacement, text)
    return text


class RedactFilter(logging.Filter):
    """Redacts a record in place: its message (arguments merged in), exception text and
    stack text. On the handler, so records from every logger pass through it."""

    def filter(self, record: logging.LogRecord) -> bool:
        try:
            message = record.getMessage()
        except Exception:  # a bad format string: keep what there is
            message = f"{record.msg!r} {record.args!r}"
        record.msg = redact(message)
        record.args = None
        if record.exc_info and not record.exc_text:
            record.exc_text = "".join(traceback.format_exception(*record.exc_info)).rstrip("\n")
        if record.exc_text:
            record.exc_text = redact(record.exc_text)
        if record.stack_info:
            record.stack_info = redact(record.stack_info)
        return True


class ContextFilter(logging.Filter):
    """Puts the context fields on the record (``None`` when unknown)."""

    def filter(self, record: logging.LogRecord) -> bool:
        context = _context.get() or {}
        for name in CONTEXT_FIELDS:
            if getattr(record, name, None) is None:
                setattr(record, name, context.get(name))
        return True


# --- formatters --------------------------------------------------------------------


class JsonFormatter(logging.Formatter):
    """One JSON object a line; the context fields only when known."""

    def format(self, record: logging.LogRecord) -> str:
        out: dict[str, Any] = {
            "timestamp": datetime.fromtimestamp(record.created, UTC).isoformat(
                timespec="milliseconds"
            ),
            "level": record.levelname,
            "logger": record.name,
            "message": record.getMessage(),
        }
        for name in CONTEXT_FIELDS:
            value = getattr(record, name, None)
            if value is not None:
                out[name] = value
        if record.exc_info and not record.exc_text:
            record.exc_text = self.formatException(record.exc_info)
        if record.exc_text:
            out["exception"] = record.exc_text
        if record.stack_info:
            out["stack"] = record.stack_info
        return json.dumps(out, ensure_ascii=True, default=str)


class TextFormatter(logging.Formatter):
    """``timestamp LEVEL logger [case_id=... tenant_id=...] message``."""

    def __init__(self) -> None:
        super().__init__("%(asctime)s %(levelname)s %(name)s%(context)s %(message)s")

    def format(self, record: logging.LogRecord) -> str:
        pairs = [
            f"{name}={getattr(record, name)}"
            for name in CONTEXT_FIELDS
            if getattr(record, name, None) is not None
        ]
        record.context = f" [{' '.join(pairs)}]" if pairs else ""
        return super().format(record)


# --- installation ------------------------------------------------------------------


class _CoroflowHandler(logging.StreamHandler[Any]):
    """Marks the handler this module installed (replaced, never duplicated)."""


class _StderrNow:
    """Whatever ``sys.stderr`` is when a line is written (test runners swap it)."""

    def write(self, text: str) -> int:
        return sys.stderr.write(text)

    def flush(self) -> None:
        sys.stderr.flush()


def level_of(name: str | int | None) -> int:
    if isinstance(name, int):
        return name
    return LEVELS.get((name or "info").strip().lower(), logging.INFO)


def make_handler(fmt: str, stream: IO[str] | None = None) -> logging.Handler:
    handler = _CoroflowHandler(stream or _StderrNow())
    handler.addFilter(ContextFilter())
    handler.addFilter(RedactFilter())
    handler.setFormatter(JsonFormatter() if fmt == "json" else TextFormatter())
    return handler


def setup_logging(
    level: str | int | None, fmt: str = "json", stream: IO[str] | None = None
) -> None:
    """Install the one handler on the root logger (replacing one installed before,
    leaving any other, e.g. pytest's, in place) and send uvicorn's loggers to it."""
    root = logging.getLogger()
    for mine in [h for h in root.handlers if isinstance(h, _CoroflowHandler)]:
        root.removeHandler(mine)
    root.addHandler(make_handler(fmt, stream))
    root.setLevel(level_of(level))
    for name in UVICORN_LOGGERS:
        logger = logging.getLogger(name)
        for old in list(logger.handlers):
            logger.removeHandler(old)
        logger.propagate = True


CASE_PATH = re.compile(r"^/(?:v1|dashboard)/cases/([0-9A-Za-z-]{1,64})(?:/|$)")


class LogContextMiddleware:
    """A fresh log context per HTTP request, with the case id when the path names one
    (only an id-shaped one: anything else stays out of the logs)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        match = CASE_PATH.match(scope.get("path", ""))
        token = _context.set({"case_id": match.group(1)} if match else {})
        try:
            await self.app(scope, receive, send)
        finally:
            _context.reset(token)
