"""API contract fixtures: the real ASGI app on a migrated SQLite file, with a
recording enqueuer instead of a broker (the POST path only validates, stores and
enqueues; the real broker and worker are exercised in tests/integration)."""

from __future__ import annotations

import time
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field

import pytest
from fastapi.testclient import TestClient

from app.db import session_scope
from app.keys import create_key
from app.main import create_app
from app.migrate import upgrade
from app.settings import Settings


@dataclass
class RecordingEnqueuer:
    """Stands in for the broker: records what would be sent; can be made to fail."""

    sent: list[tuple[str, dict]] = field(default_factory=list)
    revoked: list[list[str]] = field(default_factory=list)
    fail: bool = False
    down: bool = False

    def enqueue(self, case_id: str, plan: dict[str, str]) -> None:
        if self.fail:
            raise ConnectionError("broker unreachable (test)")
        self.sent.append((case_id, dict(plan)))

    def wait_sent(self, n: int, timeout_s: float = 10.0) -> list[tuple[str, dict]]:
        """The app's dispatcher sends in its own thread, right after the commit."""
        deadline = time.monotonic() + timeout_s
        while len(self.sent) < n:
            assert time.monotonic() < deadline, f"{len(self.sent)} of {n} sent in {timeout_s} s"
            time.sleep(0.01)
        return self.sent

    def revoke(self, task_ids: list[str]) -> None:
        self.revoked.append(list(task_ids))

    def ping(self) -> None:
        if self.down:
            raise ConnectionError("broker unreachable (test)")


@pytest.fixture(scope="session")
def settings(tmp_path_factory) -> Settings:
    root = tmp_path_factory.mktemp("api")
    s = Settings(
        database_url=f"sqlite:///{root}/api.sqlite",
        broker_url="memory://",
        result_backend="cache+memory://",
        dispatch_interval_s=3600,  # the dispatcher sends on a commit's wake-up only
    )
    upgrade(s.database_url)
    return s


@pytest.fixture
def enqueuer() -> RecordingEnqueuer:
    return RecordingEnqueuer()


@pytest.fixture
def app(settings, enqueuer):
    return create_app(settings, enqueuer)


@pytest.fixture
def client(app) -> Iterator[TestClient]:
    with TestClient(app, raise_server_exceptions=False) as c:
        yield c


def issue_key(settings: Settings, tenant: str) -> str:
    with session_scope(settings.database_url) as s:
        return create_key(s, tenant).token


@pytest.fixture
def tenant_key(settings) -> str:
    """An API key of a fresh tenant (tests share the database, not tenants)."""
    return issue_key(settings, f"hospital-{uuid.uuid4().hex[:8]}")


@pytest.fixture
def other_key(settings) -> str:
    return issue_key(settings, f"other-{uuid.uuid4().hex[:8]}")


@pytest.fixture
def auth(tenant_key) -> dict[str, str]:
    return {"X-API-Key": tenant_key}
