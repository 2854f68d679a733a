"""Result objects returned by :func:`solver.pipeline.run_case`: the one definition of
the result contract.

The worker stores them, the API serves them and the CLI writes them from these
models alone: the database keeps an index row's values as the JSON of
:class:`IndexSet` (its :data:`INDEX_KEYS` as columns), and a waveform's
:data:`WAVEFORM_KEYS` as columns with its samples packed; the API's schemas are these
models. A new result field is therefore added here and nowhere else (CONTRIBUTING.md).

Pressures in mmHg, flows in ml/s, times in s at this edge.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field

from solver.vocabulary import (
    SOLVER_VERSION,
    Classification,
    Condition,
    Fidelity,
    Rheology,
    Unit,
    WaveformLocation,
    WaveformQuantity,
)


class ResultModel(BaseModel):
    model_config = ConfigDict(extra="forbid")


@dataclass(frozen=True)
class Column:
    """How a field is shown in the index tables (CLI, dashboard): its heading and format.

    Annotated on the field itself (``Annotated[float, Column("FFR", "{:.3f}")]``), so a
    new field that should appear in the tables says so where it is defined."""

    label: str
    fmt: str = "{}"


class IndexSet(ResultModel):
    """Indices for one condition x rheology x fidelity.

    FFR is defined at hyperaemia, iFR / dPR / resting Pd/Pa at rest: the fields that
    do not apply to the row's condition are None.
    """

    condition: Annotated[Condition, Column("condition")]
    rheology: Annotated[Rheology, Column("rheology")] = Field(
        description="Rheology model; the 1D rows use 'newtonian'."
    )
    fidelity: Annotated[Fidelity, Column("fidelity")]
    ffr: Annotated[float | None, Column("FFR", "{:.3f}")] = None
    ifr: Annotated[float | None, Column("iFR", "{:.3f}")] = None
    pd_pa: Annotated[float | None, Column("Pd/Pa", "{:.3f}")] = Field(
        default=None, description="Whole-cycle mean Pd / mean Pa."
    )
    dpr: Annotated[float | None, Column("dPR", "{:.3f}")] = None
    mean_pressure_drop_mmhg: Annotated[float, Column("mean dP mmHg", "{:.2f}")]
    peak_pressure_drop_mmhg: Annotated[float, Column("peak dP mmHg", "{:.2f}")]
    mean_pa_mmhg: float
    mean_pd_mmhg: float
    mean_flow_ml_s: Annotated[float, Column("Q ml/s", "{:.2f}")]
    classification: Annotated[Classification | None, Column("class")] = Field(
        default=None, description="FFR class at hyperaemia, iFR class at rest."
    )

    def key(self) -> tuple[str, str, str]:
        """(condition, rheology, fidelity): a row's identity within its case."""
        return (self.condition.value, self.rheology.value, self.fidelity.value)


INDEX_KEYS: tuple[str, ...] = ("condition", "rheology", "fidelity")
"""The fields that identify an index row within a case (stored as columns)."""


def _table_columns() -> tuple[tuple[str, Column], ...]:
    out = []
    for name, info in IndexSet.model_fields.items():
        column = next((m for m in info.metadata if isinstance(m, Column)), None)
        if column is not None:
            out.append((name, column))
    return tuple(out)


INDEX_COLUMNS: tuple[tuple[str, Column], ...] = _table_columns()
"""(field name, column) of every IndexSet field shown in the tables, in order."""


def index_cells(row: IndexSet) -> list[str]:
    """The row's table cells (:data:`INDEX_COLUMNS`); '-' where a value is None."""
    return [
        "-" if (value := getattr(row, name)) is None else column.fmt.format(value)
        for name, column in INDEX_COLUMNS
    ]


class Waveform(ResultModel):
    """One sampled signal over the reported (last) cardiac cycle."""

    condition: Condition
    rheology: Rheology
    fidelity: Fidelity
    location: WaveformLocation
    quantity: WaveformQuantity
    unit: Unit
    t_s: list[float]
    values: list[float]


WAVEFORM_SAMPLES: tuple[str, ...] = ("t_s", "values")
"""The sampled fields of a waveform (stored packed); every other field is a key."""

WAVEFORM_KEYS: tuple[str, ...] = tuple(
    f for f in Waveform.model_fields if f not in WAVEFORM_SAMPLES
)
"""The fields that identify a waveform within a case (stored as columns, filterable)."""


class CaseResult(ResultModel):
    """Everything one case produced."""

    indices: list[IndexSet]
    waveforms: list[Waveform]
    statistics: dict[str, Any] = Field(
        default_factory=dict, description="run statistics (cells, steps, wall s, cycles)"
    )
    warnings: list[str] = Field(default_factory=list)
    solver_version: str = SOLVER_VERSION


WAVEFORM_CSV_COLUMNS: tuple[str, ...] = (*WAVEFORM_KEYS, "t_s", "value")


def waveforms_csv(waveforms: Iterable[Waveform]) -> str:
    """The one CSV layout of waveforms (API and CLI): long format, one sample a row,
    columns :data:`WAVEFORM_CSV_COLUMNS`; t in s to 6 significant digits, values to 7."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(WAVEFORM_CSV_COLUMNS)
    for w in waveforms:
        keys = [str(getattr(w, k)) for k in WAVEFORM_KEYS]
        for t, v in zip(w.t_s, w.values, strict=True):
            writer.writerow([*keys, f"{t:.6g}", f"{v:.7g}"])
    return buf.getvalue()
