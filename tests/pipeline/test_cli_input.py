"""`coroflow estimate` rejects bad input with one line naming the field, exit code != 0."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from cli.main import main
from solver.spec import EXAMPLE_CASE


def _run(args: list[str]):
    return CliRunner().invoke(main, args)


def _write(tmp_path: Path, data, name: str = "case.json") -> Path:
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else json.dumps(data))
    return p


def _one_line_error(result) -> str:
    assert result.exit_code != 0
    assert result.exception is None or isinstance(result.exception, SystemExit)
    lines = [ln for ln in result.output.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, result.output
    assert lines[0].startswith("error: ")
    return lines[0]


def test_unknown_field(tmp_path: Path) -> None:
    case = json.loads(json.dumps(EXAMPLE_CASE))
    case["lesion"]["colour"] = "red"
    line = _one_line_error(_run(["estimate", str(_write(tmp_path, case))]))
    assert "lesion.colour" in line and "unknown field" in line


@pytest.mark.parametrize("severity", [0.0, 100.0, 150.0, -5.0])
def test_out_of_range_severity(tmp_path: Path, severity: float) -> None:
    case = json.loads(json.dumps(EXAMPLE_CASE))
    case["lesion"]["severity_percent"] = severity
    line = _one_line_error(_run(["estimate", str(_write(tmp_path, case))]))
    assert "lesion.severity_percent" in line


def test_wrong_type_in_rheology(tmp_path: Path) -> None:
    case = json.loads(json.dumps(EXAMPLE_CASE))
    case["rheology"] = [{"model": "casson", "parameters": {"yield_stress_pa": "lots"}}]
    line = _one_line_error(_run(["estimate", str(_write(tmp_path, case))]))
    assert "rheology[0].parameters.yield_stress_pa" in line


def test_unreadable_file(tmp_path: Path) -> None:
    line = _one_line_error(_run(["estimate", str(tmp_path / "nope.json")]))
    assert "cannot read" in line and "nope.json" in line


def test_invalid_json(tmp_path: Path) -> None:
    line = _one_line_error(_run(["estimate", str(_write(tmp_path, "{lesion: 1"))]))
    assert "not valid JSON" in line and "line 1" in line


def test_missing_required_field(tmp_path: Path) -> None:
    line = _one_line_error(_run(["estimate", str(_write(tmp_path, {"fidelity": "1d"}))]))
    assert "lesion" in line and "required" in line.lower()
