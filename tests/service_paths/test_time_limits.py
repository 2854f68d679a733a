"""Soft and hard task time limits on a real worker (``coroflow serve`` on the embedded
defaults, its worker with COROFLOW_TASK_SOFT_TIME_LIMIT_S=10 and
COROFLOW_TASK_TIME_LIMIT_S=20, the smallest the settings accept).

- a 1D stage that would run for minutes is killed at the hard limit and the case
  fails naming it (the worker's parent process marks it);
- a 2D stage over the soft limit is stopped by it and the case fails naming it (this
  case runs on the same worker after the kill: the pool replaced the killed process);
- the soft limit does not stop the 1D stage (issue 10 item 9): strict xfail.
"""

from __future__ import annotations

import time

import pytest

from tests.service_paths.procs import Service, serve

pytestmark = pytest.mark.timeout(300)

SOFT_S, HARD_S = 10, 20

# 300 points per segment and a 0.01 mmHg periodicity tolerance over up to 40 cycles:
# minutes of 1D work (more than 280 s measured), far beyond both limits.
SLOW_1D = {
    "lesion": {"vessel": "lad_proximal", "severity_percent": 70.0, "length_mm": 10.0},
    "fidelity": "1d",
    "numerics": {
        "oned_points_per_segment": 300,
        "oned_max_cycles": 40,
        "oned_periodic_tolerance_mmhg": 0.01,
    },
}

# A quick 1D stage (about 5 s), then a 2D stage of well over 10 s (finest mesh,
# three transient cycles; one-way coupling, so the 2D stage runs no 1D network).
SLOW_2D = {
    "lesion": {"vessel": "lad_proximal", "severity_percent": 50.0, "length_mm": 10.0},
    "fidelity": "1d+2d",
    "numerics": {
        "oned_points_per_segment": 10,
        "oned_periodic_tolerance_mmhg": 5.0,
        "axisym_mesh_level": 4,
        "axisym_cycles": 3,
        "axisym_mode": "transient",
        "coupling": "one_way",
    },
}


@pytest.fixture(scope="module")
def limited(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("limits")
    with serve(tmp, task_soft_time_limit_s=str(SOFT_S), task_time_limit_s=str(HARD_S)) as svc:
        yield svc


def run_case(svc: Service, body: dict, timeout_s: float) -> tuple[dict, float]:
    """Submit, wait for the end; (final status resource, seconds from submission)."""
    with svc.client() as c:
        r = c.post("/v1/cases", json=body)
    assert r.status_code == 202, r.text
    t0 = time.monotonic()
    final = svc.wait_for(r.json()["id"], timeout_s)[-1]
    return final, time.monotonic() - t0


@pytest.fixture(scope="module")
def slow_1d(limited):
    """The slow 1D case, run once for the two tests that read its outcome."""
    return run_case(limited, SLOW_1D, timeout_s=HARD_S + 60)


def test_the_hard_limit_kills_a_1d_stage_and_the_case_fails_naming_it(limited, slow_1d):
    final, elapsed = slow_1d
    assert final["status"] == "failed", f"{final}\n{limited.tail()}"
    assert final["stage"] == "oned"
    assert final["error"] == f"coroflow.oned: hard time limit of {HARD_S} s exceeded"
    assert elapsed >= HARD_S  # the kill, not an earlier failure
    with limited.client() as c:
        assert c.get(f"/v1/cases/{final['id']}/result").status_code == 409


@pytest.mark.xfail(
    strict=True,
    reason=(
        "issue 10 item 9: the soft time limit does not stop the 1D stage: the worker "
        "logs 'Soft time limit (10s) exceeded' and the stage runs on until the hard "
        "kill at 20 s"
    ),
)
def test_the_soft_limit_stops_a_1d_stage(limited, slow_1d):
    final, elapsed = slow_1d
    assert final["error"] == f"oned: time limit of {SOFT_S} s exceeded", final
    assert elapsed < HARD_S


def test_the_soft_limit_stops_a_2d_stage_and_the_case_fails_naming_it(limited):
    final, elapsed = run_case(limited, SLOW_2D, timeout_s=SOFT_S + HARD_S + 60)
    assert final["status"] == "failed", f"{final}\n{limited.tail()}"
    assert final["stage"] == "axisym:newtonian"
    assert final["error"] == f"axisym:newtonian: time limit of {SOFT_S} s exceeded"
    with limited.client() as c:
        assert c.get(f"/v1/cases/{final['id']}/result").status_code == 409
