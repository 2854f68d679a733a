"""The stale-case sweep: cases still queued whose message the broker never got (or
lost) are sent again (:func:`app.cases.requeue_stale`). Run at worker start-up, by
beat, and by ``coroflow requeue``; the reaper (:mod:`worker.reaper`) does the same
within a minute for a message the broker demonstrably lost, and resumes running cases
whose lease expired."""

from __future__ import annotations

from celery import Celery

from app.cases import requeue_stale
from app.db import session_scope
from app.queue import CeleryEnqueuer
from app.settings import Settings


def sweep(settings: Settings, celery: Celery) -> int:
    """Re-enqueue the stale queued cases through ``celery``; how many were sent."""
    enqueuer = CeleryEnqueuer(settings, celery)
    with session_scope(settings.database_url) as session:
        return requeue_stale(session, enqueuer, older_than_s=settings.requeue_after_s)
