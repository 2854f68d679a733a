"""The worker's logging: Celery's ``setup_logging`` signal installs
:func:`app.logging_setup.setup_logging` (JSON lines or text, secrets redacted) instead
of Celery's own set-up, and :func:`stage_log_context` gives the log lines of a task's
stage its case id, task name and id, and stage (imported by ``worker/celery_app.py``)."""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import ParamSpec, TypeVar

from celery.signals import setup_logging as celery_setup_logging

from app.logging_setup import reset_log_context, set_log_context, setup_logging
from app.settings import get_settings

P = ParamSpec("P")
R = TypeVar("R")


@celery_setup_logging.connect
def _install(loglevel: object = None, **_kwargs: object) -> None:
    """Celery configures no logging of its own when this signal has a receiver."""
    settings = get_settings()
    level = loglevel if isinstance(loglevel, int | str) and loglevel else settings.log_level
    setup_logging(level, settings.log_format)


def stage_log_context(fn: Callable[P, R]) -> Callable[P, R]:
    """Decorates ``_run_stage(task, case_id, stage, ...)``: its body runs with
    ``case_id``, ``task``, ``task_id`` and ``stage`` in the log context (set, then reset)."""
    signature = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        bound = signature.bind_partial(*args, **kwargs).arguments
        task = bound.get("task")
        request = getattr(task, "request", None)
        token = set_log_context(
            case_id=bound.get("case_id"),
            task=getattr(task, "name", None),
            task_id=getattr(request, "id", None),
            stage=bound.get("stage"),
        )
        try:
            return fn(*args, **kwargs)
        finally:
            reset_log_context(token)

    return wrapper
