"""The worker's Celery app: the shared configuration of :func:`app.queue.build_celery`
plus the task modules (by name: this module never imports them), the stale-case sweep
schedule (beat) and a sweep at start-up."""

from __future__ import annotations

import logging

from celery.signals import worker_ready

from app.queue import TASK_REQUEUE, build_celery
from app.settings import get_settings
from worker.sweep import sweep

log = logging.getLogger(__name__)

settings = get_settings()
settings.ensure_local_dirs()
celery = build_celery(settings, include=["worker.tasks"])
celery.conf.beat_schedule = {
    "requeue-stale-cases": {"task": TASK_REQUEUE, "schedule": float(settings.requeue_interval_s)}
}


@worker_ready.connect
def _sweep_at_start(sender: object = None, **_kwargs: object) -> None:
    """Nothing accepted is lost: cases whose enqueue failed are sent when a worker starts."""
    try:
        n = sweep(settings, celery)
        if n:
            log.warning("re-enqueued %d stale queued case(s) at start-up", n)
    except Exception:  # the database may not be up yet; beat retries later
        log.exception("stale-case sweep at start-up failed")


import worker.logging_signals  # noqa: E402,F401  (the worker's logging set-up)
