"""The 1D stage's failure handling: Young-Tsai fallback, and CaseFailed with a reason."""

from __future__ import annotations

import pytest

import solver.oned
from solver.oned.errors import DivergedError, NotPeriodicError
from solver.pipeline import CaseFailed, run_oned_stage
from solver.spec import CaseSpec

CASE = CaseSpec.model_validate(
    {
        "lesion": {"severity_percent": 50.0},
        # one 1D solve per condition (the autoregulation search has its own tests)
        "patient": {"resting_autoregulation": False},
        "fidelity": "1d",
        "numerics": {"oned_points_per_segment": 10, "oned_periodic_tolerance_mmhg": 0.5},
    }
)


def test_profile_divergence_falls_back_to_young_tsai(monkeypatch) -> None:
    real = solver.oned.solve_network
    seen = []

    def choking(net, settings, stenoses=None, progress=None, stop=None):
        seen.append(settings.stenosis_model)
        if settings.stenosis_model == "profile":
            raise DivergedError("flow reached 0.95 of the wave speed (choked)")
        return real(net, settings, stenoses=stenoses, progress=progress, stop=stop)

    monkeypatch.setattr(solver.oned, "solve_network", choking)
    st = run_oned_stage(CASE)
    # rest and hyperaemia run in parallel: one or both try the profile, then both re-run
    assert seen[0] == "profile" and seen.count("young_tsai") == 2
    assert seen[-2:] == ["young_tsai", "young_tsai"]
    assert {s["stenosis_model"] for s in st.statistics.values()} == {"young_tsai"}
    assert any("Young-Tsai" in w and "choked" in w for w in st.warnings)


def test_not_periodic_is_case_failed_naming_the_numerics(monkeypatch) -> None:
    def never_periodic(net, settings, stenoses=None, progress=None, stop=None):
        raise NotPeriodicError("largest cycle-to-cycle change 0.8 mmHg after 30 cycles")

    monkeypatch.setattr(solver.oned, "solve_network", never_periodic)
    with pytest.raises(CaseFailed) as err:
        run_oned_stage(CASE)
    assert "numerics.oned_max_cycles" in err.value.reason
    assert "periodic" in err.value.reason


def test_divergence_of_both_lesion_models_is_case_failed(monkeypatch) -> None:
    def diverging(net, settings, stenoses=None, progress=None, stop=None):
        raise DivergedError("non-positive area")

    monkeypatch.setattr(solver.oned, "solve_network", diverging)
    with pytest.raises(CaseFailed, match="non-positive area"):
        run_oned_stage(CASE)
