"""The worker registry: each worker process keeps a row in ``workers`` fresh.

Started in the worker's main process when it is ready (:mod:`worker.celery_app`): a
daemon thread upserts ``hostname:pid`` every ``worker_heartbeat_s``; the row is deleted
at a warm shutdown. ``/readyz`` says 503 when no row is newer than ``worker_stale_s``
(:func:`app.api.health.live_workers`); a killed worker's row simply goes stale.
"""

from __future__ import annotations

import logging
import os
import socket
import threading

from sqlalchemy import delete

from app.db import session_scope
from app.models import WorkerRow, utcnow

log = logging.getLogger(__name__)


def worker_id() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


def beat_once(db_url: str, queues: list[str]) -> None:
    """Insert or renew this process's row."""
    with session_scope(db_url) as s:
        row = s.get(WorkerRow, worker_id())
        if row is None:
            s.add(
                WorkerRow(
                    id=worker_id(),
                    hostname=socket.gethostname(),
                    pid=os.getpid(),
                    queues=queues,
                    started_at=utcnow(),
                    last_seen_at=utcnow(),
                )
            )
        else:
            row.last_seen_at, row.queues = utcnow(), queues


def forget(db_url: str) -> None:
    with session_scope(db_url) as s:
        s.execute(delete(WorkerRow).where(WorkerRow.id == worker_id()))


class Registry:
    """The heartbeat thread of one worker process."""

    def __init__(self, db_url: str, queues: list[str], period_s: float) -> None:
        self.db_url, self.queues, self.period_s = db_url, queues, period_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="coroflow-registry", daemon=True)

    def start(self) -> Registry:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        try:
            forget(self.db_url)
        except Exception as exc:
            log.warning("could not remove the worker's row (%s); it goes stale", exc)

    def _loop(self) -> None:
        while True:
            try:
                beat_once(self.db_url, self.queues)
            except Exception as exc:  # database down: next period
                log.warning("worker heartbeat failed (%s)", exc)
            if self._stop.wait(self.period_s):
                return
