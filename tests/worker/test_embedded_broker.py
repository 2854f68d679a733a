"""The whole canvas over the embedded transport: kombu's SQLAlchemy transport and the
SQLite result backend (the defaults of ``coroflow serve``), a real Celery worker
(in-process thread) and the real chord, with stand-in solver stages."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
from celery.contrib.testing.worker import start_worker

from app.cases import create_case
from app.db import session_scope
from app.dispatcher import dispatch_pending
from app.keys import create_key
from app.migrate import upgrade
from app.models import Case
from app.queue import CeleryEnqueuer
from app.settings import Settings
from solver.spec import EXAMPLE_CASE, CaseSpec
from tests.worker.test_tasks import Solver
from worker import tasks
from worker.celery_app import celery


@contextmanager
def embedded_celery(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, queue: str, solver: Solver
) -> Iterator[Settings]:
    """The worker's Celery app pointed at an embedded transport in ``tmp_path`` (kombu's
    SQLAlchemy transport and the SQLite result backend, a migrated SQLite database), with
    ``solver``'s stand-in stages installed; the app's configuration is restored after."""
    s = Settings(
        database_url=f"sqlite:///{tmp_path}/db.sqlite",
        broker_url=f"sqla+sqlite:///{tmp_path}/broker.sqlite",
        result_backend=f"db+sqlite:///{tmp_path}/results.sqlite",
        queue=queue,
    )
    upgrade(s.database_url)
    monkeypatch.setattr(tasks, "settings", s)
    old = {k: celery.conf[k] for k in ("broker_url", "result_backend", "task_default_queue")}
    celery.conf.update(
        broker_url=s.broker_url, result_backend=s.result_backend, task_default_queue=s.queue
    )
    celery.__dict__.pop("backend", None)  # rebuilt from the new URL
    celery._after_fork()  # drop a producer pool another test bound to its own broker
    solver.install(monkeypatch)
    try:
        yield s
    finally:
        celery.conf.update(old)
        celery.__dict__.pop("backend", None)
        celery._after_fork()


@pytest.fixture
def embedded(tmp_path, monkeypatch):
    sv = Solver()
    with embedded_celery(tmp_path, monkeypatch, "embedded-test", sv) as s:
        yield s, sv


@pytest.mark.timeout(180)
def test_chain_chord_runs_over_the_embedded_transport(embedded):
    settings, sv = embedded
    spec = CaseSpec.model_validate(
        {**EXAMPLE_CASE, "rheology": [{"model": "newtonian"}, {"model": "casson"}]}
    )
    with start_worker(
        celery,
        pool="solo",
        perform_ping_check=False,
        shutdown_timeout=30,
        queues=[settings.queue, settings.control_queue],  # finalize goes to the control queue
        loglevel="WARNING",
    ):
        with session_scope(settings.database_url) as s:
            tenant_id = (
                create_key(s, "embedded").token
                and s.query(Case)
                .session.execute(__import__("sqlalchemy").text("SELECT id FROM tenants"))
                .scalar_one()
            )
        enqueuer = CeleryEnqueuer(settings, celery)
        with session_scope(settings.database_url) as s:
            case_id = create_case(s, tenant_id, spec, None).case.id
        with session_scope(settings.database_url) as s:  # what the API's dispatcher does
            assert dispatch_pending(s, enqueuer) == (1, 0)
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            with session_scope(settings.database_url) as s:
                status = s.get(Case, case_id).status
            if status in ("succeeded", "failed"):
                break
            time.sleep(0.5)
    assert status == "succeeded"
    assert sv.calls == {
        "oned": 1,
        **{f"{step}:{r}": 1 for step in ("lesion", "coupling") for r in ("newtonian", "casson")},
        "newtonian": 1,
        "casson": 1,
        "assemble": 1,
    }
