"""The method paper's study as a command: severity x lesion length x rheology.

Severity {40, 50, 70} % x lesion length {10, 30} mm, proximal LAD, the four rheology
models (Roy et al., sections 2.1 and 3). Work is split into the pipeline's own stages
-- one 1D stage per geometry (shared by the four models), then one 2D stage per
geometry x model -- run in parallel processes. Every finished stage is written to
``OUT/stages/`` as JSON at once, so an interrupted study resumes where it stopped.

Outputs in OUT/:

- ``seed_table.csv`` / ``seed_table.md``: FFR, iFR, Pd/Pa, dPR, mean and peak pressure
  drop per severity x length x fidelity x model;
- ``table2_outlet_pressure.csv`` / ``.md``: the 1D pressure handed to the 2D outlet
  (the paper's Table 2), cycle mean at rest and at hyperaemia;
- ``results/*.json``: one CaseResult per geometry;
- figures (see :mod:`research.seed_study_figures`).
"""

from __future__ import annotations

import csv
import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from solver.spec import RHEOLOGY_NAMES, CaseSpec
from solver.units import PA_TO_MMHG
from solver.vocabulary import Condition

if TYPE_CHECKING:
    from solver.pipeline.stages import OneDStage
    from solver.results import CaseResult

Geometry = tuple[float, float]
"""A study geometry: (severity %, lesion length mm)."""

Task = tuple[Any, ...]
"""A pool task: (function, *arguments), the last argument the output path."""

SEVERITIES: tuple[float, ...] = (40.0, 50.0, 70.0)
LENGTHS_MM: tuple[float, ...] = (10.0, 30.0)


@dataclass(frozen=True)
class SeedStudy:
    """The study's settings."""

    basis: str = "diameter"
    fidelity: str = "1d+2d"
    mesh_level: int | None = None
    oned_points: int | None = None
    periodic_tolerance_mmhg: float | None = None
    vessel: str = "lad_proximal"
    severities: tuple[float, ...] = SEVERITIES
    lengths_mm: tuple[float, ...] = LENGTHS_MM
    rheologies: tuple[str, ...] = RHEOLOGY_NAMES

    def case(self, severity: float, length_mm: float) -> CaseSpec:
        numerics = {
            k: v
            for k, v in (
                ("axisym_mesh_level", self.mesh_level),
                ("oned_points_per_segment", self.oned_points),
                ("oned_periodic_tolerance_mmhg", self.periodic_tolerance_mmhg),
            )
            if v is not None
        }
        return CaseSpec.model_validate(
            {
                "lesion": {
                    "vessel": self.vessel,
                    "severity_percent": severity,
                    "severity_basis": self.basis,
                    "length_mm": length_mm,
                },
                "rheology": [{"model": m} for m in self.rheologies],
                "fidelity": self.fidelity,
                "numerics": numerics,
            }
        )

    def geometries(self) -> list[Geometry]:
        return [(s, L) for L in self.lengths_mm for s in self.severities]


def tag(severity: float, length_mm: float) -> str:
    return f"s{severity:g}_l{length_mm:g}"


def _write_json(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data))
    tmp.replace(path)  # atomic: a half-written stage is never taken as done


def _oned_task(case_json: dict[str, Any], path: str) -> tuple[str, float]:
    from solver.pipeline.oned_stage import run_oned_stage

    t0 = time.perf_counter()
    st = run_oned_stage(CaseSpec.model_validate(case_json))
    _write_json(Path(path), st.to_dict())
    return path, time.perf_counter() - t0


def _axisym_task(
    case_json: dict[str, Any], oned_path: str, rheology: str, path: str
) -> tuple[str, float]:
    from solver.pipeline.axisym_stage import run_axisym_stage
    from solver.pipeline.stages import OneDStage
    from solver.vocabulary import Rheology

    t0 = time.perf_counter()
    oned = OneDStage.from_dict(json.loads(Path(oned_path).read_text()))
    st = run_axisym_stage(CaseSpec.model_validate(case_json), oned, Rheology(rheology))
    _write_json(Path(path), st.to_dict())
    return path, time.perf_counter() - t0


