"""The worker's Celery app: the shared configuration of :func:`app.queue.build_celery`
plus the task modules (by name: this module never imports them), the beat schedule of
the stale-case sweep and the reaper (both on the control queue), and at worker start-up:
one sweep, one reaper pass, and the worker's row in ``workers`` (renewed until it stops).
"""

from __future__ import annotations

import logging

from celery.signals import worker_ready, worker_shutdown

from app.queue import TASK_REAP, TASK_REQUEUE, CeleryEnqueuer, build_celery
from app.settings import get_settings
from worker.reaper import ReaperThread
from worker.registry import Registry
from worker.sweep import sweep

log = logging.getLogger(__name__)

settings = get_settings()
settings.ensure_local_dirs()
celery = build_celery(settings, include=["worker.tasks"])
celery.conf.beat_schedule = {
    "requeue-stale-cases": {
        "task": TASK_REQUEUE,
        "schedule": float(settings.requeue_interval_s),
        "options": {"queue": settings.control_queue, "expires": settings.requeue_interval_s},
    },
    "reap-lost-cases": {
        "task": TASK_REAP,
        "schedule": float(settings.reaper_interval_s),
        "options": {"queue": settings.control_queue, "expires": settings.reaper_interval_s},
    },
}

_registry: list[Registry | ReaperThread] = []


@worker_ready.connect
def _at_start(sender: object = None, **_kwargs: object) -> None:
    """Nothing accepted is lost: cases whose enqueue failed are sent, and cases whose
    worker died are resumed, when a worker starts; then the worker registers itself."""
    from worker.reaper import reap

    _registry.append(ReaperThread(settings, _enqueuer()).start())
    _registry.append(
        Registry(
            settings.database_url,
            [settings.queue, settings.control_queue],
            settings.worker_heartbeat_s,
        ).start()
    )
    try:
        n = sweep(settings, celery)
        if n:
            log.warning("re-enqueued %d stale queued case(s) at start-up", n)
        reaped = reap(settings, _enqueuer())
        if reaped.total():
            log.warning("reaper at start-up: %s", reaped)
    except Exception:  # the database may not be up yet; beat retries later
        log.exception("stale-case sweep at start-up failed")


@worker_shutdown.connect
def _at_stop(sender: object = None, **_kwargs: object) -> None:
    while _registry:
        _registry.pop().stop()


def _enqueuer() -> CeleryEnqueuer:
    return CeleryEnqueuer(settings, celery)


import worker.logging_signals  # noqa: E402,F401  (the worker's logging set-up)
