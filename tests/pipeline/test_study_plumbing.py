"""Seed-study plumbing without the solvers: resume from stage files, tables, figures."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from research.seed_study import SeedStudy, run_study, tag
from tests.pipeline.synthetic_stages import axisym_stage, oned_stage


def test_resume_from_stage_files_writes_tables_and_figures(tmp_path: Path) -> None:
    study = SeedStudy(
        severities=(40.0, 70.0), lengths_mm=(10.0,), rheologies=("newtonian", "casson")
    )
    stages = tmp_path / "stages"
    stages.mkdir()
    for g in study.geometries():
        (stages / f"oned_{tag(*g)}.json").write_text(json.dumps(oned_stage().to_dict()))
        for m in study.rheologies:
            (stages / f"axisym_{tag(*g)}_{m}.json").write_text(
                json.dumps(axisym_stage(m).to_dict())
            )
    log: list[str] = []
    summary = run_study(study, tmp_path, jobs=1, echo=log.append, grid=False)
    assert "1D stages: 0 to run, 2 done" in log
    assert "2D stages: 0 to run" in log
    assert summary["errors"] == [] and summary["cases"] == 2
    with (tmp_path / "seed_table.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    # 2 geometries x (1D + 2 models)
    assert len(rows) == 6
    assert {(r["fidelity"], r["rheology"]) for r in rows} == {
        ("1d", "newtonian"),
        ("1d+2d", "newtonian"),
        ("1d+2d", "casson"),
    }
    assert all(r["ffr"] and r["ifr"] for r in rows)
    assert (tmp_path / "seed_table.md").read_text().count("\n|") >= 7
    assert (tmp_path / "table2_outlet_pressure.csv").exists()
    for fig in (
        "fig5_inflow",
        "fig8_ffr_vs_severity",
        "fig9_ifr_vs_severity",
        "fig10_lesion_length",
        "fig11_pressure_drop",
    ):
        assert (tmp_path / f"{fig}.png").stat().st_size > 1000
