"""Coronary bench lesion (70 % diameter, 10 mm, 3 mm vessel, 1.5 ml/s), steady:
Newtonian and Carreau-Yasuda against an OpenFOAM peer run of the identical case.

Reference: ``data/openfoam_stenosis70.json`` (OpenFOAM v1912 simpleFoam, its
BirdCarreau model with solver.rheology's Carreau-Yasuda defaults), made by
``bench/bench_axisym_openfoam.py stenosis``. This checks the generalized-Newtonian
coupling in a separated stenotic flow, beyond the pipe-flow analytic tests.
Mesh level 0 (3408 elements, ~3 s per solve): its pressure drop is within 0.2 % of
level 3 (bench/RESULTS.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from research.axisym_validation_cases import stenosis_case
from solver.axisym import AxisymSettings, solve_steady
from solver.rheology import default_model

PEER = json.loads((Path(__file__).parent / "data" / "openfoam_stenosis70.json").read_text())
RUNS = {r["rheology"]: r for r in PEER["runs"]}
FLOW = PEER["case"]["flow_m3_s"]


@pytest.fixture(scope="module")
def solutions():
    case = stenosis_case(70.0, 10.0, 3.0)
    out = {}
    for name in RUNS:
        res = solve_steady(case.geometry, FLOW, default_model(name), AxisymSettings(mesh_level=0))
        dp = float(res.pressure_at(case.upstream_section_m)) - float(
            res.pressure_at(case.downstream_section_m)
        )
        out[name] = (res, dp)
    return out


@pytest.mark.parametrize("name", sorted(RUNS))
def test_pressure_drop_and_separation_match_peer(solutions, name: str) -> None:
    res, dp = solutions[name]
    peer = RUNS[name]
    # 2 %: the peer's coarse mesh differs from its 4x finer one by ~0.3 % on the
    # Varghese case, its section average is a cell column, and our level 0 is 0.2 %
    # from our finest; measured difference ~1 %.
    assert dp == pytest.approx(peer["pressure_drop_pa"], rel=0.02)
    assert res.separation_x_m[0] == pytest.approx(peer["separation_x_m"], abs=1e-4)
    assert res.peak_velocity_m_s == pytest.approx(peer["peak_velocity_m_s"], rel=0.02)


def test_non_newtonian_effect_matches_peer(solutions) -> None:
    # The Carreau-Yasuda / Newtonian pressure-drop ratio: both solvers give ~ -0.6 %
    # (thinner than 3.5 mPa s at throat shear rates, thicker only in slow regions).
    # Tolerance 0.3 percentage points, a tenth of the pressure-drop tolerance,
    # since common discretisation errors cancel in the ratio.
    ours = solutions["carreau_yasuda"][1] / solutions["newtonian"][1] - 1.0
    peer = RUNS["carreau_yasuda"]["pressure_drop_pa"] / RUNS["newtonian"]["pressure_drop_pa"] - 1.0
    assert ours == pytest.approx(peer, abs=0.003)
