"""Unit tests of the GCI / observed-order functions (Celik et al. 2008) on
manufactured sequences phi(h) = phi0 + C h^p, where the answer is known exactly."""

from __future__ import annotations

import numpy as np
import pytest

from research import axisym_grid_study as gs


@pytest.mark.parametrize("p", [0.8, 1.0, 2.0, 3.0])
@pytest.mark.parametrize("ratios", [(2.0, 2.0), (1.5, 1.3333), (np.sqrt(2), 1.7)])
def test_observed_order_recovers_manufactured_order(p: float, ratios: tuple[float, float]) -> None:
    # For phi = phi0 + C h^p the Celik iteration is exact even for unequal ratios,
    # so the only error is the fixed-point tolerance (1e-12): assert to 1e-9.
    h1 = 0.01
    h = np.array([h1, h1 * ratios[0], h1 * ratios[0] * ratios[1]])
    phi0, c = 3.2, -0.7
    phi = phi0 + c * h**p
    order, ok = gs.observed_order(phi, h)
    assert ok
    assert order == pytest.approx(p, rel=1e-9)
    res = gs.gci(phi, h=h)
    assert res.extrapolated == pytest.approx(phi0, rel=1e-9)
    assert not res.oscillatory
    # the GCI is a 1.25-safety-factor bound on the fine-grid error
    assert abs(phi[0] - phi0) / abs(phi[0]) <= res.gci_fine21
    assert res.gci_fine21 == pytest.approx(1.25 * abs(phi[0] - phi0) / abs(phi[0]), rel=1e-6)
    assert res.asymptotic_ratio() == pytest.approx(1.0, rel=0.25)


def test_celik_2008_table_1_worked_example() -> None:
    # Celik et al. 2008, J Fluids Eng 130:078001, Table 1 (first column): N = 18000,
    # 8000, 4500 cells; phi = 6.063, 5.972, 5.863. Published: r21 = 1.5, r32 = 1.333,
    # p = 1.53, phi_ext21 = 6.1685, e_a21 = 1.5 %, e_ext21 = 1.7 %, GCI_fine21 = 2.2 %.
    # Tolerances: half a unit of the last published digit.
    res = gs.gci([6.063, 5.972, 5.863], [18000, 8000, 4500])
    assert res.r21 == pytest.approx(1.5, abs=5e-4)
    assert res.r32 == pytest.approx(1.333, abs=5e-4)
    assert res.order == pytest.approx(1.53, abs=5e-3)
    assert res.extrapolated == pytest.approx(6.1685, abs=5e-5)
    assert 100 * res.e_a21 == pytest.approx(1.5, abs=0.05)
    assert 100 * res.e_ext21 == pytest.approx(1.7, abs=0.05)
    assert 100 * res.gci_fine21 == pytest.approx(2.2, abs=0.05)


def test_oscillatory_convergence_is_flagged() -> None:
    h = [1.0, 2.0, 4.0]
    phi = [1.0 + 0.01, 1.0 - 0.04, 1.0 + 0.16]  # sign alternates, |eps| ratio 4 -> p = 2
    res = gs.gci(phi, h=h)
    assert res.oscillatory
    assert res.order == pytest.approx(2.0, rel=1e-9)


def test_invalid_inputs_raise() -> None:
    with pytest.raises(ValueError, match="h1 < h2 < h3"):
        gs.observed_order([1, 2, 3], [2.0, 1.0, 3.0])
    with pytest.raises(ValueError, match="identical"):
        gs.observed_order([1.0, 1.0, 2.0], [1.0, 2.0, 4.0])
    with pytest.raises(ValueError, match="n_cells"):
        gs.representative_size(0)


def test_representative_size_and_errors() -> None:
    assert gs.representative_size(400, area=4.0) == pytest.approx(0.1)
    assert gs.representative_size(1000, dim=3) == pytest.approx(0.1)
    assert gs.relative_errors([1.1, 1.01, 1.0]) == pytest.approx([0.1, 0.01, 0.0])


def test_pick_level_is_coarsest_stable_level() -> None:
    levels = [0, 1, 2, 3, 4]
    # changes under refinement: 10 %, 3 %, 0.5 %, 0.1 %
    v = [100.0]
    for ch in (0.10, 0.03, 0.005, 0.001):
        v.append(v[-1] / (1 + ch))
    assert gs.pick_level(levels, v, 0.01) == 2
    assert gs.pick_level(levels, v, 0.05) == 1
    assert gs.pick_level(levels, v, 1e-4) == 4
    # a non-monotone history: level 0 close by chance but level 1 not -> level 2
    assert gs.pick_level([0, 1, 2, 3], [100.0, 99.5, 106.0, 106.2], 0.01) == 2


