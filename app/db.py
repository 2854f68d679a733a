"""Engine and sessions. SQLite (embedded default) runs in WAL mode with a busy timeout
so the API and worker processes can share the file."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from datetime import UTC, datetime
from functools import lru_cache
from typing import Any, cast

from sqlalchemy import CursorResult, Engine, Result, create_engine, event
from sqlalchemy.orm import Session, sessionmaker

DATABASE_TIMEOUT_S = 5
"""Default of ``COROFLOW_DATABASE_TIMEOUT_S`` (``Settings.database_timeout_s``)."""


def make_engine(url: str) -> Engine:
    """An engine for ``url``; SQLite gets WAL, foreign keys and a 30 s busy timeout."""
    if url.startswith("sqlite"):
        engine = create_engine(url, connect_args={"timeout": 30, "check_same_thread": False})

        @event.listens_for(engine, "connect")
        def _sqlite_pragmas(dbapi_conn: Any, _record: Any) -> None:  # pragma: no cover
            cur = dbapi_conn.cursor()
            cur.execute("PRAGMA journal_mode=WAL")
            cur.execute("PRAGMA foreign_keys=ON")
            cur.execute("PRAGMA busy_timeout=30000")
            cur.close()

        return engine
    # Bounded waits when the database is unreachable (docs/reliability.md): a short
    # connect timeout, TCP keepalives (a silent peer is noticed), a short pool wait and
    # pre-ping (a connection the outage broke is replaced, not handed out).
    timeout_s = int(os.environ.get("COROFLOW_DATABASE_TIMEOUT_S", DATABASE_TIMEOUT_S))
    connect_args: dict[str, Any] = {}
    if url.startswith("postgresql"):
        connect_args = {
            "connect_timeout": timeout_s,
            "keepalives": 1,
            "keepalives_idle": 5,
            "keepalives_interval": 2,
            "keepalives_count": 2,
        }
    # pool_size + max_overflow = 40, the threads of the API's request pool: a request
    # never waits for a connection, so the short pool wait only bites in an outage
    return create_engine(
        url,
        pool_pre_ping=True,
        pool_size=10,
        max_overflow=30,
        pool_timeout=timeout_s,
        connect_args=connect_args,
    )


@lru_cache(maxsize=8)
def engine_for(url: str) -> Engine:
    """One engine per URL per process."""
    return make_engine(url)


def session_factory(url: str) -> sessionmaker[Session]:
    return sessionmaker(bind=engine_for(url), expire_on_commit=False)


@contextmanager
def session_scope(url: str) -> Iterator[Session]:
    """A session committed on success, rolled back on error."""
    session = session_factory(url)()
    try:
        yield session
        session.commit()
    except BaseException:
        session.rollback()
        raise
    finally:
        session.close()


def rows_changed(result: Result[Any]) -> int:
    """Rows matched by an UPDATE or DELETE (``Session.execute`` types its result as the
    generic ``Result``; for those statements it is a ``CursorResult``)."""
    return cast(CursorResult[Any], result).rowcount


def as_utc(dt: datetime) -> datetime:
    """A stored time as an aware UTC datetime (SQLite gives naive datetimes back;
    everything is stored in UTC)."""
    return dt.replace(tzinfo=UTC) if dt.tzinfo is None else dt


def db_time(session: Session, dt: datetime) -> datetime:
    """A time as this database compares it: UTC, naive for SQLite (which stores naive
    UTC). A naive ``dt`` is taken as UTC; an offset that overflows near year 1 or 9999
    is clamped instead."""
    if dt.tzinfo is not None:
        try:
            dt = dt.astimezone(UTC)
        except OverflowError:
            dt = (
                datetime.min.replace(tzinfo=UTC)
                if dt.year < 5000
                else datetime.max.replace(tzinfo=UTC)
            )
    else:
        dt = dt.replace(tzinfo=UTC)
    return dt.replace(tzinfo=None) if session.get_bind().dialect.name == "sqlite" else dt
