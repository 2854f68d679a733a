"""Leases: a case whose worker dies mid-stage is resumed from its last stored stage
(or failed after ``max_attempts`` losses), on the embedded transport (kombu's SQLite
transport never redelivers an unacknowledged message) and on Redis.

The SIGKILL tests run ``coroflow serve`` with the real solver on a coarse 1D case and a
4 s lease; they kill the whole worker (its process group: main process and pool) while
the 1D stage runs, and check that the case then finishes once, with one set of results,
within the lease plus one stage's time plus a margin (MARGIN_S: the supervisor's
restart, the worker's start-up and the reaper's period on a loaded 2-core machine).
The reaper's rules themselves are checked first, directly on a SQLite database.
"""

from __future__ import annotations

import os
import signal
import time
import uuid
from datetime import timedelta

import httpx
import pytest
from sqlalchemy import select, update

from app.db import session_scope
from app.migrate import upgrade
from app.models import Case, CaseStage, Tenant, utcnow
from app.queue import plan_task_ids
from app.settings import Settings
from tests.reliability.faults import (
    RedisServer,
    case_row,
    result_counts,
    wait_until,
    worker_group,
)
from tests.service_paths.procs import serve, worker_ready
from worker.reaper import lost_reason, reap

pytestmark = pytest.mark.timeout(240)

LEASE_S = 4.0
MARGIN_S = 25.0
FAST_1D = {
    "lesion": {"vessel": "lad_proximal", "severity_percent": 50.0, "length_mm": 10.0},
    "fidelity": "1d",
    "numerics": {"oned_points_per_segment": 10, "oned_periodic_tolerance_mmhg": 5.0},
}
LEASED = {
    "lease_s": str(LEASE_S),
    "reaper_interval_s": "1",
    "worker_heartbeat_s": "1",
    "supervisor_restart_delay_s": "0.5",
    "dispatch_interval_s": "1",
}


# --- the reaper's rules -------------------------------------------------------------


class Recorder:
    def __init__(self) -> None:
        self.sent: list[tuple[str, dict]] = []

    def enqueue(self, case_id: str, plan: dict[str, str]) -> None:
        self.sent.append((case_id, dict(plan)))

    def revoke(self, task_ids: list[str]) -> None: ...

    def ping(self) -> None: ...


@pytest.fixture
def sqlite_settings(tmp_path) -> Settings:
    s = Settings(
        database_url=f"sqlite:///{tmp_path}/r.sqlite",
        broker_url="memory://",  # a transport the reaper cannot read: lease rule only
        lease_s=LEASE_S,
        max_attempts=3,
    )
    upgrade(s.database_url)
    return s


def running_case(settings: Settings, *, expired: bool, attempts: int = 0) -> tuple[str, dict]:
    plan = plan_task_ids("1d+2d", ["newtonian"])
    with session_scope(settings.database_url) as s:
        tenant = Tenant(name=f"t-{uuid.uuid4().hex[:8]}")
        s.add(tenant)
        s.flush()
        lease = utcnow() + timedelta(seconds=-1 if expired else 60)
        case = Case(
            tenant_id=tenant.id,
            inputs={**FAST_1D, "fidelity": "1d+2d", "rheology": [{"model": "newtonian"}]},
            request_hash="0" * 64,
            solver_version="t",
            task_ids=plan,
            status="running",
            stage="axisym:newtonian",
            lease_expires_at=lease,
            attempts=attempts,
        )
        s.add(case)
        s.flush()
        s.add(CaseStage(case_id=case.id, name="oned", progress=100.0, output={"x": 1}))
        return case.id, plan


def test_an_expired_lease_resumes_the_case_with_a_fresh_plan(sqlite_settings):
    live, _ = running_case(sqlite_settings, expired=False)
    lost, old_plan = running_case(sqlite_settings, expired=True)
    rec = Recorder()
    report = reap(sqlite_settings, rec)
    assert report.resumed == [lost] and not report.failed
    assert [cid for cid, _ in rec.sent] == [lost]
    new_plan = rec.sent[0][1]
    assert set(new_plan) == set(old_plan)
    assert set(new_plan.values()).isdisjoint(old_plan.values())  # old messages superseded
    row = case_row(sqlite_settings.database_url, lost)
    assert (row["status"], row["attempts"], row["lease_expires_at"]) == ("queued", 1, None)
    assert row["enqueued_at"] is not None
    assert case_row(sqlite_settings.database_url, live)["status"] == "running"
    with session_scope(sqlite_settings.database_url) as s:  # the stored stage is kept
        assert s.scalar(select(CaseStage.output).where(CaseStage.case_id == lost)) == {"x": 1}


def test_with_the_broker_down_one_send_is_tried_and_the_cases_stay_queued(sqlite_settings):
    lost = sorted(running_case(sqlite_settings, expired=True)[0] for _ in range(3))

    class Down(Recorder):
        def enqueue(self, case_id: str, plan: dict[str, str]) -> None:
            self.sent.append((case_id, dict(plan)))
            raise ConnectionError("broker unreachable (test)")

    down = Down()
    report = reap(sqlite_settings, down)
    assert sorted(report.resumed) == sorted(report.unsent) == lost
    assert len(down.sent) == 1  # a pass stays short: one bounded send, not one per case
    for case_id in lost:
        row = case_row(sqlite_settings.database_url, case_id)
        assert row["status"] == "queued" and row["enqueued_at"] is None  # the dispatcher's


