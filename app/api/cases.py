"""``/v1/cases``: submit, list, status, result, waveforms, cancel."""

from __future__ import annotations

import uuid
from datetime import datetime
from typing import Annotated, Literal

from fastapi import APIRouter, Body, Header, Query, Request, Response
from fastapi.responses import JSONResponse
from pydantic import AfterValidator
from sqlalchemy.orm import Session

from app import cases as svc
from app.deps import EnqueuerDep, SessionDep, SettingsDep, TenantDep
from app.limits import check_submission_limits, is_replay
from app.models import Case, Tenant
from app.problems import ProblemError, problem_responses
from app.schemas import CasePage, CaseResultPublic, CaseStatus, FieldError, WaveformList
from app.validation import MAX_TEXT_LENGTH, CaseIdPath, Offset, PageSize, no_control_chars
from solver.results import WAVEFORM_CSV_COLUMNS, waveforms_csv
from solver.spec import EXAMPLE_CASE, CaseSpec
from solver.vocabulary import (
    CaseState,
    Condition,
    Fidelity,
    Rheology,
    WaveformLocation,
    WaveformQuantity,
)

router = APIRouter(prefix="/v1/cases", tags=["cases"])

CaseId = CaseIdPath

EXAMPLE_1D = {**EXAMPLE_CASE, "fidelity": "1d"}


def _case_or_404(session: Session, tenant: Tenant, case_id: uuid.UUID) -> Case:
    case = svc.get_case(session, tenant.id, str(case_id))
    if case is None:
        raise ProblemError(404, f"No case {case_id} for this tenant.")
    return case


def _network_checks(request: Request, spec: CaseSpec) -> None:
    """Checks that need the network (lesion fits its segment, ...) -> 422 naming the field."""
    from solver.pipeline import CaseInputError

    try:
        request.app.state.case_checker(spec)
    except CaseInputError as exc:
        raise ProblemError(
            422,
            f"Invalid request: {exc.field}: {exc.message}",
            [FieldError(field=exc.field, location="body", message=exc.message, type="case_input")],
        ) from exc


@router.post(
    "",
    status_code=202,
    response_model=CaseStatus,
    summary="Submit a case",
    description=(
        "Validates the case, stores it, then queues it. Answers 202 with a Location "
        "header pointing at the case's status resource. With an `Idempotency-Key`, "
        "the same key and body give back the same case; the same key with another body is a 422."
    ),
    responses={
        202: {
            "description": "Accepted; poll the Location.",
            "headers": {
                "Location": {"schema": {"type": "string"}, "description": "The case's status URL."}
            },
        },
        **problem_responses(400, 401, 413, 422, 429),
    },
)
def submit_case(
    request: Request,
    response: Response,
    settings: SettingsDep,
    session: SessionDep,
    tenant: TenantDep,
    spec: Annotated[
        CaseSpec,
        Body(
            openapi_examples={
                "full_chain": {"summary": "1D + 2D, Newtonian", "value": EXAMPLE_CASE},
                "one_d": {"summary": "1D only (seconds)", "value": EXAMPLE_1D},
            }
        ),
    ],
    idempotency_key: Annotated[
        str | None,
        Header(
            alias="Idempotency-Key",
            min_length=1,
            max_length=MAX_TEXT_LENGTH,
            description="Client-chosen key making the submission safe to retry.",
        ),
        AfterValidator(no_control_chars),
    ] = None,
) -> CaseStatus:
    if not is_replay(session, tenant.id, idempotency_key):  # a replay is never limited
        check_submission_limits(session, tenant.id, settings)
    _network_checks(request, spec)
    try:
        created = svc.create_case(session, tenant.id, spec, idempotency_key)
    except svc.IdempotencyConflict:
        raise ProblemError(
            422,
            "Idempotency-Key was already used with a different request body.",
            [
                FieldError(
                    field="Idempotency-Key",
                    location="header",
                    type="idempotency_conflict",
                    message="key reused with a different body",
                )
            ],
        ) from None
    response.headers["Location"] = f"/v1/cases/{created.case.id}"
    if created.replayed:
        response.headers["Idempotent-Replayed"] = "true"
    return svc.status_of(created.case)


