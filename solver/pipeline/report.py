"""Writing a case result: the indices table (text), result.json and waveforms.csv."""

from __future__ import annotations

import json
from pathlib import Path

from solver.results import CaseResult, IndexSet, waveforms_csv

COLUMNS = (
    ("condition", "condition", "{}"),
    ("fidelity", "fidelity", "{}"),
    ("rheology", "rheology", "{}"),
    ("ffr", "FFR", "{:.3f}"),
    ("ifr", "iFR", "{:.3f}"),
    ("pd_pa", "Pd/Pa", "{:.3f}"),
    ("dpr", "dPR", "{:.3f}"),
    ("mean_pressure_drop_mmhg", "mean dP", "{:.2f}"),
    ("peak_pressure_drop_mmhg", "peak dP", "{:.2f}"),
    ("mean_flow_ml_s", "Q ml/s", "{:.2f}"),
    ("classification", "class", "{}"),
)


def _cell(row: IndexSet, attr: str, fmt: str) -> str:
    v = getattr(row, attr)
    return "-" if v is None else fmt.format(v)


def indices_table(res: CaseResult) -> str:
    """A fixed-width table of the index rows (mmHg, ml/s)."""
    head = [c[1] for c in COLUMNS]
    body = [[_cell(r, a, f) for a, _, f in COLUMNS] for r in res.indices]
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
