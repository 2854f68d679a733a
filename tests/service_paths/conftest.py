"""Fixtures of the service-path tests: PostgreSQL from the environment, the same fixture
as tests/integration (skipped loudly without it; a failure under CI=true, see
tests/conftest.py)."""

from tests.integration.conftest import pg_base_url  # noqa: F401
