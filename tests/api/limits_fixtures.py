"""Fixtures shared by the limits, headers and input-hardening tests: the same app on
SQLite and, marked integration, on PostgreSQL (a schema of the session's own,
``tests/integration/conftest.py`` ``pg_url``)."""

from __future__ import annotations

import uuid
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient

from app.db import session_scope
from app.keys import create_key
from app.main import create_app
from app.migrate import upgrade
from app.settings import Settings
from tests.api.conftest import RecordingEnqueuer
from tests.integration.conftest import pg_base_url, pg_url  # noqa: F401 (fixtures)

_MIGRATED: set[str] = set()


@pytest.fixture(
    params=["sqlite", pytest.param("postgresql", marks=pytest.mark.integration)],
)
def db_url(request, settings) -> str:
    """The database URL of the run: the API tests' SQLite file, or PostgreSQL."""
    if request.param == "sqlite":
        return settings.database_url
    url = request.getfixturevalue("pg_url")
    if url not in _MIGRATED:
        upgrade(url)
        _MIGRATED.add(url)
    return url


def make_settings(db_url: str, **changes) -> Settings:
    return Settings(
        database_url=db_url, broker_url="memory://", result_backend="cache+memory://", **changes
    )


def make_client(settings: Settings) -> TestClient:
    return TestClient(create_app(settings, RecordingEnqueuer()), raise_server_exceptions=False)


def new_key(db_url: str) -> str:
    with session_scope(db_url) as s:
        return create_key(s, f"limits-{uuid.uuid4().hex[:8]}").token


@pytest.fixture
def db_client(db_url) -> Iterator[TestClient]:
    with make_client(make_settings(db_url)) as c:
        yield c
