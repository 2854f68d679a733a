"""The pipeline end to end on the real 1D and 2D solvers, at coarse numerics.

Cost control (this file's budget ~3 min on 2 cores): the 1D cases use 10 points per
segment and a 0.5 mmHg periodicity tolerance (~3 s per 1D run instead of ~25 s), the
2D case the coarsest mesh (level 0) and one rheology; results are computed once per
module. Severities stay at or below 60 % so that the 1D area-profile model (not its
Young-Tsai fallback) runs throughout.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cli.main import main
from solver.indices import FFR_CUTOFF, IFR_CUTOFF
from solver.pipeline import (
    run_case,
)
from solver.spec import CaseSpec

REPO = Path(__file__).resolve().parents[2]


COARSE_1D = {"oned_points_per_segment": 10, "oned_periodic_tolerance_mmhg": 0.5}
SEVERITIES = (30.0, 45.0, 60.0)


def _case(severity: float, fidelity: str = "1d", **numerics) -> CaseSpec:
    return CaseSpec.model_validate(
        {
            "lesion": {"severity_percent": severity, "length_mm": 10.0},
            "fidelity": fidelity,
            "numerics": {**COARSE_1D, **numerics},
        }
    )


@pytest.fixture(scope="module")
def oned_results() -> dict:
    return {s: run_case(_case(s)) for s in SEVERITIES}


def _row(res, cond: str, fid: str = "1d", rh: str = "newtonian"):
    (row,) = [r for r in res.indices if (r.condition, r.fidelity, r.rheology) == (cond, fid, rh)]
    return row


def test_fidelity_1d_gives_1d_rows_only(oned_results) -> None:
    res = oned_results[SEVERITIES[-1]]
    assert {(r.condition, r.fidelity) for r in res.indices} == {
        ("rest", "1d"),
        ("hyperaemia", "1d"),
    }
    rest, hyp = _row(res, "rest"), _row(res, "hyperaemia")
    assert 0.0 < hyp.ffr < 1.0 and 0.0 < rest.ifr < 1.0
    # hyperaemia raises the flow and so the loss: FFR below the resting whole-cycle Pd/Pa
    assert hyp.mean_flow_ml_s > rest.mean_flow_ml_s > 0.0
    assert hyp.ffr < rest.pd_pa
    assert hyp.mean_pressure_drop_mmhg > rest.mean_pressure_drop_mmhg > 0.0
    assert hyp.classification == FFR_CUTOFF.label(hyp.ffr)
    assert rest.classification == IFR_CUTOFF.label(rest.ifr)
    locs = {(w.condition, w.location) for w in res.waveforms}
    assert ("rest", "aortic_root") in locs and ("hyperaemia", "lesion_distal") in locs


def test_indices_fall_with_severity(oned_results) -> None:
    sev = sorted(oned_results)
    ffr = [_row(oned_results[s], "hyperaemia").ffr for s in sev]
    ifr = [_row(oned_results[s], "rest").ifr for s in sev]
    dp = [_row(oned_results[s], "hyperaemia").mean_pressure_drop_mmhg for s in sev]
    assert ffr[0] > ffr[1] > ffr[2]
    assert ifr[0] > ifr[1] > ifr[2]
    assert dp[0] < dp[1] < dp[2]


def test_cli_estimate_writes_outputs(tmp_path: Path) -> None:
    out = tmp_path / "out"
    case = tmp_path / "case.json"
    case.write_text(_case(50.0).model_dump_json())
    res = CliRunner().invoke(main, ["estimate", str(case), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "FFR" in res.output and "hyperaemia" in res.output
    data = json.loads((out / "result.json").read_text())
    assert {r["fidelity"] for r in data["indices"]} == {"1d"}
    for name in ("waveforms.csv", "pressures.png"):
        assert (out / name).stat().st_size > 0
    rows = (out / "waveforms.csv").read_text().splitlines()
    # the API's layout (one sample a row): every waveform of both conditions
    assert rows[0] == "condition,rheology,fidelity,location,quantity,unit,t_s,value"
    n_samples = sum(len(w["t_s"]) for w in data["waveforms"])
    assert len(rows) == 1 + n_samples and {r.split(",")[0] for r in rows[1:]} == {
        "rest",
        "hyperaemia",
    }
    js = CliRunner().invoke(main, ["estimate", str(case), "--json"])
    assert js.exit_code == 0
    parsed = json.loads(js.output)
    assert np.isclose(
        [r["ffr"] for r in parsed["indices"] if r["condition"] == "hyperaemia"][0],
        [r["ffr"] for r in data["indices"] if r["condition"] == "hyperaemia"][0],
    )
