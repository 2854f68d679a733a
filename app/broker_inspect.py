"""What the broker really holds, and a bounded ping.

The reaper asks which task ids the broker still holds for the case queues: *waiting*
(in the queue, nobody has it yet) or *reserved* (delivered to a worker, not yet
acknowledged). A queued case whose first task id is in neither was lost by the broker
(restarted empty, ...) and is sent again; a running case whose lease expired while its
next task is still *waiting* in the queue is only waiting for a free worker.

Two transports can be read: Redis (the queue lists, with kombu's priority suffixes, and
kombu's ``unacked`` hash) and kombu's SQLAlchemy transport (its ``kombu_message`` table:
``visible`` rows wait, the others were delivered; it never deletes them, so only the
newest rows are read). For any other transport :func:`held_task_ids` returns None
(unknown), and callers fall back to the lease and the age of the case alone.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from sqlalchemy import create_engine, text

from app.settings import Settings

log = logging.getLogger(__name__)

# kombu's Redis transport: one list per priority step ('<queue>\x06\x16<n>' for n > 0)
REDIS_PRIORITY_SEP = "\x06\x16"
REDIS_PRIORITY_STEPS = (0, 3, 6, 9)
REDIS_UNACKED_KEY = "unacked"
SQLA_ROWS_READ = 20_000
"""kombu's SQLAlchemy transport keeps delivered rows: the newest this many are read."""


@dataclass
class BrokerView:
    """Task ids the broker holds: waiting in a queue, or delivered and unacknowledged."""

    waiting: set[str] = field(default_factory=set)
    reserved: set[str] = field(default_factory=set)

    def holds(self, task_id: str) -> bool:
        return task_id in self.waiting or task_id in self.reserved


def _task_id(payload: Any) -> str | None:
    """The Celery task id of a kombu message body (protocol 2: ``headers.id``)."""
    try:
        msg = json.loads(payload) if isinstance(payload, str | bytes) else payload
        if isinstance(msg, list):  # the unacked hash stores [message, exchange, routing_key]
            msg = msg[0]
        if isinstance(msg, str):
            msg = json.loads(msg)
        headers = msg.get("headers") or {}
        tid = headers.get("id") or (msg.get("properties") or {}).get("correlation_id")
        return str(tid) if tid else None
    except (ValueError, TypeError, AttributeError, IndexError):
        return None


def _ids(payloads: Iterable[Any]) -> set[str]:
    return {tid for p in payloads if (tid := _task_id(p)) is not None}


def _redis_client(url: str, timeout_s: float) -> Any:
    import redis

    return redis.Redis.from_url(url, socket_timeout=timeout_s, socket_connect_timeout=timeout_s)


def _queue_keys(queue: str) -> list[str]:
    return [queue if p == 0 else f"{queue}{REDIS_PRIORITY_SEP}{p}" for p in REDIS_PRIORITY_STEPS]


def _redis_view(settings: Settings, queues: list[str]) -> BrokerView:
    client = _redis_client(settings.broker_url, settings.broker_timeout_s)
    try:
        pipe = client.pipeline(transaction=False)
        for q in queues:
            for key in _queue_keys(q):
                pipe.lrange(key, 0, -1)
        pipe.hvals(REDIS_UNACKED_KEY)
        *lists, unacked = pipe.execute()
    finally:
        client.close()
    return BrokerView(waiting=_ids(p for lst in lists for p in lst), reserved=_ids(unacked))


def _sqla_url(settings: Settings) -> str:
    return settings.broker_url.removeprefix("sqla+")


def _sqla_view(settings: Settings, queues: list[str]) -> BrokerView:
    engine = create_engine(_sqla_url(settings), connect_args=_sqla_connect_args(settings))
    try:
        with engine.connect() as conn:
            tables = set(
                conn.execute(
                    text("SELECT name FROM sqlite_master WHERE type='table'")
                    if engine.dialect.name == "sqlite"
                    else text(
                        "SELECT table_name FROM information_schema.tables "
                        "WHERE table_name IN ('kombu_message', 'kombu_queue')"
                    )
                ).scalars()
            )
            if not {"kombu_message", "kombu_queue"} <= tables:
                return BrokerView()  # nothing was ever sent
            names = ", ".join(f":q{i}" for i in range(len(queues)))
            rows = conn.execute(
                text(
                    "SELECT m.visible, m.payload FROM kombu_message m "
                    "JOIN kombu_queue q ON q.id = m.queue_id "
                    f"WHERE q.name IN ({names}) ORDER BY m.id DESC LIMIT :n"
                ),
                {**{f"q{i}": q for i, q in enumerate(queues)}, "n": SQLA_ROWS_READ},
            ).all()
    finally:
        engine.dispose()
    view = BrokerView()
    for visible, payload in rows:
        tid = _task_id(payload)
        if tid is not None:
            (view.waiting if visible else view.reserved).add(tid)
    return view


def _sqla_connect_args(settings: Settings) -> dict[str, Any]:
    if _sqla_url(settings).startswith("sqlite"):
        return {"timeout": settings.broker_timeout_s}
    return {}


def held_task_ids(settings: Settings) -> BrokerView | None:
    """The task ids the broker holds for the case queues; None if this transport cannot
    be read. Raises if the broker is unreachable (the caller then changes nothing)."""
    queues = [settings.queue, settings.control_queue]
    url = settings.broker_url
    if url.startswith(("redis://", "rediss://", "unix://")):
        return _redis_view(settings, queues)
    if url.startswith("sqla+"):
        return _sqla_view(settings, queues)
    return None


def ping(settings: Settings) -> None:
    """Raise unless the broker answers within ``broker_timeout_s`` (``/readyz``)."""
    url = settings.broker_url
    if url.startswith(("redis://", "rediss://", "unix://")):
        client = _redis_client(url, settings.broker_timeout_s)
        try:
            client.ping()
        finally:
            client.close()
        return
    if url.startswith("sqla+"):
        engine = create_engine(_sqla_url(settings), connect_args=_sqla_connect_args(settings))
        try:
            with engine.connect() as conn:
                conn.execute(text("SELECT 1"))
                if engine.dialect.name == "sqlite":
                    # opening a SQLite file is lazy: make it read the schema
                    conn.execute(text("SELECT count(*) FROM sqlite_master"))
        finally:
            engine.dispose()
        return
    if url.startswith("memory://"):
        return
    raise ValueError(f"no ping for broker URL scheme {url.split(':', 1)[0]}")
