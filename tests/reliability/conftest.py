"""Fixtures of the reliability tests: a fresh PostgreSQL schema per test (the shared
database's other data is never touched), from COROFLOW_TEST_DATABASE_URL (skipped loudly
without it, a failure under CI=true)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.integration.conftest import pg_base_url, private_schema  # noqa: F401


@pytest.fixture
def pg_schema_url(pg_base_url) -> Iterator[str]:  # noqa: F811
    with private_schema(pg_base_url, "cf_rel") as url:
        yield url
