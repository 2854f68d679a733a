"""Case leases: a running case is held by the worker running its stage.

:func:`worker.store.claim` takes the lease (``lease_owner``, ``lease_expires_at`` =
now + ``lease_s``); while the stage computes, a :class:`LeaseKeeper` thread renews it
every ``lease_s / 3`` (the 1D kernel and most of the 2D solver release the GIL, so the
thread runs while they compute); when the stage's output is stored,
:func:`between_stages` extends it by one lease, the grace for the next task of the
canvas to start. A case whose lease expired is the reaper's (:mod:`worker.reaper`):
resumed with a fresh task plan, or failed after ``max_attempts`` losses.

The keeper also notices that its task was superseded (the reaper re-dispatched the case
while this worker was stalled, e.g. by a database outage): the stage's progress
callback then stops the run (:class:`worker.store.CaseGone`).
"""

from __future__ import annotations

import logging
import os
import socket
import threading
from datetime import datetime, timedelta

from sqlalchemy import update

from app.db import session_scope
from app.models import Case, utcnow
from solver.vocabulary import CaseState

log = logging.getLogger(__name__)


def owner_id() -> str:
    """``hostname:pid`` of the process running the stage."""
    return f"{socket.gethostname()}:{os.getpid()}"


def expiry(lease_s: float) -> datetime:
    return utcnow() + timedelta(seconds=lease_s)


def renew(db_url: str, case_id: str, task_id: str | None, lease_s: float) -> bool:
    """Extend the lease by ``lease_s`` from now; False if this task no longer holds the
    case (not running any more, or its task id left the plan)."""
    with session_scope(db_url) as s:
        case = s.get(Case, case_id)
        if case is None or case.status != CaseState.RUNNING:
            return False
        if task_id is not None and task_id not in (case.task_ids or {}).values():
            return False
        s.execute(
            update(Case)
            .where(Case.id == case_id, Case.status == CaseState.RUNNING)
            .values(lease_expires_at=expiry(lease_s))
        )
        return True


def between_stages(db_url: str, case_id: str, lease_s: float) -> None:
    """A stage is stored: the next task of the canvas has one lease to start."""
    with session_scope(db_url) as s:
        s.execute(
            update(Case)
            .where(Case.id == case_id, Case.status == CaseState.RUNNING)
            .values(lease_expires_at=expiry(lease_s), lease_owner=None)
        )


class LeaseKeeper:
    """A daemon thread renewing the case's lease every ``lease_s / 3`` while a stage
    runs. A failed renewal (database down) is retried at the next period; ``lost`` is
    set when the task no longer holds the case."""

    def __init__(self, db_url: str, case_id: str, task_id: str | None, lease_s: float) -> None:
        self.db_url, self.case_id, self.task_id, self.lease_s = db_url, case_id, task_id, lease_s
        self.lost = threading.Event()
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self._loop, name=f"coroflow-lease-{case_id[:8]}", daemon=True
        )

    def is_lost(self) -> bool:
        return self.lost.is_set()

    def start(self) -> LeaseKeeper:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=self.lease_s)

    def _loop(self) -> None:
        period = self.lease_s / 3.0
        while not self._stop.wait(period):
            try:
                if not renew(self.db_url, self.case_id, self.task_id, self.lease_s):
                    log.warning(
                        "case %s: task %s no longer holds the case; stopping its stage",
                        self.case_id,
                        self.task_id,
                    )
                    self.lost.set()
                    return
            except Exception as exc:  # database unreachable: try again next period
                log.warning("case %s: lease renewal failed (%s)", self.case_id, exc)
