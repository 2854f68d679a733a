"""Two-way 1D-2D coupling: the 2D lesion loss fed back to the 1D network."""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver.axisym import AxisymGeometry
from solver.geometry import StenosisProfile
from solver.pipeline import (
    assemble_result,
    run_axisym_stage,
    run_from_stages,
    run_lesion_stage,
    run_oned_stage,
    run_two_way_stage,
)
from solver.pipeline.lesion_loss import excess_inertance, fit_excess_loss, reference_resistance
from solver.spec import CaseSpec
from solver.units import PA_TO_MMHG


def test_fit_recovers_a_quadratic_excess_loss() -> None:
    """dp = r_ref Q + a Q + b Q^2 exactly: the fit returns a and b (round-off)."""
    q = np.array([0.5e-6, 1.2e-6, 2.0e-6, 3.1e-6])
    r_ref, a, b = 3.0e7, 2.0e8, 5.0e14
    fa, fb, resid = fit_excess_loss(q, r_ref * q + a * q + b * q * q, r_ref)
    assert fa == pytest.approx(a, rel=1e-9) and fb == pytest.approx(b, rel=1e-9)
    assert resid < 1e-9 * (b * q[-1] ** 2)
    # a loss below the reference tube's cannot be a negative resistance: a, b >= 0
    fa, fb, _ = fit_excess_loss(q, 0.5 * r_ref * q, r_ref)
    assert fa == 0.0 and fb == 0.0


def test_reference_resistance_and_excess_inertance() -> None:
    r, length, mu, rho = 1.5e-3, 0.03, 3.5e-3, 1060.0
    tube = AxisymGeometry.from_polyline([0.0, length], [r, r])
    expected = 8 * mu * length / (math.pi * r**4)  # Hagen-Poiseuille
    assert reference_resistance(tube, 0.0, length, (0.01, 0.02), mu) == pytest.approx(
        expected, rel=1e-6
    )
    healthy = StenosisProfile(length, r, r, 0.0, 0.01, 0.015)
    narrowed = StenosisProfile(length, r, r, 0.5, 0.01, 0.015)
    assert excess_inertance(healthy, rho) == pytest.approx(0.0, abs=1e-6)
    # 50 % diameter: the lumen area falls to 1/4 at the throat, so 1/A - 1/A_ref > 0
    assert excess_inertance(narrowed, rho) > 0.5 * rho * 0.01 / (math.pi * r**2)


CASE = {
    "lesion": {"severity_percent": 70.0},
    "fidelity": "1d+2d",
    "numerics": {"oned_points_per_segment": 12, "oned_periodic_tolerance_mmhg": 0.5},
}


def _case(coupling: str, points: int) -> CaseSpec:
    numerics = {**CASE["numerics"], "coupling": coupling, "oned_points_per_segment": points}
    return CaseSpec.model_validate({**CASE, "numerics": numerics})


def _run(coupling: str, points: int):
    case = _case(coupling, points)
    oned = run_oned_stage(case)
    ax = run_axisym_stage(case, oned, "newtonian")
    return oned, ax, assemble_result(case, oned, [ax])


@pytest.fixture(scope="module")
def both_couplings():
    """One way through run_axisym_stage; two way stage by stage, keeping the re-run."""
    one_way = _run("one_way", 12)
    case = _case("two_way", 12)
    oned = run_oned_stage(case)
    lesion = run_lesion_stage(case, oned, "newtonian")
    rerun = run_two_way_stage(case, oned, lesion)
    ax = run_from_stages(case, oned, "newtonian", lesion, rerun)
    return {
        "one_way": one_way,
        "two_way": (oned, ax, assemble_result(case, oned, [ax])),
        "rerun": rerun,
    }


def _mean(tr, name):
    return float(np.mean(getattr(tr, name))) * PA_TO_MMHG


def test_two_way_makes_the_2d_pa_match_the_network(both_couplings) -> None:
    """One way, the 2D Pa (1D outlet pressure + 2D loss) is off the 1D Pa by the loss
    difference of the two lesion models. Two way, the 1D network re-run with the 2D
    loss has the same loss, so the 2D Pa matches the re-run's 1D Pa. Tolerance 1 mmHg:
    the a Q + b Q^2 fit (rms ~0.1 mmHg), the extrapolation above throat Re 1500 and the
    inertance, which the steady curves carry differently, over a cycle of ~100 mmHg."""
    oned1, ax1, _ = both_couplings["one_way"]
    _, ax2, res2 = both_couplings["two_way"]
    rerun = both_couplings["rerun"].oned
    st = ax2.statistics["hyperaemia"]
    assert (
        st["coupling"] == "two_way" and st["oned_rerun"]["hyperaemia"]["stenosis_model"] == "lumped"
    )
    for cond in ("rest", "hyperaemia"):
        one_way_gap = _mean(ax1.traces[cond], "p_a_pa") - _mean(oned1.traces[cond], "p_a_pa")
        pa_2d = _mean(ax2.traces[cond], "p_a_pa")
        pa_rerun = _mean(rerun.traces[cond], "p_a_pa")
        # the 2D traces are driven by the re-run's flow, and their Pa is the re-run's Pa
        np.testing.assert_array_equal(
            ax2.traces[cond].q_lesion_m3_s, rerun.traces[cond].q_inflow_m3_s
        )
        assert abs(pa_2d - pa_rerun) < 1.0, (cond, pa_2d, pa_rerun)
        if cond == "hyperaemia":
            assert abs(one_way_gap) > 3.0  # the one-way inconsistency this removes
    assert not any("one way" in w for w in res2.warnings)


def test_two_way_flow_does_not_depend_on_the_1d_lesion_resolution(both_couplings) -> None:
    """One way, the lesion flow is that of the 1D area-profile model and moves with its
    resolution of the lesion (12 vs 30 points per segment: 3.10 vs 2.47 ml/s at
    hyperaemia, measured). Two way, the lesion is the 2D model's lumped law and the flow
    barely moves (2.8395 vs 2.8397 ml/s). Tolerance 1 %: the 1D grid still changes the
    friction of the rest of the tree."""
    _, ax1, _ = both_couplings["one_way"]
    _, ax2, _ = both_couplings["two_way"]
    _, ax1_fine, _ = _run("one_way", 30)
    _, ax2_fine, _ = _run("two_way", 30)

    def q(ax):
        return float(np.mean(ax.traces["hyperaemia"].q_lesion_m3_s))

    assert abs(q(ax1) / q(ax1_fine) - 1.0) > 0.05
    assert q(ax2) == pytest.approx(q(ax2_fine), rel=0.01)
    st = ax2.statistics["hyperaemia"]
    assert st["hyperaemic_flow_two_way_ml_s"] == pytest.approx(q(ax2) * 1e6, rel=1e-9)
    assert st["lumped_fit_rms_mmhg"] < 0.5