def _run_pool(tasks: list[Task], jobs: int, echo: Callable[[str], None]) -> list[str]:
    """Run (fn, *args) tasks; return error messages (a failed case does not stop the study)."""
    errors: list[str] = []
    if not tasks:
        return errors
    with ProcessPoolExecutor(max_workers=min(jobs, len(tasks))) as pool:
        futs = {pool.submit(fn, *args): args[-1] for fn, *args in tasks}
        for fut in as_completed(futs):
            name = Path(futs[fut]).stem
            try:
                _, wall = fut.result()
                echo(f"  done {name} ({wall:.1f} s)")
            except Exception as exc:  # report and carry on: the study resumes later
                msg = getattr(exc, "reason", None) or str(exc)
                errors.append(f"{name}: {type(exc).__name__}: {msg}")
                echo(f"  FAILED {name}: {msg}")
    return errors


def run_study(
    study: SeedStudy,
    out_dir: Path,
    jobs: int | None = None,
    echo: Callable[[str], None] = print,
    figures: bool = True,
    grid: bool = True,
) -> dict[str, Any]:
    """Run (or resume) the study into out_dir; write tables and figures; return a summary."""
    from solver.pipeline.assemble import assemble_result
    from solver.pipeline.stages import AxisymStage, OneDStage

    jobs = jobs or os.cpu_count() or 1
    stages_dir = out_dir / "stages"
    results_dir = out_dir / "results"
    stages_dir.mkdir(parents=True, exist_ok=True)
    results_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "study.json").write_text(json.dumps(study.__dict__, indent=1))
    t0 = time.perf_counter()
    geoms = study.geometries()
    cases = {g: study.case(*g) for g in geoms}
    oned_path = {g: stages_dir / f"oned_{tag(*g)}.json" for g in geoms}
    todo: list[Task] = [
        (_oned_task, cases[g].model_dump(mode="json"), str(oned_path[g]))
        for g in geoms
        if not oned_path[g].exists()
    ]
    echo(f"1D stages: {len(todo)} to run, {len(geoms) - len(todo)} done")
    errors = _run_pool(todo, jobs, echo)
    ax_path = {
        (g, m): stages_dir / f"axisym_{tag(*g)}_{m}.json" for g in geoms for m in study.rheologies
    }
    todo = []
    if study.fidelity == "1d+2d":
        todo = [
            (_axisym_task, cases[g].model_dump(mode="json"), str(oned_path[g]), m, str(p))
            for (g, m), p in ax_path.items()
            if oned_path[g].exists() and not p.exists()
        ]
        echo(f"2D stages: {len(todo)} to run")
        errors += _run_pool(todo, jobs, echo)
    results: dict[Geometry, CaseResult] = {}
    onedst: dict[Geometry, OneDStage] = {}
    for g in geoms:
        if not oned_path[g].exists():
            continue
        oned = OneDStage.from_dict(json.loads(oned_path[g].read_text()))
        onedst[g] = oned
        axs = [
            AxisymStage.from_dict(json.loads(ax_path[(g, m)].read_text()))
            for m in study.rheologies
            if (g, m) in ax_path and ax_path[(g, m)].exists()
        ]
        res = assemble_result(cases[g], oned, axs)
        results[g] = res
        (results_dir / f"{tag(*g)}.json").write_text(json.dumps(res.model_dump(mode="json")))
    write_tables(results, onedst, out_dir)
    if figures:
        from research.seed_study_figures import study_figures

        study_figures(study, results, onedst, out_dir)
    if grid:
        from research.grid_studies import run_grid_studies

        g = (max(study.severities), min(study.lengths_mm))
        try:
            run_grid_studies(cases[g], onedst.get(g), out_dir, echo=echo)
        except Exception as exc:  # the grids are a side study: report, keep the tables
            errors.append(f"grid studies: {type(exc).__name__}: {exc}")
            echo(f"  FAILED grid studies: {exc}")
    wall = time.perf_counter() - t0
    summary = {"wall_s": round(wall, 1), "jobs": jobs, "errors": errors, "cases": len(results)}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=1))
    echo(f"study finished in {wall:.1f} s with {len(errors)} failure(s); tables in {out_dir}/")
    return summary