@router.get(
    "",
    response_model=CasePage,
    summary="List the tenant's cases",
    responses=problem_responses(401, 422),
)
def list_cases(
    request: Request,
    session: SessionDep,
    tenant: TenantDep,
    status: Annotated[CaseState | None, Query(description="Only cases in this status.")] = None,
    created_after: Annotated[
        datetime | None, Query(description="Created at or after (ISO 8601).")
    ] = None,
    created_before: Annotated[
        datetime | None, Query(description="Created before (ISO 8601).")
    ] = None,
    limit: PageSize = 20,
    offset: Offset = 0,
) -> CasePage:
    rows, total = svc.list_cases(
        session,
        tenant.id,
        status=status,
        created_after=created_after,
        created_before=created_before,
        limit=limit,
        offset=offset,
    )
    nxt = None
    if offset + len(rows) < total:
        nxt = str(request.url.include_query_params(offset=offset + limit, limit=limit))
    return CasePage(
        items=[svc.status_of(c) for c in rows], total=total, limit=limit, offset=offset, next=nxt
    )


@router.get(
    "/{case_id}",
    response_model=CaseStatus,
    summary="A case's status, stage and progress",
    responses=problem_responses(401, 404, 422),
)
def get_case(case_id: CaseId, session: SessionDep, tenant: TenantDep) -> CaseStatus:
    return svc.status_of(_case_or_404(session, tenant, case_id))


@router.get(
    "/{case_id}/result",
    response_model=CaseResultPublic,
    summary="Indices per rheology model and fidelity",
    responses=problem_responses(401, 404, 409, 422),
)
def get_result(case_id: CaseId, session: SessionDep, tenant: TenantDep) -> CaseResultPublic:
    case = _case_or_404(session, tenant, case_id)
    if case.status != CaseState.SUCCEEDED:
        raise ProblemError(409, f"Case is {case.status}; results exist once it has succeeded.")
    return CaseResultPublic(
        case_id=case.id,
        solver_version=case.solver_version,
        indices=svc.result_indices(session, case.id),
        statistics=case.statistics or {},
        warnings=case.warnings or [],
    )


@router.get(
    "/{case_id}/waveforms",
    response_model=WaveformList,
    summary="Waveforms over the reported cycle (JSON or CSV)",
    description="CSV (long format, one sample a row) with `format=csv` or `Accept: text/csv`.",
    responses={
        200: {
            "content": {
                "text/csv": {
                    "schema": {"type": "string"},
                    "example": ",".join(WAVEFORM_CSV_COLUMNS)
                    + "\nrest,newtonian,1d,lesion_distal,pressure,mmHg,0,82.1\n",
                }
            }
        },
        **problem_responses(401, 404, 409, 422),
    },
)
def get_waveforms(
    request: Request,
    case_id: CaseId,
    session: SessionDep,
    tenant: TenantDep,
    quantity: Annotated[WaveformQuantity | None, Query()] = None,
    location: Annotated[WaveformLocation | None, Query()] = None,
    condition: Annotated[Condition | None, Query()] = None,
    rheology: Annotated[Rheology | None, Query()] = None,
    fidelity: Annotated[Fidelity | None, Query()] = None,
    format: Annotated[
        Literal["json", "csv"] | None, Query(description="Overrides the Accept header.")
    ] = None,
) -> Response:
    case = _case_or_404(session, tenant, case_id)
    if case.status != CaseState.SUCCEEDED:
        raise ProblemError(409, f"Case is {case.status}; waveforms exist once it has succeeded.")
    waves = svc.waveforms(
        session,
        case.id,
        quantity=quantity,
        location=location,
        condition=condition,
        rheology=rheology,
        fidelity=fidelity,
    )
    want_csv = format == "csv" or (
        format is None and "text/csv" in request.headers.get("accept", "")
    )
    if want_csv:
        return Response(waveforms_csv(waves), media_type="text/csv")
    return JSONResponse(WaveformList(case_id=case.id, waveforms=waves).model_dump(mode="json"))


@router.post(
    "/{case_id}/cancel",
    response_model=CaseStatus,
    summary="Cancel a queued or running case",
    responses=problem_responses(401, 404, 409, 422),
)
def cancel_case(
    case_id: CaseId, session: SessionDep, enqueuer: EnqueuerDep, tenant: TenantDep
) -> CaseStatus:
    case = _case_or_404(session, tenant, case_id)
    if not svc.cancel_case(session, enqueuer, case):
        raise ProblemError(409, f"Case is already {case.status}; it cannot be cancelled.")
    return svc.status_of(case)
