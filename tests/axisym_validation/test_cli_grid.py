"""``coroflow axisym grid-study`` wiring: options, table, JSON and figure outputs.

The solver is replaced by a manufactured second-order sequence so the test checks
the command (the GCI arithmetic is tested in test_grid_study.py and the solver in
the validation tests)."""

from __future__ import annotations

import json

from click.testing import CliRunner

from cli.main import main as coroflow


class _FakeResult:
    def __init__(self, level: int) -> None:
        self.n_elements = 1000 * 2**level
        self.n_unknowns = 5 * self.n_elements
        h2 = 1.0 / self.n_elements
        self._dp = 3500.0 * (1 + 20.0 * h2)
        self.peak_velocity_m_s = 2.9 * (1 - 5.0 * h2)
        self.wall_time_s = 0.01

    def pressure_at(self, x: float) -> float:
        return -x * self._dp  # linear: p(a) - p(b) = (b - a) dp


def _patch(monkeypatch) -> list:
    import solver.axisym as ax

    seen = []

    def fake_solve(geom, q, model, settings):
        seen.append((settings.mesh_level, settings.density_kg_m3, model.name, q))
        return _FakeResult(settings.mesh_level)

    monkeypatch.setattr(ax, "solve_steady", fake_solve)
    return seen


def test_grid_study_command_outputs(monkeypatch, tmp_path) -> None:
    seen = _patch(monkeypatch)
    js, png = tmp_path / "g.json", tmp_path / "g.png"
    res = CliRunner().invoke(
        coroflow,
        [
            "axisym",
            "grid-study",
            "--levels",
            "2,0,1",
            "--rheology",
            "casson",
            "--flow-ml-s",
            "2",
            "--json",
            str(js),
            "--plot",
            str(png),
        ],
    )
    assert res.exit_code == 0, res.output
    assert [s[0] for s in seen] == [0, 1, 2]
    assert {s[2] for s in seen} == {"casson"} and seen[0][3] == 2e-6
    assert "observed order p = 2.00" in res.output and "recommended level: 0" in res.output
    data = json.loads(js.read_text())
    assert [lv["level"] for lv in data["levels"]] == [0, 1, 2]
    assert png.stat().st_size > 1000


def test_grid_study_fda_case_uses_the_fda_fluid(monkeypatch) -> None:
    seen = _patch(monkeypatch)
    res = CliRunner().invoke(coroflow, ["axisym", "grid-study", "--case", "fda"])
    assert res.exit_code == 0, res.output
    assert {s[1] for s in seen} == {1056.0} and {s[2] for s in seen} == {"newtonian"}


def test_grid_study_rejects_fewer_than_three_levels() -> None:
    res = CliRunner().invoke(coroflow, ["axisym", "grid-study", "--levels", "0,1"])
    assert res.exit_code != 0
    assert "at least three mesh levels" in res.output
