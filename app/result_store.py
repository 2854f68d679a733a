"""Result models <-> database rows, both directions in one place.

The worker writes a :class:`~solver.results.CaseResult` with :func:`write_result`;
the API reads it back with :func:`read_indices` and :func:`read_waveforms`. The
columns are derived from the models' key fields (:data:`~solver.results.INDEX_KEYS`,
:data:`~solver.results.WAVEFORM_KEYS`): nothing here names a result field.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from sqlalchemy import delete, select
from sqlalchemy.orm import Session

from app.models import CaseResultRow, WaveformRow
from solver.results import INDEX_KEYS, WAVEFORM_KEYS, CaseResult, IndexSet, Waveform


def pack_f32(values: list[float]) -> bytes:
    """Samples as float32 little-endian bytes (4 bytes a sample)."""
    return np.asarray(values, dtype="<f4").tobytes()


def unpack_f32(data: bytes) -> list[float]:
    return np.frombuffer(data, dtype="<f4").astype(np.float64).tolist()


def index_row(case_id: str, ix: IndexSet) -> CaseResultRow:
    data = ix.model_dump(mode="json")
    keys = {k: data.pop(k) for k in INDEX_KEYS}
    return CaseResultRow(case_id=case_id, **keys, indices=data)


def index_set(row: CaseResultRow) -> IndexSet:
    return IndexSet.model_validate({**row.indices, **{k: getattr(row, k) for k in INDEX_KEYS}})


def waveform_row(case_id: str, w: Waveform) -> WaveformRow:
    keys = w.model_dump(mode="json", include=set(WAVEFORM_KEYS))
    return WaveformRow(
        case_id=case_id,
        **keys,
        n_samples=len(w.t_s),
        t_s=pack_f32(w.t_s),
        samples=pack_f32(w.values),
    )


def waveform(row: WaveformRow) -> Waveform:
    return Waveform.model_validate(
        {
            **{k: getattr(row, k) for k in WAVEFORM_KEYS},
            "t_s": unpack_f32(row.t_s),
            "values": unpack_f32(row.samples),
        }
    )


def write_result(session: Session, case_id: str, result: CaseResult) -> None:
    """Replace the case's index rows and waveforms (in the caller's transaction)."""
    session.execute(delete(CaseResultRow).where(CaseResultRow.case_id == case_id))
    session.execute(delete(WaveformRow).where(WaveformRow.case_id == case_id))
    session.add_all([index_row(case_id, ix) for ix in result.indices])
    session.add_all([waveform_row(case_id, w) for w in result.waveforms])


def read_indices(session: Session, case_id: str) -> list[IndexSet]:
    rows = session.scalars(
        select(CaseResultRow)
        .where(CaseResultRow.case_id == case_id)
        .order_by(*(getattr(CaseResultRow, k) for k in ("fidelity", "condition", "rheology")))
    )
    return [index_set(r) for r in rows]


def read_waveforms(
    session: Session, case_id: str, filters: Mapping[str, str | None] | None = None
) -> list[Waveform]:
    """The case's waveforms, where each given key field equals its filter value."""
    q = select(WaveformRow).where(WaveformRow.case_id == case_id)
    for key, value in (filters or {}).items():
        if key not in WAVEFORM_KEYS:
            raise ValueError(f"not a waveform key: {key}")
        if value is not None:
            q = q.where(getattr(WaveformRow, key) == value)
    order = ("fidelity", "condition", "rheology", "location", "quantity")
    return [
        waveform(r) for r in session.scalars(q.order_by(*(getattr(WaveformRow, k) for k in order)))
    ]
