"""Fixtures of the service-path tests: the real-service fixtures of tests/integration
(PostgreSQL and Redis from the environment, skipped loudly without it; a failure
under CI=true, see tests/conftest.py)."""

from tests.integration.conftest import pg_base_url, redis_url  # noqa: F401
