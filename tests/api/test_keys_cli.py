"""``coroflow keys create | list | revoke`` against a migrated database; keys are hashed."""

from __future__ import annotations

import pytest
from click.testing import CliRunner
from sqlalchemy import select

from app.db import session_scope
from app.models import ApiKey
from app.settings import get_settings
from cli.main import main


@pytest.fixture
def cli_db(settings, monkeypatch):
    monkeypatch.setenv("COROFLOW_DATABASE_URL", settings.database_url)
    get_settings.cache_clear()
    yield settings.database_url
    get_settings.cache_clear()


def test_create_list_revoke(cli_db, client):
    runner = CliRunner()
    made = runner.invoke(main, ["keys", "create", "--tenant", "St Elsewhere"])
    assert made.exit_code == 0, made.output
    token = made.stdout.strip().splitlines()[-1]
    key_id = token.split("_")[1]
    with session_scope(cli_db) as s:
        row = s.scalar(select(ApiKey).where(ApiKey.id == key_id))
        assert row is not None and token.split("_", 2)[2] not in row.secret_hash
    assert client.get("/v1/cases", headers={"X-API-Key": token}).status_code == 200

    listed = runner.invoke(main, ["keys", "list"])
    line = next(ln for ln in listed.stdout.splitlines() if ln.startswith(key_id))
    assert "St Elsewhere" in line and line.endswith("active")
    assert token.split("_", 2)[2] not in listed.stdout

    revoked = runner.invoke(main, ["keys", "revoke", key_id])
    assert revoked.exit_code == 0
    assert client.get("/v1/cases", headers={"X-API-Key": token}).status_code == 401
    again = runner.invoke(main, ["keys", "revoke", key_id])
    assert again.exit_code != 0 and "no active key" in again.output


def test_keys_of_one_tenant_share_its_cases(cli_db, client):
    runner = CliRunner()
    a = runner.invoke(main, ["keys", "create", "--tenant", "shared-h"]).stdout.split()[-1]
    b = runner.invoke(main, ["keys", "create", "--tenant", "shared-h"]).stdout.split()[-1]
    from tests.api.helpers import example_case

    case_id = client.post("/v1/cases", json=example_case(), headers={"X-API-Key": a}).json()["id"]
    assert client.get(f"/v1/cases/{case_id}", headers={"X-API-Key": b}).status_code == 200