def test_the_last_allowed_loss_fails_the_case_naming_the_stage(sqlite_settings):
    case_id, _ = running_case(sqlite_settings, expired=True, attempts=2)
    rec = Recorder()
    assert reap(sqlite_settings, rec).failed == [case_id]
    row = case_row(sqlite_settings.database_url, case_id)
    assert row["status"] == "failed" and row["attempts"] == 3 and not rec.sent
    assert row["error"] == lost_reason(3, "axisym:newtonian")
    assert row["error"].startswith("worker lost 3 times during stage axisym:newtonian")


def test_a_case_whose_next_task_waits_in_the_queue_keeps_its_attempts(sqlite_settings, monkeypatch):
    from app import broker_inspect

    case_id, plan = running_case(sqlite_settings, expired=True)
    view = broker_inspect.BrokerView(waiting={plan["axisym:newtonian"]})
    monkeypatch.setattr(broker_inspect, "held_task_ids", lambda _s: view)
    assert reap(sqlite_settings, Recorder()).waiting == [case_id]
    row = case_row(sqlite_settings.database_url, case_id)
    assert row["status"] == "running" and row["attempts"] == 0


def test_a_queued_case_whose_message_the_broker_lost_is_sent_again(sqlite_settings, monkeypatch):
    from app import broker_inspect

    held, held_plan = running_case(sqlite_settings, expired=False)
    gone, _ = running_case(sqlite_settings, expired=False)
    with session_scope(sqlite_settings.database_url) as s:
        s.execute(
            update(Case)
            .where(Case.id.in_([held, gone]))
            .values(status="queued", enqueued_at=utcnow() - timedelta(minutes=1))
        )
    view = broker_inspect.BrokerView(reserved={held_plan["oned"]})
    monkeypatch.setattr(broker_inspect, "held_task_ids", lambda _s: view)
    rec = Recorder()
    assert reap(sqlite_settings, rec).resent == [gone]
    assert [cid for cid, _ in rec.sent] == [gone]


# --- SIGKILL of the worker mid-stage, for real ----------------------------------------


def kill_mid_stage_and_finish(svc, db_url: str) -> dict[str, float]:
    """Submit the coarse 1D case, SIGKILL the worker's process group while the 1D stage
    runs, wait for the case; the timings (s)."""
    worker_ready(svc)
    with svc.client() as c:
        r = c.post("/v1/cases", json=FAST_1D)
        assert r.status_code == 202, r.text
        case_id = r.json()["id"]

    def mid_stage() -> bool:
        row = case_row(db_url, case_id)
        assert row["status"] in ("queued", "running"), (row, svc.tail())
        return row["status"] == "running" and row["stage"] == "oned" and row["progress"] > 0

    wait_until(mid_stage, 90, "the 1D stage never reported progress", svc.tail)
    group = worker_group(svc)
    os.killpg(group, signal.SIGKILL)
    t_kill = time.monotonic()
    t_rerun = None
    deadline = t_kill + 150
    while True:
        row = case_row(db_url, case_id)
        if row["status"] == "queued" and t_rerun is None:
            t_requeued = time.monotonic()
        if row["status"] == "running" and t_rerun is None and "t_requeued" in locals():
            t_rerun = time.monotonic()
        if row["status"] in ("succeeded", "failed", "cancelled"):
            break
        assert time.monotonic() < deadline, f"{row}\n{svc.tail()}"
        time.sleep(0.1)
    t_done = time.monotonic()
    assert row["status"] == "succeeded", f"{row}\n{svc.tail()}"
    assert row["attempts"] == 1 and row["error"] is None, row
    assert worker_group(svc) != group  # the supervisor started a new worker
    rows, keys, waves, wkeys = result_counts(db_url, case_id)
    assert rows == keys == 2, (rows, keys)  # rest and hyperaemia, Newtonian, 1d: once each
    assert waves == wkeys > 0, (waves, wkeys)  # one set of waveforms
    with httpx.Client(base_url=svc.url, headers={"X-API-Key": svc.key}, timeout=30) as c:
        res = c.get(f"/v1/cases/{case_id}/result")
        assert res.status_code == 200 and len(res.json()["indices"]) == 2
    stage_s = t_done - (t_rerun or t_kill)
    total = t_done - t_kill
    assert total <= LEASE_S + stage_s + MARGIN_S, (total, stage_s)
    timings = {"kill_to_done_s": total, "rerun_stage_s": stage_s}
    print(f"\nSIGKILL mid-stage -> succeeded: {timings}")
    return timings


def test_sigkill_of_the_embedded_worker_mid_stage(tmp_path):
    with serve(tmp_path, **LEASED) as svc:
        kill_mid_stage_and_finish(svc, svc.env["COROFLOW_DATABASE_URL"])


@pytest.mark.integration
def test_sigkill_of_the_worker_mid_stage_on_redis_and_postgresql(tmp_path, pg_schema_url):
    redis = RedisServer(tmp_path).start()
    try:
        with serve(
            tmp_path,
            database_url=pg_schema_url,
            broker_url=f"{redis.url}/0",
            result_backend=f"{redis.url}/1",
            **LEASED,
        ) as svc:
            kill_mid_stage_and_finish(svc, pg_schema_url)
    finally:
        redis.stop()
