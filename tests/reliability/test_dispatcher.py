"""The dispatcher (app/dispatcher.py): a commit wakes it and it sends at once; a failed
send leaves the case for the next scan; on PostgreSQL two dispatchers racing over the
same queued cases send each exactly once (FOR UPDATE SKIP LOCKED)."""

from __future__ import annotations

import threading
import time
import uuid

import pytest
from sqlalchemy import select

from app.cases import create_case
from app.db import session_factory, session_scope
from app.dispatcher import Dispatcher, dispatch_pending
from app.migrate import upgrade
from app.models import Case, Tenant
from solver.spec import EXAMPLE_CASE, CaseSpec

SPEC = CaseSpec.model_validate({**EXAMPLE_CASE, "fidelity": "1d"})


class Recorder:
    def __init__(self, delay_s: float = 0.0) -> None:
        self.sent: list[str] = []
        self.fail = False
        self.delay_s = delay_s
        self._lock = threading.Lock()

    def enqueue(self, case_id: str, plan: dict[str, str]) -> None:
        if self.fail:
            raise ConnectionError("broker unreachable (test)")
        time.sleep(self.delay_s)
        with self._lock:
            self.sent.append(case_id)

    def revoke(self, task_ids: list[str]) -> None: ...

    def ping(self) -> None: ...


def tenant(url: str) -> str:
    with session_scope(url) as s:
        t = Tenant(name=f"d-{uuid.uuid4().hex[:8]}")
        s.add(t)
        s.flush()
        return t.id


def test_a_commit_wakes_the_dispatcher_and_a_failed_send_waits_for_the_next_scan(tmp_path):
    url = f"sqlite:///{tmp_path}/d.sqlite"
    upgrade(url)
    tid = tenant(url)
    rec = Recorder()
    d = Dispatcher(session_factory(url), rec, interval_s=3600)  # only wake-ups scan
    d.start()
    try:
        with session_scope(url) as s:
            first = create_case(s, tid, SPEC, None).case.id
        deadline = time.monotonic() + 5
        while first not in rec.sent:
            assert time.monotonic() < deadline, "the commit did not wake the dispatcher"
            time.sleep(0.01)
        rec.fail = True
        with session_scope(url) as s:
            second = create_case(s, tid, SPEC, None).case.id
        time.sleep(0.5)
        with session_scope(url) as s:
            assert s.get(Case, second).enqueued_at is None  # kept for the next scan
        rec.fail = False
        d.wake()  # the next scan
        deadline = time.monotonic() + 5
        while second not in rec.sent:
            assert time.monotonic() < deadline, "the next scan did not send it"
            time.sleep(0.01)
        with session_scope(url) as s:
            assert s.get(Case, second).enqueued_at is not None
    finally:
        d.stop()
    assert rec.sent == [first, second]


@pytest.mark.integration
def test_two_dispatchers_on_postgresql_send_each_case_once(pg_schema_url):
    upgrade(pg_schema_url)
    tid = tenant(pg_schema_url)
    rec = Recorder(delay_s=0.01)  # a send takes a while: the two overlap
    for _ in range(30):
        with session_scope(pg_schema_url) as s:
            create_case(s, tid, SPEC, None)

    def run() -> None:
        with session_factory(pg_schema_url)() as s:
            while dispatch_pending(s, rec, limit=5)[0]:
                pass

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    with session_scope(pg_schema_url) as s:
        ids = set(s.scalars(select(Case.id).where(Case.tenant_id == tid)))
        assert s.scalar(select(Case.id).where(Case.enqueued_at.is_(None))) is None
    assert sorted(rec.sent) == sorted(ids) and len(rec.sent) == 30  # each exactly once
