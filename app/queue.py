"""The Celery client and the case canvas, by task name (``app`` never imports ``worker``).

A case runs as ``chain(oned, chord(group(axisym per rheology), finalize))`` for
fidelity ``1d+2d`` and ``chain(oned, finalize)`` for ``1d``. Only the case id
(plus the rheology name for the fan-out tasks) crosses the broker; every task
reads its inputs from and writes its outputs to the database.
"""

from __future__ import annotations

import logging
import uuid
from collections.abc import Sequence
from typing import Protocol

from celery import Celery, Signature, chain, chord, group

from app.settings import Settings
from solver.vocabulary import Fidelity, Stage, axisym_stage, axisym_stage_rheology

log = logging.getLogger(__name__)

TASK_ONED = "coroflow.oned"
TASK_AXISYM = "coroflow.axisym"
TASK_FINALIZE = "coroflow.finalize"
TASK_REQUEUE = "coroflow.requeue_stale"


def build_celery(settings: Settings, include: list[str] | None = None) -> Celery:
    """A Celery app configured for long solver jobs (shared by API client and worker)."""
    celery = Celery(
        "coroflow",
        broker=settings.broker_url,
        backend=settings.result_backend,
        include=include or [],
    )
    celery.conf.update(
        task_default_queue=settings.queue,
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        worker_prefetch_multiplier=1,
        task_soft_time_limit=settings.task_soft_time_limit_s,
        task_time_limit=settings.task_time_limit_s,
        broker_connection_retry_on_startup=True,
        task_serializer="json",
        result_serializer="json",
        accept_content=["json"],
        result_expires=86400,
        task_track_started=True,
        worker_send_task_events=False,
        worker_concurrency=settings.worker_concurrency,
        timezone="UTC",
    )
    if not settings.broker_url.startswith("sqla+"):
        # Redis: a message unacknowledged for this long is redelivered, so it must
        # exceed the hard time limit (else a long case would run twice). kombu's
        # SQLAlchemy transport passes these options to create_engine: none there.
        celery.conf.broker_transport_options = {
            "visibility_timeout": settings.effective_visibility_timeout_s
        }
        celery.conf.result_backend_transport_options = {
            "visibility_timeout": settings.effective_visibility_timeout_s
        }
    return celery


def plan_task_ids(fidelity: str, rheologies: Sequence[str]) -> dict[str, str]:
    """Fresh task ids for a case's canvas, keyed by stage name.

    They are stored with the case *before* it is enqueued: a task whose id is not
    the case's current plan (superseded by a re-enqueue) does nothing, while a task
    redelivered after a worker loss keeps its id and resumes.
    """
    plan = {Stage.ONED.value: str(uuid.uuid4())}
    if fidelity != Fidelity.ONED:
        for name in rheologies:
            plan[axisym_stage(name)] = str(uuid.uuid4())
    plan[Stage.FINALIZE.value] = str(uuid.uuid4())
    return plan


def case_canvas(celery: Celery, case_id: str, plan: dict[str, str]) -> Signature:
    """``chain(oned, chord(group(axisym per rheology), finalize))`` or ``chain(oned, finalize)``."""

    def sig(name: str, task_id: str, *args: str) -> Signature:
        return celery.signature(name, args=(case_id, *args), immutable=True).set(task_id=task_id)

    oned = sig(TASK_ONED, plan[Stage.ONED])
    finalize = sig(TASK_FINALIZE, plan[Stage.FINALIZE])
    heads = [
        sig(TASK_AXISYM, task_id, rheology)
        for stage, task_id in plan.items()
        if (rheology := axisym_stage_rheology(stage)) is not None
    ]
    if not heads:
        return chain(oned, finalize)
    return chain(oned, chord(group(heads), finalize))


class Enqueuer(Protocol):
    def enqueue(self, case_id: str, plan: dict[str, str]) -> None: ...

    def revoke(self, task_ids: list[str]) -> None: ...

    def ping(self) -> None: ...


class CeleryEnqueuer:
    """Sends case canvases to the broker named by the settings."""

    def __init__(self, settings: Settings, celery: Celery | None = None) -> None:
        self.celery = celery or build_celery(settings)

    def enqueue(self, case_id: str, plan: dict[str, str]) -> None:
        case_canvas(self.celery, case_id, plan).apply_async()

    def revoke(self, task_ids: list[str]) -> None:
        """Best effort: the tasks also check for cancellation themselves."""
        try:
            self.celery.control.revoke(task_ids)
        except Exception as exc:  # transports without broadcast (embedded) cannot revoke
            log.info("revoke not delivered (%s); tasks will see the cancelled status", exc)

    def ping(self) -> None:
        with self.celery.connection_for_write() as conn:
            conn.ensure_connection(max_retries=1, timeout=3)
