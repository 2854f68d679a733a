"""FastAPI dependencies: settings, database session, enqueuer, authenticated tenant."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated

from fastapi import Depends, Request, Security
from fastapi.security import APIKeyHeader
from sqlalchemy.orm import Session

from app.keys import tenant_for_token
from app.logging_setup import bind_log_context
from app.models import Tenant
from app.problems import ProblemError
from app.queue import Enqueuer
from app.settings import Settings

API_KEY_HEADER = "X-API-Key"
api_key_scheme = APIKeyHeader(
    name=API_KEY_HEADER,
    auto_error=False,
    description="Tenant API key (`coroflow keys create --tenant NAME`).",
)


def get_settings_dep(request: Request) -> Settings:
    return request.app.state.settings


def get_session(request: Request) -> Iterator[Session]:
    session = request.app.state.sessionmaker()
    try:
        yield session
    finally:
        session.close()


def get_enqueuer(request: Request) -> Enqueuer:
    return request.app.state.enqueuer


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]
SessionDep = Annotated[Session, Depends(get_session)]
EnqueuerDep = Annotated[Enqueuer, Depends(get_enqueuer)]


def get_tenant(
    session: SessionDep, api_key: Annotated[str | None, Security(api_key_scheme)]
) -> Tenant:
    if not api_key:
        raise ProblemError(
            401,
            f"Missing API key: send it in the {API_KEY_HEADER} header.",
            headers={"WWW-Authenticate": API_KEY_HEADER},
        )
    tenant = tenant_for_token(session, api_key)
    if tenant is None:
        raise ProblemError(
            401, "Unknown or revoked API key.", headers={"WWW-Authenticate": API_KEY_HEADER}
        )
    bind_log_context(tenant_id=tenant.id)
    return tenant


TenantDep = Annotated[Tenant, Depends(get_tenant)]
