"""Limits (issue 10, items 4 and 8): the request-body cap before parsing and before
the key check, and the per-tenant submission rate and unfinished-case cap counted in
the database (so several API processes agree); on SQLite and PostgreSQL."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
from sqlalchemy import update

from app.db import session_scope
from app.migrate import upgrade
from app.models import Case
from tests.api.helpers import example_case
from tests.api.limits_fixtures import db_url, make_client, make_settings, new_key  # noqa: F401
from tests.integration.conftest import pg_base_url, pg_url  # noqa: F401

REPO = Path(__file__).resolve().parents[2]
CAP = 4096


def assert_problem(r, status: int) -> dict:
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    body = r.json()
    assert body["status"] == status
    return body


# --- body cap -------------------------------------------------------------------------


@pytest.fixture
def capped(db_url):  # noqa: F811
    with make_client(make_settings(db_url, max_body_bytes=CAP)) as c:
        yield c


def test_a_body_over_the_cap_is_413_before_the_key_is_checked(capped):
    big = b'{"lesion": "' + b"x" * (CAP + 10) + b'"}'
    r = capped.post("/v1/cases", content=big, headers={"Content-Type": "application/json"})
    body = assert_problem(r, 413)  # not 401: nothing ran before the cap
    assert str(CAP) in body["detail"] and body["instance"] == "/v1/cases"


def test_a_chunked_body_over_the_cap_is_413(capped):
    def chunks():
        for _ in range(10):
            yield b"x" * 1000

    r = capped.post("/v1/cases", content=chunks(), headers={"Content-Type": "application/json"})
    assert "content-length" not in {k.lower() for k in r.request.headers}
    assert_problem(r, 413)


def test_a_body_under_the_cap_is_served(capped, db_url):  # noqa: F811
    key = new_key(db_url)
    r = capped.post("/v1/cases", json=example_case(fidelity="1d"), headers={"X-API-Key": key})
    assert r.status_code == 202, r.text
    malformed = {"X-API-Key": key, "Content-Type": "application/json"}
    r = capped.post("/v1/cases", content=b"{", headers=malformed)
    assert_problem(r, 400)  # parsed as before: malformed JSON


def test_an_invalid_content_length_is_400(capped):
    r = capped.post("/v1/cases", content=b"{}", headers={"Content-Length": "-1"})
    assert_problem(r, 400)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS")


def test_a_40_mb_unauthenticated_body_costs_no_memory_in_a_real_server(tmp_path):
    """uvicorn + the app on SQLite, default cap (1 MiB): a 40 MB POST, with and without
    Content-Length, is a 413 and the server's RSS grows by less than 10 MB (before the
    cap: +1.1 GB, issue 10 item 4)."""
    db = f"sqlite:///{tmp_path}/rss.sqlite"
    upgrade(db)
    port = _free_port()
    env = {
        **os.environ,
        "COROFLOW_DATABASE_URL": db,
        "COROFLOW_BROKER_URL": "memory://",
        "COROFLOW_RESULT_BACKEND": "cache+memory://",
    }
    cmd = [sys.executable, "-m", "uvicorn", "--factory", "app.main:create_app"]
    proc = subprocess.Popen(
        [*cmd, "--port", str(port), "--log-level", "warning"],
        cwd=REPO,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.2)
        before = _rss_mb(proc.pid)
        payload = b"[" + b"1," * (20 * 1024 * 1024) + b"1]"  # 40 MB of valid JSON
        t0 = time.monotonic()
        r1 = httpx.post(f"{base}/v1/cases", content=payload, timeout=30)

        def stream():
            for i in range(0, len(payload), 1 << 20):
                yield payload[i : i + (1 << 20)]

        try:
            r2 = httpx.post(f"{base}/v1/cases", content=stream(), timeout=30)
            status2 = r2.status_code
        except httpx.HTTPError:  # the server may close while we still send: no 500 either way
            status2 = 413
        elapsed = time.monotonic() - t0
        after = _rss_mb(proc.pid)
        print(f"RSS before {before:.1f} MB, after {after:.1f} MB; two 40 MB posts {elapsed:.2f} s")
        assert r1.status_code == 413 and status2 == 413
        assert after - before < 10.0, (before, after)
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()


# --- per-tenant limits ----------------------------------------------------------------


def submit(client, key, idem: str | None = None):
    headers = {"X-API-Key": key}
    if idem:
        headers["Idempotency-Key"] = idem
    return client.post("/v1/cases", json=example_case(fidelity="1d"), headers=headers)


def test_submission_rate_limit_is_429_with_retry_after(db_url):  # noqa: F811
    key = new_key(db_url)
    with make_client(make_settings(db_url, submission_rate_limit=3)) as c:
        assert [submit(c, key, f"k{i}").status_code for i in range(3)] == [202] * 3
        r = submit(c, key)
        body = assert_problem(r, 429)
        assert 1 <= int(r.headers["retry-after"]) <= 60
        assert body["errors"][0]["field"] == "submission_rate"
        assert "3 cases in the last 60 s" in body["detail"]
        # a replay of an existing case is never limited
        again = submit(c, key, "k1")
        assert again.status_code == 202 and again.headers["idempotent-replayed"] == "true"
        # another tenant is not affected
        assert submit(c, new_key(db_url)).status_code == 202


def test_rate_is_counted_in_the_database_so_two_api_processes_agree(db_url):  # noqa: F811
    key = new_key(db_url)
    s = make_settings(db_url, submission_rate_limit=3)
    with make_client(s) as a, make_client(s) as b:
        assert [submit(x, key).status_code for x in (a, b, a)] == [202] * 3
        assert submit(b, key).status_code == 429
        assert submit(a, key).status_code == 429


def test_rate_window_slides(db_url):  # noqa: F811
    key = new_key(db_url)
    with make_client(make_settings(db_url, submission_rate_limit=2)) as c:
        ids = [submit(c, key).json()["id"] for _ in range(2)]
        assert submit(c, key).status_code == 429
        from datetime import UTC, datetime, timedelta

        old = datetime.now(UTC) - timedelta(seconds=120)
        if db_url.startswith("sqlite"):
            old = old.replace(tzinfo=None)
        with session_scope(db_url) as sess:
            sess.execute(update(Case).where(Case.id == ids[0]).values(created_at=old))
        assert submit(c, key).status_code == 202


def test_cap_on_unfinished_cases_is_429_until_one_finishes(db_url):  # noqa: F811
    key = new_key(db_url)
    with make_client(make_settings(db_url, max_unfinished_cases=2)) as c:
        first = submit(c, key, "a").json()["id"]
        second = submit(c, key).json()["id"]
        with session_scope(db_url) as sess:  # one queued, one running: both unfinished
            sess.execute(update(Case).where(Case.id == second).values(status="running"))
        r = submit(c, key)
        body = assert_problem(r, 429)
        assert int(r.headers["retry-after"]) >= 1
        assert body["errors"][0]["field"] == "unfinished_cases"
        assert "2 unfinished" in body["detail"]
        assert submit(c, key, "a").status_code == 202  # replay: not limited
        cancel = c.post(f"/v1/cases/{first}/cancel", headers={"X-API-Key": key})
        assert cancel.status_code == 200
        assert submit(c, key).status_code == 202


def test_limits_off_with_zero(db_url):  # noqa: F811
    key = new_key(db_url)
    s = make_settings(db_url, submission_rate_limit=0, max_unfinished_cases=0)
    with make_client(s) as c:
        assert {submit(c, key).status_code for _ in range(5)} == {202}
