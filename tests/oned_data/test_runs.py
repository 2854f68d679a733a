"""The benchmark and default networks run to a periodic state with physiological results.

Resolution: 5 mm cells (the solver default is 2 mm). Periodicity, mass balance and the
mean-flow balances checked here are properties of the converged cycle, not of the grid
(they hold at any resolution up to the viscous terms, which are resolved at 5 mm: the
tube properties vary over centimetres), so the coarse grid keeps the file's claims while
the whole module runs in well under a minute on one core.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from solver.oned import OneDSettings, apply_hyperaemia, solve_network
from solver.oned.network import CoronaryOutlet
from solver.oned.network_file import default_network, load_network, total_outlet_resistance
from solver.oned.waveforms import CardiacTiming
from solver.spec import DEFAULT_HYPERAEMIC_RESISTANCE_RATIO as RATIO
from solver.units import MMHG_TO_PA
from tests.oned_data.conftest import OPENBF_CASES

COARSE_M = 5e-3


def openbf_settings(case: str) -> OneDSettings:
    """openBF's own run settings from the file: cycle cap and convergence tolerance (mmHg)."""
    cfg = yaml.safe_load(OPENBF_CASES[case].read_text())["solver"]
    return OneDSettings(
        cell_size_m=COARSE_M,
        max_cycles=int(cfg["cycles"]),
        periodic_tolerance_mmhg=float(cfg["convergence_tolerance"]),
    )


@pytest.fixture(scope="module")
def runs(shared_networks):
    out = {}
    for case in ("cca", "uta", "ibif", "adan56", "matthys2007"):
        net = load_network(OPENBF_CASES[case])
        out[case] = (net, solve_network(net, openbf_settings(case)))
    return out


@pytest.mark.parametrize("case", ["cca", "uta", "ibif", "adan56", "matthys2007"])
def test_openbf_benchmark_reaches_periodic_state_within_openbf_settings(case, runs):
    """Within the file's own cycle cap and tolerance (openBF: 10 cycles, 1 mmHg; the
    Matthys 2007 in-vitro network: 100 cycles).

    Volume: in - out - stored change is zero to round-off; in - out alone is below 1 %,
    the storage change of a cycle periodic to 1 mmHg (compliance x 1 mmHg / stroke
    volume, e.g. 1.3 % at most for the UTA's Windkessel, less in practice)."""
    net, sol = runs[case]
    assert sol.converged
    assert sol.cycles_used <= yaml.safe_load(OPENBF_CASES[case].read_text())["solver"]["cycles"]
    assert sol.statistics["volume_conservation_error"] < 1e-8
    assert sol.mass_balance_error < 1e-2
    q_in = sol.mean(net.segments[0].name, 0.0, "flow")
    q_file = np.trapezoid(net.inlet.q_m3_s, net.inlet.t_s) / net.period_s
    assert q_in == pytest.approx(q_file, rel=1e-3)


@pytest.fixture(scope="module")
def tight_runs(shared_networks):
    """The small benchmarks run to a tighter periodic state (0.02 mmHg): at openBF's
    1 mmHg the Windkessels are still filling and the mean pressure is off by ~1 %."""
    settings = OneDSettings(cell_size_m=COARSE_M, max_cycles=40, periodic_tolerance_mmhg=0.02)
    out = {}
    for case in ("cca", "uta", "ibif"):
        net = load_network(OPENBF_CASES[case])
        out[case] = (net, solve_network(net, settings))
    return out


@pytest.mark.parametrize("case", ["cca", "uta", "ibif"])
def test_mean_pressure_is_mean_inflow_times_outlet_resistance(case, tight_runs):
    """Steady-flow balance of the periodic state: P_mean = Q_mean x R_total (parallel outlets).

    1 %: the only other mean pressure drop is the viscous one along the vessels,
    8 mu L Q / (pi r^4) x (A0/A)^2, ~0.7 % of the mean for the CCA and less for the
    wide aorta and iliacs. At the outlet end of the single-vessel cases it must be exact
    to the periodic tolerance (0.1 %)."""
    net, sol = tight_runs[case]
    assert sol.converged
    q = sol.mean(net.segments[0].name, 0.0, "flow")
    p = sol.mean(net.segments[0].name, 0.0, "pressure")
    assert p == pytest.approx(q * total_outlet_resistance(net), rel=0.01)
    if len(net.segments) == 1:
        seg = net.segments[0]
        assert sol.mean(seg.name, seg.length_m, "pressure") == pytest.approx(
            q * total_outlet_resistance(net), rel=1e-3
        )


# ------------------------------------------------------------------------ default network

