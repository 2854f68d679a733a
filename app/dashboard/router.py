"""Dashboard pages: login with an API key (HttpOnly, SameSite=Strict cookie), the
tenant's cases, one case's indices and waveform plots. Read-only; not in OpenAPI."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated
from urllib.parse import parse_qs

from fastapi import APIRouter, Cookie, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from fastapi.templating import Jinja2Templates
from markupsafe import Markup

from app import cases as svc
from app.dashboard.svg import line_plot
from app.deps import SessionDep
from app.keys import tenant_for_token
from app.validation import Offset, StatusText
from solver.results import index_cells, index_columns
from solver.vocabulary import CaseState, WaveformQuantity

COOKIE = "coroflow_key"
templates = Jinja2Templates(directory=str(Path(__file__).parent / "templates"))
router = APIRouter(prefix="/dashboard", include_in_schema=False)


def _to_login() -> RedirectResponse:
    return RedirectResponse("/dashboard/login", status_code=303)


@router.get("/login", response_class=HTMLResponse)
def login_form(request: Request) -> Response:
    return templates.TemplateResponse(request, "login.html", {"error": None})


@router.post("/login", response_class=HTMLResponse)
async def login(request: Request, session: SessionDep) -> Response:
    form = parse_qs((await request.body()).decode("utf-8", "replace"))
    token = (form.get("api_key") or [""])[0].strip()
    if not token or tenant_for_token(session, token) is None:
        return templates.TemplateResponse(
            request, "login.html", {"error": "Unknown or revoked API key."}, status_code=401
        )
    response = RedirectResponse("/dashboard", status_code=303)
    response.set_cookie(
        COOKIE,
        token,
        httponly=True,
        samesite="strict",
        secure=request.app.state.settings.secure_cookies,
        path="/dashboard",
        max_age=8 * 3600,
    )
    return response


@router.post("/logout")
def logout() -> Response:
    response = _to_login()
    response.delete_cookie(COOKIE, path="/dashboard")
    return response


@router.get("", response_class=HTMLResponse)
def case_list(
    request: Request,
    session: SessionDep,
    key: Annotated[str | None, Cookie(alias=COOKIE)] = None,
    status: StatusText = None,
    offset: Offset = 0,
) -> Response:
    tenant = tenant_for_token(session, key) if key else None
    if tenant is None:
        return _to_login()
    status = status if status in set(CaseState) else None
    rows, total = svc.list_cases(
        session,
        tenant.id,
        status=status,
        created_after=None,
        created_before=None,
        limit=50,
        offset=offset,
    )
    return templates.TemplateResponse(
        request,
        "cases.html",
        {
            "tenant": tenant.name,
            "cases": [svc.status_of(c) for c in rows],
            "total": total,
            "status": status,
            "statuses": [s.value for s in CaseState],
            "offset": offset,
            "next_offset": offset + 50 if offset + 50 < total else None,
        },
    )


@router.get("/cases/{case_id}", response_class=HTMLResponse)
def case_page(
    request: Request,
    case_id: str,
    session: SessionDep,
    key: Annotated[str | None, Cookie(alias=COOKIE)] = None,
) -> Response:
    tenant = tenant_for_token(session, key) if key else None
    if tenant is None:
        return _to_login()
    case = svc.get_case(session, tenant.id, case_id)
    if case is None:
        return templates.TemplateResponse(
            request, "missing.html", {"case_id": case_id}, status_code=404
        )
    indices, plots = [], []
    if case.status == CaseState.SUCCEEDED:
        indices = svc.result_indices(session, case.id)
        waves = svc.waveforms(session, case.id, quantity=WaveformQuantity.PRESSURE)
        groups: dict[tuple[str, str, str], list] = {}
        for w in waves:
            groups.setdefault((w.condition, w.fidelity, w.rheology), []).append((w.location, w))
        for (condition, fidelity, rheology), series in sorted(groups.items()):
            title = f"Pressure, {condition}, {fidelity}, {rheology}"
            plots.append(Markup(line_plot(series, title)))  # numbers + escaped labels only
    return templates.TemplateResponse(
        request,
        "case.html",
        {
            "tenant": tenant.name,
            "case": svc.status_of(case),
            "inputs": case.inputs,
            "columns": [column.label for _, column in index_columns()],
            "rows": [
                (r, list(zip([n for n, _ in index_columns()], index_cells(r), strict=True)))
                for r in indices
            ],
            "plots": plots,
        },
    )
