"""index rows as JSON: case_results keeps its key columns, the index values move to JSON

A result field is defined once, in ``solver.results.IndexSet``; the table no longer
repeats it. Upgrade copies each row's values into ``indices``; downgrade copies them
back. The column list below is the schema of revision 0001 (history, not a definition).

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-15 07:50:00
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None

# The value columns of case_results in revision 0001, and whether each was NOT NULL.
VALUE_COLUMNS_0001: tuple[tuple[str, sa.types.TypeEngine, bool], ...] = (
    ("ffr", sa.Float(), False),
    ("ifr", sa.Float(), False),
    ("pd_pa", sa.Float(), False),
    ("dpr", sa.Float(), False),
    ("mean_pressure_drop_mmhg", sa.Float(), True),
    ("peak_pressure_drop_mmhg", sa.Float(), True),
    ("mean_pa_mmhg", sa.Float(), True),
    ("mean_pd_mmhg", sa.Float(), True),
    ("mean_flow_ml_s", sa.Float(), True),
    ("classification", sa.String(length=16), False),
)


def _table(*columns: sa.Column) -> sa.Table:
    return sa.table("case_results", sa.column("id", sa.Integer()), *columns)


def upgrade() -> None:
    with op.batch_alter_table("case_results") as batch:
        batch.add_column(sa.Column("indices", sa.JSON(), nullable=True))
    conn = op.get_bind()
    old = _table(*(sa.column(n, t) for n, t, _ in VALUE_COLUMNS_0001))
    new = _table(sa.column("indices", sa.JSON()))
    for row in conn.execute(sa.select(old)).mappings().all():
        values = {n: row[n] for n, _, _ in VALUE_COLUMNS_0001}
        conn.execute(sa.update(new).where(new.c.id == row["id"]).values(indices=values))
    with op.batch_alter_table("case_results") as batch:
        batch.alter_column("indices", existing_type=sa.JSON(), nullable=False)
        for name, _, _ in VALUE_COLUMNS_0001:
            batch.drop_column(name)


def downgrade() -> None:
    with op.batch_alter_table("case_results") as batch:
        for name, type_, _ in VALUE_COLUMNS_0001:
            batch.add_column(sa.Column(name, type_, nullable=True))
    conn = op.get_bind()
    json_rows = _table(sa.column("indices", sa.JSON()))
    old = _table(*(sa.column(n, t) for n, t, _ in VALUE_COLUMNS_0001))
    for row in conn.execute(sa.select(json_rows)).mappings().all():
        data = row["indices"] or {}
        values = {n: data.get(n) for n, _, _ in VALUE_COLUMNS_0001}
        conn.execute(sa.update(old).where(old.c.id == row["id"]).values(**values))
    with op.batch_alter_table("case_results") as batch:
        for name, type_, required in VALUE_COLUMNS_0001:
            if required:
                batch.alter_column(name, existing_type=type_, nullable=False)
        batch.drop_column("indices")