def test_study_from_levels_and_table() -> None:
    # manufactured second-order pressure drop and peak velocity on a sqrt(2) ladder
    levels = []
    for lv in range(4):
        n = int(1000 * 2**lv)
        h = n**-0.5
        levels.append(
            gs.LevelResult(
                level=lv,
                n_elements=n,
                n_unknowns=5 * n,
                pressure_drop_pa=500.0 * (1 + 80.0 * h**2),
                peak_velocity_m_s=1.2 * (1 - 10.0 * h**2),
                wall_time_s=0.1 * n / 1000,
            )
        )
    study = gs.study_from_levels(levels[::-1], tolerance=0.01)  # any order in
    assert [lr.level for lr in study.levels] == [0, 1, 2, 3]
    assert study.pressure_drop_gci is not None
    assert study.pressure_drop_gci.order == pytest.approx(2.0, rel=1e-6)
    assert study.peak_velocity_gci.order == pytest.approx(2.0, rel=1e-6)
    assert study.pressure_drop_error[-1] == 0.0
    # 80 h^2 = 8, 4, 2, 1 %: changes 3.8, 1.96, 0.99 % -> level 2 is the first under 1 %
    assert study.recommended_level == 2
    text = study.table()
    assert "observed order p = 2.00" in text and "recommended level: 2" in text
    assert study.to_dict()["recommended_level"] == 2


def test_run_grid_study_drives_the_solver(monkeypatch) -> None:
    import solver.axisym as ax

    calls = []

    class FakeResult:
        def __init__(self, level: int) -> None:
            self.n_elements = 1000 * 2**level
            self.n_unknowns = 4 * self.n_elements
            h = self.n_elements**-0.5
            self.pressure_drop_pa = 100.0 + 3000.0 * h**2
            self.peak_velocity_m_s = 1.0 - 50.0 * h**2
            self.wall_time_s = 0.01

        def pressure_at(self, x: float) -> float:
            return -x * self.pressure_drop_pa

    class FakeSettings:
        def __init__(self, mesh_level: int) -> None:
            self.mesh_level = mesh_level

    def fake_solve(geom, q, model, settings):
        calls.append(settings.mesh_level)
        return FakeResult(settings.mesh_level)

    monkeypatch.setattr(ax, "solve_steady", fake_solve, raising=False)
    monkeypatch.setattr(ax, "AxisymSettings", FakeSettings, raising=False)
    study = gs.run_grid_study(object(), 1e-6, object(), levels=(2, 0, 1))
    assert calls == [0, 1, 2]
    assert study.pressure_drop_gci.order == pytest.approx(2.0, rel=1e-6)
    sec = gs.run_grid_study(
        object(), 1e-6, object(), levels=(0, 1, 2), pressure_sections_m=(0.0, 2.0)
    )
    assert sec.levels[0].pressure_drop_pa == pytest.approx(2 * study.levels[0].pressure_drop_pa)
    with pytest.raises(ValueError, match="three"):
        gs.run_grid_study(object(), 1e-6, object(), levels=(0, 1))


def test_plot_grid_study_writes_png(tmp_path) -> None:
    levels = [
        gs.LevelResult(lv, 1000 * 2**lv, 4000 * 2**lv, 100 + 10 / 2**lv, 1 - 0.1 / 2**lv, 0.1)
        for lv in range(3)
    ]
    path = tmp_path / "grid.png"
    gs.plot_grid_study(gs.study_from_levels(levels), str(path))
    assert path.stat().st_size > 1000


def test_run_grid_study_names_the_failing_level(monkeypatch) -> None:
    import solver.axisym as ax

    class FakeSettings:
        def __init__(self, mesh_level: int) -> None:
            self.mesh_level = mesh_level

    def failing(geom, q, model, settings):
        raise ax.SolverDivergedError("Newton did not converge; try a smaller flow step")

    monkeypatch.setattr(ax, "solve_steady", failing)
    monkeypatch.setattr(ax, "AxisymSettings", FakeSettings)
    with pytest.raises(RuntimeError, match="mesh level 0: Newton did not converge"):
        gs.run_grid_study(object(), 1e-6, object(), levels=(0, 1, 2))
