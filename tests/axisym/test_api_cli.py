"""Public API on the coronary bench case (all four rheology models), divergence
reporting, and the CLI commands."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from cli.axisym import axisym_cli
from solver.axisym import (
    AxisymGeometry,
    AxisymSettings,
    SolverDivergedError,
    solve_steady,
)
from solver.geometry import StenosisProfile
from solver.rheology import default_model
from solver.units import PA_TO_MMHG


@pytest.fixture(scope="module")
def geom():
    # 70 % diameter stenosis, 10 mm lesion, 3 mm vessel; 5 D inlet, 10 D outlet
    prof = StenosisProfile(0.01, 1.5e-3, 1.5e-3, 0.7, 0.01, 0.005)
    return AxisymGeometry.from_stenosis(prof, 0.015, 0.03)


@pytest.fixture(scope="module")
def results(geom):
    q = 0.5e-6  # 0.5 ml/s: throat Re ~ 210
    return {
        name: solve_steady(geom, q, default_model(name), AxisymSettings(mesh_level=0))
        for name in ("newtonian", "power_law", "carreau_yasuda", "casson")
    }


def test_all_rheologies_converge_with_consistent_outputs(results, geom):
    dp_newt = results["newtonian"].pressure_drop_pa()
    for name, res in results.items():
        s = res.to_summary()
        json.dumps(s)
        assert s["rheology"] == name
        assert s["pressure_drop_mmhg"] == pytest.approx(s["pressure_drop_pa"] * PA_TO_MMHG)
        assert res.flow_check < 0.01
        # the section pressure at the outlet is the prescribed traction pressure (0)
        assert abs(res.pressure_at(geom.x_end_m)) < 1e-3 * res.pressure_drop_pa()
        # at the throat's shear rates (1e3-1e4 1/s) the blood models' viscosities are
        # within 8 % of the Newtonian 3.5 mPa s, and at throat Re ~210 most of the loss
        # is convective (separation), so the drops agree to 2 % (measured: power law
        # -0.48 %, Carreau-Yasuda +0.17 %, Casson +0.86 %)
        assert res.pressure_drop_pa() / dp_newt == pytest.approx(1.0, abs=0.02)
        # a jet separates downstream of the throat
        assert res.separation_x_m and res.separation_x_m[0] > geom.markers_m["throat"]
        assert res.n_elements > 0 and res.n_unknowns > res.n_elements
        assert res.snapshot.viscosity_pa_s.shape == res.snapshot.x_m.shape
    # and they order as their high-shear viscosities: power law (mu_inf 3.45 mPa s)
    # below Newtonian below Carreau-Yasuda below Casson
    drop = {name: res.pressure_drop_pa() for name, res in results.items()}
    assert drop["power_law"] < dp_newt < drop["carreau_yasuda"] < drop["casson"]
    # the Newtonian viscosity field is constant; Carreau-Yasuda's is not
    assert np.ptp(results["newtonian"].viscosity_field) == 0.0
    assert np.ptp(results["carreau_yasuda"].viscosity_field) > 1e-3


def test_divergence_is_reported_with_a_reason(geom):
    settings = AxisymSettings(mesh_level=0, max_newton_iterations=1)
    with pytest.raises(SolverDivergedError) as info:
        solve_steady(geom, 3.0e-6, default_model("newtonian"), settings)
    assert "Re" in info.value.reason


def test_cli_steady_prints_json():
    res = CliRunner().invoke(
        axisym_cli,
        ["steady", "--mesh-level", "0", "--flow-ml-s", "0.3", "--outlet-length-mm", "20"],
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    for key in (
        "pressure_drop_pa",
        "pressure_drop_mmhg",
        "peak_velocity_m_s",
        "n_elements",
        "wall_time_s",
        "reattachment_length_mm",
    ):
        assert key in out
    assert out["pressure_drop_pa"] > 0.0


def test_cli_rejects_bad_input():
    res = CliRunner().invoke(axisym_cli, ["steady", "--severity", "120"])
    assert res.exit_code != 0
    assert "--severity" in res.output


def test_transient_outputs_on_the_stenosis(geom):
    from solver.axisym import solve_transient

    period = 0.8
    t = np.linspace(0.0, period, 81)
    q = 0.4e-6 * (1.0 + 0.5 * np.sin(2 * np.pi * t / period))
    p_out = np.full_like(t, 10000.0)
    settings = AxisymSettings(mesh_level=0, time_steps_per_cycle=16, snapshots=4)
    tr = solve_transient(geom, t, q, p_out, default_model("carreau_yasuda"), settings)
    nt = tr.t_s.size
    assert nt == 16
    assert tr.axis_pressure_pa.shape == (nt, tr.axis_x_m.size)
    pa = tr.pressure_at(geom.markers_m["segment_start"])
    pd = tr.pressure_at(geom.markers_m["segment_end"])
    assert pa.shape == (nt,) and np.all(pa > pd)
    # the outlet section carries the prescribed pressure at every step
    np.testing.assert_allclose(
        tr.pressure_at(geom.x_end_m), 10000.0, atol=1e-3 * np.ptp(pa - pd) + 1.0
    )
    # the pressure drop follows the flow: larger at peak flow than at the minimum
    dp = pa - pd
    assert dp[np.argmax(tr.inlet_flow_m3_s)] > 2.0 * dp[np.argmin(tr.inlet_flow_m3_s)]
    assert tr.flow_check < 0.01
    assert len(tr.snapshots) == tr.wall_shear_stress_pa.shape[0] == 4
    assert tr.wall_shear_stress_pa.shape[1] == tr.wall_x_m.size
    json.dumps(tr.to_summary())