SETTINGS = OneDSettings(cell_size_m=COARSE_M, periodic_tolerance_mmhg=0.5, max_cycles=20)


@pytest.fixture(scope="module")
def rest():
    net = default_network()
    return net, solve_network(net, SETTINGS)


@pytest.fixture(scope="module")
def hyperaemia(rest):
    net, _ = rest
    return solve_network(apply_hyperaemia(net, RATIO), SETTINGS)


def coronary_outflow(net, sol) -> np.ndarray:
    return sum(
        sol.sample(n, net.segment(n).length_m, "flow")
        for n, o in net.outlets.items()
        if isinstance(o, CoronaryOutlet)
    )


def test_aortic_pressure_is_the_prescribed_one(rest):
    net, sol = rest
    assert sol.converged
    p = sol.sample("ascending_aorta", 0.0, "pressure")
    assert p.max() == pytest.approx(net.inlet.systolic_pa, abs=0.5 * MMHG_TO_PA)
    assert p.min() == pytest.approx(net.inlet.diastolic_pa, abs=0.5 * MMHG_TO_PA)
    for name in ("left_main", "rca_proximal"):  # both ostia see the aortic-root pressure
        np.testing.assert_allclose(sol.sample(name, 0.0, "pressure"), p, atol=2 * MMHG_TO_PA)


def test_resting_coronary_flow_is_its_design_value_self_consistency(rest):
    """Self-consistency, not validation: the coronary beds are sized (solver.oned.
    coronary_params, SimVascular's recipe) to pass 4 % of the 5.6 L/min cardiac output,
    224 ml/min, at the design mean pressure, so the resting flow lies in LITERATURE.md's
    200-250 ml/min by construction. What this checks is that the bed sizing reaches the
    1D run (measured 230 ml/min: the mean aortic pressure of the run, 97.1 mmHg, is not
    exactly the design one) and that the coronary tree conserves mass."""
    net, sol = rest
    q_ml_min = coronary_outflow(net, sol).mean() * 6e7
    assert 200.0 <= q_ml_min <= 250.0
    # mass: ostial inflow = outlet outflow, to the volume the coronary segments may still
    # store in a cycle periodic to 0.5 mmHg, plus sampling (0.5 %)
    q_in = (sol.mean("left_main", 0.0, "flow") + sol.mean("rca_proximal", 0.0, "flow")) * 6e7
    assert q_in == pytest.approx(q_ml_min, rel=5e-3)


def test_left_coronary_flow_is_diastolic_dominant(rest):
    """Left coronary inflow is impeded in systole by the intramyocardial pressure: the
    normal diastolic-to-systolic mean velocity ratio of the proximal LAD exceeds 1.5
    (Ofili et al. 1993, J Am Coll Cardiol 21:308); the right coronary, under the lower
    right-ventricular pressure, is far less phasic."""
    net, sol = rest
    timing = CardiacTiming.from_heart_rate(net.inlet.heart_rate_bpm)
    dia = sol.t_s >= timing.valve_close_s
    ratio = {}
    for name in ("left_main", "lad_proximal", "rca_proximal"):
        q = sol.sample(name, 0.0, "flow")
        ratio[name] = q[dia].mean() / q[~dia].mean()
        frac = q[dia].sum() / q.sum()
        if name != "rca_proximal":
            assert ratio[name] > 1.5, (name, ratio[name])
            assert frac > dia.mean(), (name, frac)
    assert ratio["rca_proximal"] < ratio["left_main"]


def _poiseuille(seg, mu: float, n: int = 400) -> float:
    r = seg.r_prox_m + (seg.r_dist_m - seg.r_prox_m) * (np.arange(n) + 0.5) / n
    return float(np.sum(8 * mu / (math.pi * r**4)) * seg.length_m / n)


def _tree_resistance(net, name: str) -> float:
    seg = net.segment(name)
    kids = [s.name for s in net.segments if s.proximal_node == seg.distal_node]
    if kids:
        down = 1.0 / sum(1.0 / _tree_resistance(net, k) for k in kids)
    else:
        o = net.outlets[name]
        down = o.ra_pa_s_m3 + o.ram_pa_s_m3 + o.rv_pa_s_m3
    return _poiseuille(seg, net.blood.viscosity_pa_s) + down


