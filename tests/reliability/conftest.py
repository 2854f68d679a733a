"""Fixtures of the reliability tests: a fresh PostgreSQL schema per test (the shared
database's other data is never touched), from COROFLOW_TEST_DATABASE_URL (skipped loudly
without it, a failure under CI=true)."""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from urllib.parse import quote

import pytest
from sqlalchemy import create_engine, text

from tests.integration.conftest import pg_base_url  # noqa: F401


@pytest.fixture
def pg_schema_url(pg_base_url) -> Iterator[str]:  # noqa: F811
    schema = f"cf_rel_{uuid.uuid4().hex[:10]}"
    admin = create_engine(pg_base_url)
    with admin.begin() as conn:
        conn.execute(text(f'CREATE SCHEMA "{schema}"'))
    sep = "&" if "?" in pg_base_url else "?"
    yield f"{pg_base_url}{sep}options={quote(f'-csearch_path={schema}')}"
    with admin.begin() as conn:
        conn.execute(text(f'DROP SCHEMA "{schema}" CASCADE'))
    admin.dispose()
