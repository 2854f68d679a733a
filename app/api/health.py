"""``/healthz`` (process up) and ``/readyz`` (database, broker and a worker reachable).

Every check is bounded: the database by its connect timeout (:mod:`app.db`), the broker
by ``broker_timeout_s`` (:func:`app.broker_inspect.ping`), the workers by one query of
the ``workers`` table (a row renewed every ``worker_heartbeat_s`` by each worker,
:mod:`worker.registry`; older than ``worker_stale_s`` is dead).
"""

from __future__ import annotations

from datetime import timedelta

from fastapi import APIRouter
from sqlalchemy import func, select, text
from sqlalchemy.orm import Session

from app.db import db_time
from app.deps import EnqueuerDep, SessionDep, SettingsDep
from app.models import WorkerRow, utcnow
from app.problems import ProblemError, problem_responses
from app.schemas import Health

router = APIRouter(tags=["health"])


@router.get("/healthz", response_model=Health, summary="Process is up")
def healthz() -> Health:
    return Health(status="ok")


def live_workers(session: Session, stale_s: float) -> int:
    """Worker processes whose row was renewed in the last ``stale_s`` seconds."""
    since = db_time(session, utcnow() - timedelta(seconds=stale_s))
    return session.scalar(select(func.count()).where(WorkerRow.last_seen_at > since)) or 0


@router.get(
    "/readyz",
    response_model=Health,
    summary="Database, broker and a worker reachable",
    responses=problem_responses(503),
)
def readyz(session: SessionDep, enqueuer: EnqueuerDep, settings: SettingsDep) -> Health:
    checks: dict[str, str] = {}
    try:
        session.execute(text("SELECT 1"))
        checks["database"] = "ok"
    except Exception as exc:
        checks["database"] = f"unreachable: {type(exc).__name__}"
    try:
        enqueuer.ping()
        checks["broker"] = "ok"
    except Exception as exc:
        checks["broker"] = f"unreachable: {type(exc).__name__}"
    if settings.readyz_requires_worker and checks["database"] == "ok":
        try:
            n = live_workers(session, settings.worker_stale_s)
            checks["worker"] = "ok" if n else f"none seen in the last {settings.worker_stale_s:g} s"
        except Exception as exc:
            checks["worker"] = f"unknown: {type(exc).__name__}"
    bad = {k: v for k, v in checks.items() if v != "ok"}
    if bad:
        raise ProblemError(
            503,
            "Not ready: " + ", ".join(f"{k} {v}" for k, v in bad.items()),
            headers={"Retry-After": "5"},
        )
    return Health(status="ok", checks=checks)
