"""RFC 9457 problem+json for every error, 422 naming the offending field and its bound."""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from app.schemas import FieldError, Problem
from solver.field_paths import field_path

log = logging.getLogger(__name__)

PROBLEM_MEDIA_TYPE = "application/problem+json"
BOUND_KEYS = ("gt", "ge", "lt", "le", "min_length", "max_length", "expected", "pattern")
TITLES = {
    400: "Bad Request",
    401: "Unauthorized",
    404: "Not Found",
    405: "Method Not Allowed",
    406: "Not Acceptable",
    409: "Conflict",
    413: "Content Too Large",
    415: "Unsupported Media Type",
    422: "Unprocessable Content",
    429: "Too Many Requests",
    500: "Internal Server Error",
    503: "Service Unavailable",
}


class ProblemError(Exception):
    """Raise from a route to answer with a problem document."""

    def __init__(
        self,
        status: int,
        detail: str,
        errors: list[FieldError] | None = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(detail)
        self.status, self.detail, self.errors, self.headers = status, detail, errors, headers


def problem_response(
    request: Request,
    status: int,
    detail: str | None,
    errors: list[FieldError] | None = None,
    headers: dict[str, str] | None = None,
) -> JSONResponse:
    body = Problem(
        title=TITLES.get(status, "Error"),
        status=status,
        detail=detail,
        instance=request.url.path,
        errors=errors,
    )
    return JSONResponse(
        body.model_dump(mode="json", exclude_none=True),
        status_code=status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers=headers,
    )


def _bound(ctx: dict[str, Any] | None) -> dict[str, float | int | str] | None:
    if not ctx:
        return None
    out = {
        k: (v if isinstance(v, int | float) and not isinstance(v, bool) else str(v))
        for k, v in ctx.items()
        if k in BOUND_KEYS
    }
    return out or None


def field_errors(errors: list[dict[str, Any]]) -> list[FieldError]:
    """FastAPI/pydantic validation errors as named fields with their bound."""
    out = []
    for err in errors:
        loc = list(err.get("loc", ()))
        where = str(loc[0]) if loc else "body"
        path = field_path(loc[1:], root=where)
        msg = str(err.get("msg", "invalid"))
        bound = _bound(err.get("ctx"))
        if bound and not any(str(v) in msg for v in bound.values()):
            msg = f"{msg} ({', '.join(f'{k} {v}' for k, v in bound.items())})"
        out.append(
            FieldError(
                field=path, location=where, message=msg, type=str(err.get("type")), bound=bound
            )
        )
    return out


def install_problem_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = list(exc.errors())
        if any(e.get("type") == "json_invalid" for e in errors):
            return problem_response(request, 400, "The request body is not valid JSON.")
        named = field_errors(errors)
        summary = "; ".join(f"{e.field}: {e.message}" for e in named[:5])
        return problem_response(request, 422, f"Invalid request: {summary}", named)

    @app.exception_handler(ProblemError)
    async def _problem(request: Request, exc: ProblemError) -> JSONResponse:
        return problem_response(request, exc.status, exc.detail, exc.errors, exc.headers)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        return problem_response(
            request, exc.status_code, str(exc.detail), headers=getattr(exc, "headers", None)
        )

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error on %s", request.url.path)
        return problem_response(request, 500, "Internal error; the incident was logged.")


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` entries for the given error statuses (problem+json)."""
    descriptions = {
        400: "Malformed request (e.g. the body is not JSON).",
        401: "Missing, unknown or revoked API key.",
        404: "No such case for this tenant.",
        409: "The case is not in a state that allows this.",
        413: "The request body is larger than the service accepts (COROFLOW_MAX_BODY_BYTES).",
        422: "Validation failed; `errors` names each offending field and its bound.",
        429: "Over the tenant's submission rate or its cap on unfinished cases; see Retry-After.",
        503: "A dependency (database or broker) is unreachable.",
    }
    return {
        s: {
            "model": Problem,
            "description": descriptions.get(s, TITLES.get(s, "Error")),
        }
        for s in statuses
    }


def problem_media_types(openapi: dict[str, Any]) -> dict[str, Any]:
    """Document every 4xx/5xx response as application/problem+json."""
    for path_item in openapi.get("paths", {}).values():
        for operation in path_item.values():
            if not isinstance(operation, dict):
                continue
            for status, response in operation.get("responses", {}).items():
                content = response.get("content", {})
                if str(status)[0] in "45" and "application/json" in content:
                    content[PROBLEM_MEDIA_TYPE] = content.pop("application/json")
    return openapi
