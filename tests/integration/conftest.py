"""Real services for integration tests: PostgreSQL (a fresh schema per session, dropped
afterwards) and Redis (a queue name of its own), named by environment variables.
Absent -> skipped loudly; under CI=true a skip is a failure (tests/conftest.py)."""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from urllib.parse import quote

import pytest
from sqlalchemy import create_engine, text

DB_ENV = "COROFLOW_TEST_DATABASE_URL"
REDIS_ENV = "COROFLOW_TEST_REDIS_URL"


def _require(env: str, what: str) -> str:
    url = os.environ.get(env)
    if not url:
        pytest.skip(f"{env} is not set: needs a real {what} (see README, 'Tests')")
    return url


@pytest.fixture(scope="session")
def pg_base_url() -> str:
    url = _require(DB_ENV, "PostgreSQL")
    if not url.startswith("postgresql"):
        pytest.fail(f"{DB_ENV} must be a postgresql+psycopg:// URL, got {url.split(':')[0]}")
    return url


@contextmanager
def private_schema(base_url: str, prefix: str = "cf_test") -> Iterator[str]:
    """A URL whose search_path is a fresh schema, dropped afterwards (nothing else in
    the database is touched)."""
    schema = f"{prefix}_{uuid.uuid4().hex[:10]}"
    admin = create_engine(base_url)
    with admin.begin() as conn:
        conn.execute(text(f'CREATE SCHEMA "{schema}"'))
    sep = "&" if "?" in base_url else "?"
    try:
        yield f"{base_url}{sep}options={quote(f'-csearch_path={schema}')}"
    finally:
        with admin.begin() as conn:
            conn.execute(text(f'DROP SCHEMA "{schema}" CASCADE'))
        admin.dispose()


@pytest.fixture(scope="session")
def pg_url(pg_base_url) -> Iterator[str]:
    """A URL whose search_path is a fresh schema (nothing else in the db is touched)."""
    with private_schema(pg_base_url) as url:
        yield url


@pytest.fixture(scope="session")
def redis_url() -> str:
    url = _require(REDIS_ENV, "Redis")
    import redis

    try:
        redis.Redis.from_url(url, socket_connect_timeout=3).ping()
    except redis.RedisError as exc:
        pytest.fail(f"{REDIS_ENV}={url} is set but Redis does not answer: {exc}")
    return url
