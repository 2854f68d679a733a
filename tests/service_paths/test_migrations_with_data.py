"""Alembic downgrade with data in every table, on SQLite and on PostgreSQL.

The rows are written with SQLAlchemy Core against the *reflected* head schema, every
column filled from its reflected type (not the ORM classes), so the test follows the
schema whatever the migrations make of it. The downgrade goes one revision at a time,
and every table a step keeps must still hold its row. Two JSON columns get the content the
service writes there, since a migration may read it: a case's ``inputs`` (a valid
case) and an index row's JSON (a real :class:`solver.results.IndexSet`, less the
fields that are columns of the row). ``alembic downgrade base`` must then drop
every table but ``alembic_version`` and a second ``upgrade head`` must give the same
tables back, empty.
"""

from __future__ import annotations

import uuid
from collections.abc import Iterator
from datetime import UTC, datetime

import pytest
import sqlalchemy as sa
from alembic.migration import MigrationContext

from app.migrate import downgrade, upgrade
from solver.spec import EXAMPLE_CASE
from tests.api.helpers import synthetic_result
from tests.integration.conftest import private_schema

# The rows the brief asks for: a tenant, a key, a case, a stage, a result row, a waveform.
REQUIRED = {"tenants", "api_keys", "cases", "case_stages", "case_results", "waveforms"}


def _realistic_json(table: sa.Table, col: sa.Column):
    """What the service stores in the JSON columns that a migration may read, or None."""
    if (table.name, col.name) == ("cases", "inputs"):
        return {**EXAMPLE_CASE, "fidelity": "1d"}
    if table.name == "case_results":
        index = synthetic_result().indices[1].model_dump(mode="json")  # hyperaemia, 1d
        return {k: v for k, v in index.items() if k not in table.columns}
    return None


def _value(table: sa.Table, col: sa.Column, n: int):
    """A value of the column's reflected type (checked in this order: subclasses first)."""
    t = col.type
    if isinstance(t, sa.Boolean):
        return True
    if isinstance(t, sa.Integer):
        return n
    if isinstance(t, sa.Float | sa.Numeric):  # FLOAT, DOUBLE_PRECISION, REAL, NUMERIC
        return 0.5
    if isinstance(t, sa.DateTime):
        return datetime(2026, 1, 2, 3, 4, 5, tzinfo=UTC)
    if isinstance(t, sa.Date):
        return datetime(2026, 1, 2).date()
    if isinstance(t, sa.JSON):
        realistic = _realistic_json(table, col)
        return realistic if realistic is not None else {"filled_by": "test", "column": col.name}
    if isinstance(t, sa.LargeBinary):
        return b"\x00\x00\x80\x3f" * 4
    if isinstance(t, sa.Uuid):
        return uuid.uuid4()
    if isinstance(t, sa.Enum):
        return t.enums[0]
    if isinstance(t, sa.String):
        text = f"{n}-{uuid.uuid4().hex}"
        return text[: t.length] if t.length else text
    raise AssertionError(f"{table.name}.{col.name}: no filler for reflected type {t!r}")


def fill_every_table(url: str) -> dict[str, int]:
    """One row in every table of the reflected schema (parents first); row counts."""
    engine = sa.create_engine(url)
    try:
        meta = sa.MetaData()
        meta.reflect(engine)
        tables = [t for t in meta.sorted_tables if t.name != "alembic_version"]
        assert {t.name for t in tables} >= REQUIRED, sorted(t.name for t in tables)
        inserted: dict[str, dict] = {}
        with engine.begin() as conn:
            if engine.dialect.name == "sqlite":
                conn.exec_driver_sql("PRAGMA foreign_keys=ON")
            for i, table in enumerate(tables, start=1):
                row = {col.name: _value(table, col, i) for col in table.columns}
                for fk in table.foreign_keys:  # point at the parent's row
                    row[fk.parent.name] = inserted[fk.column.table.name][fk.column.name]
                conn.execute(table.insert().values(**row))
                inserted[table.name] = row
    finally:
        engine.dispose()
    counts = row_counts(url)
    return {t.name: counts[t.name] for t in tables}


def table_names(url: str) -> set[str]:
    engine = sa.create_engine(url)
    try:
        return set(sa.inspect(engine).get_table_names())
    finally:
        engine.dispose()


def current_revision(url: str) -> str | None:
    engine = sa.create_engine(url)
    try:
        with engine.connect() as conn:
            return MigrationContext.configure(conn).get_current_revision()
    finally:
        engine.dispose()


def row_counts(url: str) -> dict[str, int]:
    engine = sa.create_engine(url)
    try:
        meta = sa.MetaData()
        meta.reflect(engine)
        with engine.connect() as conn:
            return {
                name: conn.execute(sa.select(sa.func.count()).select_from(t)).scalar_one()
                for name, t in meta.tables.items()
            }
    finally:
        engine.dispose()


def check_down_and_up_with_data(url: str) -> None:
    upgrade(url)
    counts = fill_every_table(url)
    assert counts and all(n == 1 for n in counts.values()), counts
    head_tables = table_names(url)
    assert head_tables == set(counts) | {"alembic_version"}

    # One revision at a time: every table a step keeps still holds its row.
    steps = 0
    while current_revision(url) is not None:
        downgrade(url, "-1")
        steps += 1
        kept = {n: c for n, c in row_counts(url).items() if n != "alembic_version"}
        assert all(c == 1 for c in kept.values()), (current_revision(url), kept)
    assert steps >= 1
    assert table_names(url) == {"alembic_version"}

    upgrade(url)
    assert table_names(url) == head_tables
    again = row_counts(url)
    assert all(again[name] == 0 for name in counts), again


def test_downgrade_with_data_on_sqlite(tmp_path):
    check_down_and_up_with_data(f"sqlite:///{tmp_path}/migrations.sqlite")


@pytest.fixture
def own_pg_schema(pg_base_url) -> Iterator[str]:
    """A schema this test creates and drops (nothing else in the database is touched)."""
    with private_schema(pg_base_url, "cf_downgrade") as url:
        yield url


@pytest.mark.integration
def test_downgrade_with_data_on_postgresql(own_pg_schema):
    check_down_and_up_with_data(own_pg_schema)
