"""Writing a case result: the indices table (text), result.json and waveforms.csv."""

from __future__ import annotations

import json
from pathlib import Path

from solver.results import INDEX_COLUMNS, CaseResult, index_cells, waveforms_csv


def indices_table(res: CaseResult) -> str:
    """A fixed-width table of the index rows (mmHg, ml/s): the columns that
    :class:`~solver.results.IndexSet` marks for tables."""
    head = [column.label for _, column in INDEX_COLUMNS]
    body = [index_cells(r) for r in res.indices]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(b, widths, strict=True)) for b in body]
    return "\n".join(lines)


def write_result_json(res: CaseResult, path: Path) -> Path:
    path.write_text(json.dumps(res.model_dump(mode="json"), indent=1))
    return path


def write_waveform_csvs(res: CaseResult, out_dir: Path) -> list[Path]:
    """``waveforms.csv``: every waveform in the one layout the API serves too
    (:func:`solver.results.waveforms_csv`)."""
    path = out_dir / "waveforms.csv"
    path.write_text(waveforms_csv(res.waveforms))
    return [path]