TABLE_COLUMNS = (
    "severity_percent",
    "length_mm",
    "fidelity",
    "rheology",
    "ffr",
    "ifr",
    "pd_pa",
    "dpr",
    "mean_dp_hyperaemia_mmhg",
    "peak_dp_hyperaemia_mmhg",
    "mean_dp_rest_mmhg",
    "peak_dp_rest_mmhg",
)


def table_rows(results: dict[Geometry, CaseResult]) -> list[dict[str, Any]]:
    """One row per geometry x fidelity x model, joining the rest and hyperaemia rows."""
    rows: list[dict[str, Any]] = []
    for (sev, length), res in sorted(results.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        by = {(r.condition, r.fidelity, r.rheology): r for r in res.indices}
        for fid, rh in dict.fromkeys((r.fidelity, r.rheology) for r in res.indices):
            rest = by.get((Condition.REST, fid, rh))
            hyp = by.get((Condition.HYPERAEMIA, fid, rh))
            rows.append(
                {
                    "severity_percent": sev,
                    "length_mm": length,
                    "fidelity": fid,
                    "rheology": rh,
                    "ffr": hyp.ffr if hyp else None,
                    "ifr": rest.ifr if rest else None,
                    "pd_pa": rest.pd_pa if rest else None,
                    "dpr": rest.dpr if rest else None,
                    "mean_dp_hyperaemia_mmhg": hyp.mean_pressure_drop_mmhg if hyp else None,
                    "peak_dp_hyperaemia_mmhg": hyp.peak_pressure_drop_mmhg if hyp else None,
                    "mean_dp_rest_mmhg": rest.mean_pressure_drop_mmhg if rest else None,
                    "peak_dp_rest_mmhg": rest.peak_pressure_drop_mmhg if rest else None,
                }
            )
    return rows


def _fmt(v: object) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.3f}" if abs(v) < 10 else f"{v:.2f}"
    return str(v)


def _write_csv_md(
    path_stem: Path, cols: tuple[str, ...], rows: list[dict[str, Any]], title: str
) -> None:
    with path_stem.with_suffix(".csv").open("w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(cols))
        wr.writeheader()
        wr.writerows(rows)
    lines = [f"# {title}", "", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_fmt(r[c]) for c in cols) + " |" for r in rows]
    path_stem.with_suffix(".md").write_text("\n".join(lines) + "\n")


def write_tables(
    results: dict[Geometry, CaseResult], onedst: dict[Geometry, OneDStage], out_dir: Path
) -> None:
    _write_csv_md(
        out_dir / "seed_table",
        TABLE_COLUMNS,
        table_rows(results),
        "Seed study: indices per severity x lesion length x fidelity x model",
    )
    cols = (
        "severity_percent",
        "length_mm",
        "outlet_pressure_rest_mmhg",
        "outlet_pressure_hyperaemia_mmhg",
        "inflow_rest_ml_s",
        "inflow_hyperaemia_ml_s",
    )
    rows: list[dict[str, Any]] = []
    for (sev, length), st in sorted(onedst.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        rest, hyp = st.traces[Condition.REST], st.traces[Condition.HYPERAEMIA]
        rows.append(
            {
                "severity_percent": sev,
                "length_mm": length,
                "outlet_pressure_rest_mmhg": float(np.mean(rest.p_outflow_pa)) * PA_TO_MMHG,
                "outlet_pressure_hyperaemia_mmhg": float(np.mean(hyp.p_outflow_pa)) * PA_TO_MMHG,
                "inflow_rest_ml_s": float(np.mean(rest.q_inflow_m3_s)) * 1e6,
                "inflow_hyperaemia_ml_s": float(np.mean(hyp.q_inflow_m3_s)) * 1e6,
            }
        )
    _write_csv_md(
        out_dir / "table2_outlet_pressure",
        cols,
        rows,
        "1D boundary values handed to the 2D model (cycle means; the paper's Table 2)",
    )
