"""Exit codes of ``coroflow estimate`` (the console script, in a subprocess): 1 when the
solver cannot compute the case, 2 for invalid input, each with a one-line reason on
stderr and nothing on stdout under ``--json``."""

from __future__ import annotations

import json

import pytest

from tests.service_paths.procs import embedded_env, run_cli

pytestmark = pytest.mark.timeout(240)

LESION = {"vessel": "lad_proximal", "severity_percent": 70.0, "length_mm": 10.0}


def estimate(tmp_path, body: dict):
    case = tmp_path / "case.json"
    case.write_text(json.dumps(body))
    return run_cli(
        ["estimate", "--json", "--no-figures", str(case)],
        tmp_path,
        embedded_env(tmp_path),
        timeout_s=180,
    )


def test_a_case_the_solver_cannot_compute_exits_1_with_the_reason(tmp_path):
    """One cardiac cycle cannot meet a 0.01 mmHg periodicity tolerance: the 1D model
    reports it is not periodic, a legitimate solver failure (CaseFailed)."""
    res = estimate(
        tmp_path,
        {
            "lesion": LESION,
            "fidelity": "1d",
            "numerics": {"oned_max_cycles": 1, "oned_periodic_tolerance_mmhg": 0.01},
        },
    )
    assert res.returncode == 1, (res.returncode, res.stdout, res.stderr)
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("error: the case could not be computed: ")
    assert "periodic" in lines[0] and "numerics.oned_max_cycles" in lines[0]


@pytest.mark.parametrize(
    ("lesion", "field"),
    [
        ({**LESION, "severity_percent": 120.0}, "lesion.severity_percent"),  # schema bound
        ({**LESION, "length_mm": 60.0}, "lesion.length_mm"),  # longer than its segment
    ],
)
def test_invalid_input_exits_2_naming_the_field(tmp_path, lesion, field):
    res = estimate(tmp_path, {"lesion": lesion, "fidelity": "1d"})
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    assert res.stdout == ""
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {field}: "), res.stderr