def test_hyperaemia_raises_coronary_flow_by_the_unobstructed_tree_factor(rest, hyperaemia):
    """Expected factor: steady flow through the coronary tree (Poiseuille epicardial
    resistances in series/parallel with the outlet beds) at the same mean aortic
    pressure, with the beds' resistance x RATIO (0.33) vs x 1 -- a little below
    1 / RATIO because the epicardial arteries do not dilate. 5 %: the steady model
    omits convective and junction losses, which grow with the square of the flow."""
    net, sol_r = rest
    sol_h = hyperaemia
    ratio = coronary_outflow(net, sol_h).mean() / coronary_outflow(net, sol_r).mean()
    hyp = apply_hyperaemia(net, RATIO)

    def g(n):
        return 1 / _tree_resistance(n, "left_main") + 1 / _tree_resistance(n, "rca_proximal")

    expected = g(hyp) / g(net)
    assert 0.9 / RATIO < expected < 1 / RATIO
    assert ratio == pytest.approx(expected, rel=0.05)
    # at rest the same steady model gives the simulated mean flow (1 %)
    p_mean = sol_r.mean("ascending_aorta", 0.0, "pressure")
    assert coronary_outflow(net, sol_r).mean() == pytest.approx(p_mean * g(net), rel=0.01)


# Fournier et al. 2021, "Normal values of thermodilution-derived absolute coronary blood
# flow and microvascular resistance in humans", EuroIntervention 17:e309 (abstract):
# hyperaemic flow by continuous thermodilution in controls without identifiable coronary
# atherosclerosis, mean +/- SD. Whole heart: 20 controls with all three arteries measured.
# LAD: 25 controls (the whole-heart subset of 20 is used for the standard error, which
# is the conservative choice).
FOURNIER_WHOLE_HEART_ML_MIN = (668.0, 185.0, 20)
FOURNIER_LAD_ML_MIN = (293.0, 102.0, 20)
# Gallinoro et al. 2021, EuroIntervention, doi:10.4244/EIJ-D-20-01092 (abstract, as cited
# in docs/default-network.md): coronary flow reserve by continuous thermodilution in
# patients, mean +/- SD.
GALLINORO_CFR = (2.78, 0.91)


def _within_95ci_of_mean(value: float, mean_sd_n: tuple[float, float, int]) -> bool:
    mean, sd, n = mean_sd_n
    return abs(value - mean) <= 1.96 * sd / math.sqrt(n)


def test_calibration_default_hyperaemia_gives_fournier_whole_heart_mean(rest, hyperaemia):
    """Calibration check, not validation: the default hyperaemic ratio (0.33) was fitted
    so that the unobstructed whole-heart hyperaemic flow of the default network equals
    the mean measured by Fournier et al. 2021 (docs/default-network.md: 0.32 -> 697,
    0.33 -> 677, 0.34 -> 658 ml/min). It must stay inside the 95 % confidence interval
    of that mean (+/-1.96 SD/sqrt(n) = +/-81 ml/min), so a change of the network or of
    the solver that moves the calibration fails here (measured 676.6 ml/min at 5 mm
    cells, 677 at 2 mm). The old default 0.24 misses it (~910 ml/min)."""
    net, _ = rest
    whole_heart = coronary_outflow(net, hyperaemia).mean() * 6e7
    assert _within_95ci_of_mean(whole_heart, FOURNIER_WHOLE_HEART_ML_MIN), whole_heart


def test_default_hyperaemic_lad_flow_matches_fournier_lad_mean(rest, hyperaemia):
    """Validation with data the default was not fitted to: the proximal-LAD hyperaemic
    flow of the same controls (Fournier et al. 2021), which checks the network's
    left/right and LAD/LCx splits. Tolerance: the 95 % confidence interval of the mean,
    +/-1.96 SD/sqrt(n) = +/-45 ml/min (n = 20, the whole-heart subset: conservative).
    Measured 286 ml/min against 293 (docs/default-network.md)."""
    _net, _ = rest
    lad = hyperaemia.mean("lad_proximal", 0.0, "flow") * 6e7
    assert _within_95ci_of_mean(lad, FOURNIER_LAD_ML_MIN), lad


def test_default_coronary_flow_reserve_is_in_the_measured_range(rest, hyperaemia):
    """Validation with data the default was not fitted to: the whole-heart coronary flow
    reserve (hyperaemic over resting flow) against the thermodilution CFR of Gallinoro
    et al. 2021, 2.78 +/- 0.91. Tolerance one SD of that patient population (the model
    is one typical patient, so a band of the mean's confidence would be too narrow for
    its unknown n and too strict for a single subject). Measured 2.94. Weak evidence:
    the resting flow is a design value and the hyperaemic one is calibrated, so this
    mainly checks that the two choices agree with a third, independent measurement."""
    net, sol_r = rest
    cfr = coronary_outflow(net, hyperaemia).mean() / coronary_outflow(net, sol_r).mean()
    mean, sd = GALLINORO_CFR
    assert abs(cfr - mean) <= sd, cfr
