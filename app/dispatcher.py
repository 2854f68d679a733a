"""The dispatcher: sends committed cases to the broker, outside any request.

``POST /v1/cases`` commits the case (``enqueued_at`` NULL) and wakes the dispatchers of
its process (:func:`wake_all`); a :class:`Dispatcher` thread then sends every case not
yet sent (:func:`dispatch_pending`), and scans again every ``dispatch_interval_s``. A send
that fails (broker down, stalled: every call is bounded by ``broker_timeout_s``) leaves
the case for the next scan. On PostgreSQL the rows are claimed with ``FOR UPDATE SKIP
LOCKED``, so several API processes never send one case twice; SQLite has one writer at a
time anyway. The worker's sweep and reaper remain the backstop (``worker/``).
"""

from __future__ import annotations

import logging
import threading
import weakref
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from typing import Any

from sqlalchemy import select, update
from sqlalchemy.orm import Session, sessionmaker

from app.models import Case, utcnow
from app.queue import Enqueuer
from solver.vocabulary import CaseState

log = logging.getLogger(__name__)

BATCH = 50
_RUNNING: weakref.WeakSet[Dispatcher] = weakref.WeakSet()


def wake_all() -> None:
    """Wake every dispatcher of this process (called right after a case is committed)."""
    for d in list(_RUNNING):
        d.wake()


def dispatch_pending(session: Session, enqueuer: Enqueuer, limit: int = BATCH) -> tuple[int, int]:
    """Send up to ``limit`` queued cases never sent, oldest first; (sent, failed).

    Each case is claimed (row lock, skipped if another dispatcher holds it), sent with
    its stored task plan and marked ``enqueued_at`` in the same transaction. After the
    first failed send the batch stops: the broker is down, the next scan retries."""
    sent = failed = 0
    while sent + failed < limit:
        case = session.scalars(
            select(Case)
            .where(Case.status == CaseState.QUEUED, Case.enqueued_at.is_(None))
            .order_by(Case.created_at)
            .limit(1)
            .with_for_update(skip_locked=True)
        ).first()
        if case is None:
            break
        try:
            enqueuer.enqueue(case.id, dict(case.task_ids))
        except Exception as exc:  # broker down: the case is safe in the database
            session.rollback()
            log.warning(
                "enqueue of case %s failed (%s); the dispatcher retries at its next scan",
                case.id,
                exc,
            )
            failed += 1
            break
        session.execute(update(Case).where(Case.id == case.id).values(enqueued_at=utcnow()))
        session.commit()
        sent += 1
    return sent, failed


class Dispatcher:
    """A daemon thread running :func:`dispatch_pending`, woken by :meth:`wake` and
    every ``interval_s``; :meth:`stop` ends it (within one send)."""

    def __init__(
        self, sessions: sessionmaker[Session], enqueuer: Enqueuer, interval_s: float
    ) -> None:
        self.sessions, self.enqueuer, self.interval_s = sessions, enqueuer, interval_s
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        self._thread = threading.Thread(target=self._loop, name="coroflow-dispatcher", daemon=True)
        self._thread.start()
        _RUNNING.add(self)

    def wake(self) -> None:
        self._wake.set()

    def stop(self, timeout_s: float = 10.0) -> None:
        _RUNNING.discard(self)
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout_s)

    def run_once(self) -> int:
        with self.sessions() as session:
            sent, _ = dispatch_pending(session, self.enqueuer)
            return sent

    def _loop(self) -> None:
        backoff = self.interval_s
        while not self._stop.is_set():
            self._wake.clear()  # a wake during the scan runs it again at once
            try:
                self.run_once()
                backoff = self.interval_s
            except Exception as exc:  # the database is down: retry with backoff
                log.warning("dispatcher scan failed (%s); retrying", exc)
                backoff = min(max(backoff * 2, self.interval_s), 60.0)
            self._wake.wait(backoff)


@asynccontextmanager
async def dispatcher_lifespan(app: Any) -> AsyncIterator[None]:
    """FastAPI lifespan: one dispatcher per app, started and stopped with it."""
    settings = app.state.settings
    d = Dispatcher(app.state.sessionmaker, app.state.enqueuer, settings.dispatch_interval_s)
    app.state.dispatcher = d
    d.start()
    try:
        yield
    finally:
        d.stop()
