"""The reaper: nothing accepted stays stuck when a worker or the broker loses it.

Run by beat every ``reaper_interval_s`` (on the control queue), at worker start-up and
by ``coroflow requeue``:

- a ``running`` case whose lease expired (its worker died mid-stage, or the next task
  of its canvas was lost) is put back to ``queued`` with a FRESH task plan and sent
  again; its stored stage outputs make the finished stages answer "already done", and
  a late copy of an old message is skipped (its task id left the plan). Each such loss
  counts in ``attempts``; at ``max_attempts`` the case fails with a reason naming the
  stage. A case whose next task is still *waiting* in the broker's queue (behind other
  cases) is not lost: its lease is extended instead;
- a ``queued`` case sent more than ``lost_message_after_s`` ago whose message the broker
  no longer holds (Redis restarted empty, ...) is sent again with a fresh plan.

What the broker holds comes from :mod:`app.broker_inspect`; on a transport it cannot
read, only the lease rule applies (and the age rule of :func:`app.cases.requeue_stale`).
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field
from datetime import timedelta

from sqlalchemy import or_, select, update
from sqlalchemy.orm import Session

from app import broker_inspect
from app.cases import enqueue, fresh_plan
from app.db import db_time, rows_changed, session_scope
from app.models import Case, CaseStage, utcnow
from app.queue import Enqueuer
from app.settings import Settings
from solver.vocabulary import CaseState, Stage

log = logging.getLogger(__name__)


@dataclass
class Reaped:
    """What one pass did (case ids)."""

    resumed: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    waiting: list[str] = field(default_factory=list)
    resent: list[str] = field(default_factory=list)
    unsent: list[str] = field(default_factory=list)
    """Put back to ``queued`` but not sent (broker down): the dispatcher or sweep sends them."""

    def total(self) -> int:
        return len(self.resumed) + len(self.failed) + len(self.resent)


def lost_reason(attempts: int, stage: str) -> str:
    return (
        f"worker lost {attempts} times during stage {stage}: the process running the case "
        "died or stopped renewing its lease (killed, out of memory, host lost). Check the "
        "workers' logs and memory, or coarsen the case's numerics, then submit it again."
    )


def _pending_task_ids(session: Session, case: Case) -> list[str]:
    done = set(
        session.scalars(
            select(CaseStage.name).where(
                CaseStage.case_id == case.id, CaseStage.output.is_not(None)
            )
        )
    )
    return [tid for stage, tid in (case.task_ids or {}).items() if stage not in done]


def reap_expired(
    session: Session,
    enqueuer: Enqueuer,
    settings: Settings,
    view: broker_inspect.BrokerView | None,
    report: Reaped,
) -> None:
    now = db_time(session, utcnow())
    lease = timedelta(seconds=settings.lease_s)
    expired = session.scalars(
        select(Case).where(
            Case.status == CaseState.RUNNING,
            or_(
                Case.lease_expires_at < now,
                Case.lease_expires_at.is_(None) & (Case.updated_at < now - lease),
            ),
        )
    ).all()
    for case in expired:
        still_expired = (
            Case.lease_expires_at < now
            if case.lease_expires_at is not None
            else Case.lease_expires_at.is_(None)
        )
        guard = (Case.id == case.id, Case.status == CaseState.RUNNING, still_expired)
        if view is not None and any(t in view.waiting for t in _pending_task_ids(session, case)):
            # its next task waits in the queue for a free worker: nobody lost it
            session.execute(update(Case).where(*guard).values(lease_expires_at=utcnow() + lease))
            session.commit()
            report.waiting.append(case.id)
            continue
        attempts = (case.attempts or 0) + 1
        stage = case.stage
        if attempts >= settings.max_attempts:
            moved = session.execute(
                update(Case)
                .where(*guard)
                .values(
                    status=CaseState.FAILED,
                    error=lost_reason(attempts, stage),
                    attempts=attempts,
                    lease_owner=None,
                    lease_expires_at=None,
                    finished_at=utcnow(),
                    updated_at=utcnow(),
                )
            )
            session.commit()
            if rows_changed(moved):
                log.warning("case %s failed: %s", case.id, lost_reason(attempts, stage))
                report.failed.append(case.id)
            continue
        moved = session.execute(
            update(Case)
            .where(*guard)
            .values(
                status=CaseState.QUEUED,
                stage=Stage.QUEUED,
                task_ids=fresh_plan(case),
                enqueued_at=None,
                attempts=attempts,
                lease_owner=None,
                lease_expires_at=None,
                updated_at=utcnow(),
            )
        )
        session.commit()
        if rows_changed(moved):
            session.refresh(case)
            log.warning(
                "case %s: lease expired during stage %s (loss %d of %d); resuming it",
                case.id,
                stage,
                attempts,
                settings.max_attempts,
            )
            report.resumed.append(case.id)
            _send(session, enqueuer, case, report)


def resend_lost(
    session: Session,
    enqueuer: Enqueuer,
    settings: Settings,
    view: broker_inspect.BrokerView,
    report: Reaped,
) -> None:
    """Queued cases sent a while ago whose first message the broker does not hold."""
    before = db_time(session, utcnow()) - timedelta(seconds=settings.lost_message_after_s)
    sent = session.scalars(
        select(Case).where(Case.status == CaseState.QUEUED, Case.enqueued_at < before)
    ).all()
    for case in sent:
        first = (case.task_ids or {}).get(Stage.ONED.value)
        if first is None or view.holds(first):
            continue
        moved = session.execute(
            update(Case)
            .where(
                Case.id == case.id,
                Case.status == CaseState.QUEUED,
                Case.enqueued_at == case.enqueued_at,
            )
            .values(task_ids=fresh_plan(case), enqueued_at=None)
        )
        session.commit()
        if rows_changed(moved):
            session.refresh(case)
            log.warning("case %s: its message is gone from the broker; sending it again", case.id)
            report.resent.append(case.id)
            _send(session, enqueuer, case, report)


def _send(session: Session, enqueuer: Enqueuer, case: Case, report: Reaped) -> None:
    """Send a case put back to ``queued``; after one failed send in a pass the broker is
    down: the rest wait for the dispatcher or the sweep (a pass stays short)."""
    if report.unsent or not enqueue(session, enqueuer, case):
        report.unsent.append(case.id)


def reap(settings: Settings, enqueuer: Enqueuer) -> Reaped:
    """One pass of the reaper (see the module docstring)."""
    report = Reaped()
    try:
        view = broker_inspect.held_task_ids(settings)
    except Exception as exc:  # broker down: the lease rule still applies
        log.warning("reaper: cannot read the broker (%s)", exc)
        view = None
    with session_scope(settings.database_url) as session:
        reap_expired(session, enqueuer, settings, view, report)
        if view is not None:
            resend_lost(session, enqueuer, settings, view, report)
    return report


class ReaperThread:
    """The reaper in a worker's main process, every ``reaper_interval_s``: it runs even
    when every pool process is busy with a long stage (the beat task on the control
    queue would wait for a free one). Several workers reaping at once is safe: each
    change is a guarded UPDATE."""

    def __init__(self, settings: Settings, enqueuer: Enqueuer) -> None:
        self.settings, self.enqueuer = settings, enqueuer
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="coroflow-reaper", daemon=True)

    def start(self) -> ReaperThread:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=10)

    def _loop(self) -> None:
        while not self._stop.wait(self.settings.reaper_interval_s):
            try:
                report = reap(self.settings, self.enqueuer)
                if report.total():
                    log.warning("reaper: %s", report)
            except Exception as exc:  # database down: next period
                log.warning("reaper pass failed (%s)", exc)
