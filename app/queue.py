"""The Celery client and the case canvas, by task name (``app`` never imports ``worker``).

A case runs as ``chain(oned, chord(group(axisym per rheology), finalize))`` for
fidelity ``1d+2d`` and ``chain(oned, finalize)`` for ``1d``. Only the case id
(plus the rheology name for the fan-out tasks) crosses the broker; every task
reads its inputs from and writes its outputs to the database.
"""

from __future__ import annotations

import logging
import threading
import uuid
from collections.abc import Sequence
from typing import Protocol

from celery import Celery, Signature, chain, chord, group

from app import broker_inspect
from app.settings import Settings
from solver.vocabulary import Fidelity, Stage, axisym_stage, axisym_stage_rheology

log = logging.getLogger(__name__)

TASK_ONED = "coroflow.oned"
TASK_AXISYM = "coroflow.axisym"
TASK_FINALIZE = "coroflow.finalize"
TASK_REQUEUE = "coroflow.requeue_stale"
TASK_REAP = "coroflow.reap"

CONTROL_TASKS = (TASK_FINALIZE, TASK_REQUEUE, TASK_REAP)
"""Sent to ``Settings.control_queue``: a case's last step, the sweep and the reaper
never wait behind other cases' first steps (every worker consumes that queue too)."""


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
        # every broker call is bounded (docs/reliability.md): connect, then at most one
        # quick retry of a publish; the API never publishes in a request anyway
        broker_connection_timeout=settings.broker_timeout_s,
        task_publish_retry=True,
        task_publish_retry_policy={
            "max_retries": 1,
            "interval_start": 0.0,
            "interval_step": 0.5,
            "interval_max": 0.5,
        },
        task_routes={name: {"queue": settings.control_queue} for name in CONTROL_TASKS},
        redis_socket_timeout=settings.broker_timeout_s,
        redis_socket_connect_timeout=settings.broker_timeout_s,
        redis_retry_on_timeout=False,
    )
    if not settings.broker_url.startswith("sqla+"):
        # Redis: a message unacknowledged for this long is redelivered, so it must
        # exceed the hard time limit (else a long case would run twice). kombu's
        # SQLAlchemy transport passes these options to create_engine: none there.
        celery.conf.broker_transport_options = {
            "visibility_timeout": settings.effective_visibility_timeout_s,
            "socket_timeout": settings.broker_timeout_s,
            "socket_connect_timeout": settings.broker_timeout_s,
            "health_check_interval": 10,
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


def case_canvas(
    celery: Celery,
    case_id: str,
    plan: dict[str, str],
    queue: str | None = None,
    control_queue: str | None = None,
) -> Signature:
    """``chain(oned, chord(group(axisym per rheology), finalize))`` or ``chain(oned, finalize)``;
    finalize goes to ``control_queue``, the stages to ``queue`` (default: the app's)."""

    def sig(name: str, task_id: str, *args: str, to: str | None = queue) -> Signature:
        s = celery.signature(name, args=(case_id, *args), immutable=True).set(task_id=task_id)
        return s.set(queue=to) if to else s

    oned = sig(TASK_ONED, plan[Stage.ONED])
    finalize = sig(TASK_FINALIZE, plan[Stage.FINALIZE], to=control_queue)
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
        self.settings = settings
        self.celery = celery or build_celery(settings)

    def enqueue(self, case_id: str, plan: dict[str, str]) -> None:
        case_canvas(
            self.celery, case_id, plan, self.settings.queue, self.settings.control_queue
        ).apply_async()

    def revoke(self, task_ids: list[str]) -> None:
        """Best effort, in the background (a request never waits on the broker): the
        tasks also check for cancellation themselves."""

        def send() -> None:
            try:
                self.celery.control.revoke(task_ids)
            except Exception as exc:  # transports without broadcast (embedded) cannot revoke
                log.info("revoke not delivered (%s); tasks will see the cancelled status", exc)

        threading.Thread(target=send, name="coroflow-revoke", daemon=True).start()

    def ping(self) -> None:
        """Raise unless the broker answers within ``broker_timeout_s``."""
        broker_inspect.ping(self.settings)
