"""The database is unreachable: every route answers 503 problem+json with Retry-After.

An exception handler for SQLAlchemy's connection errors (``OperationalError``, a
``DBAPIError`` whose connection was invalidated, ``InterfaceError``, the pool's
``TimeoutError``): the request fails fast (the engine's connect timeout and pool wait
are short, :mod:`app.db`), never hangs and is never a 500; what the request was writing
is rolled back with its session, so nothing is half-written.
"""

from __future__ import annotations

import logging

from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse
from sqlalchemy.exc import DBAPIError, InterfaceError, OperationalError
from sqlalchemy.exc import TimeoutError as PoolTimeoutError

from app.problems import problem_response

log = logging.getLogger(__name__)

RETRY_AFTER_S = 5


def is_outage(exc: BaseException) -> bool:
    """A connection-level database error (not a bad statement or a constraint)."""
    if isinstance(exc, OperationalError | InterfaceError | PoolTimeoutError):
        return True
    return isinstance(exc, DBAPIError) and bool(exc.connection_invalidated)


def outage_response(request: Request, exc: BaseException) -> JSONResponse:
    log.warning("database unreachable on %s %s: %s", request.method, request.url.path, exc)
    return problem_response(
        request,
        503,
        "The database is unreachable; try again shortly.",
        headers={"Retry-After": str(RETRY_AFTER_S)},
    )


def install_outage_handler(app: FastAPI) -> None:
    async def handler(request: Request, exc: Exception) -> JSONResponse:
        if not is_outage(exc):
            raise exc
        return outage_response(request, exc)

    for cls in (OperationalError, InterfaceError, PoolTimeoutError, DBAPIError):
        app.add_exception_handler(cls, handler)
