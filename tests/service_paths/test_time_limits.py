"""Soft and hard task time limits on a real worker (``coroflow serve`` on the embedded
defaults, its worker with COROFLOW_TASK_SOFT_TIME_LIMIT_S=10 and
COROFLOW_TASK_TIME_LIMIT_S=20, the smallest the settings accept).

- the soft limit stops a 1D stage that would run for minutes (issue 10 item 9): the
  limit arrives as an exception in the task's thread while the 1D stage waits for its
  two solver threads; the stage sets its stop flag (solver/stop.py), both threads stop
  within a batch of macro steps, and the case fails naming the soft limit well before
  the hard one;
- a 2D stage over the soft limit is stopped by it and the case fails naming it;
- the hard limit kills a task that does not stop at the soft limit, and the case fails
  naming it (the worker's parent process marks it); the pool replaces the killed
  process, so the cases after it run.

No real stage ignores the soft limit any more, so the hard-limit case runs a stand-in:
the worker is started with a ``sitecustomize`` (on PYTHONPATH) that replaces
``solver.pipeline.run_oned_stage`` for the cases with STUCK_POINTS points per segment
only, by a stage that sleeps and swallows SoftTimeLimitExceeded, never checking a stop
flag: what a stage stuck in C code, a hung call or a loop without a check would do.
That proves the last line of defence (the parent's SIGKILL at the hard limit and its
failure reason) still works; it says nothing about the solver, which the first two
tests cover.
"""

from __future__ import annotations

import os
import re
import time

import pytest

from tests.service_paths.procs import Service, serve

pytestmark = pytest.mark.timeout(300)

SOFT_S, HARD_S = 10, 20

# 300 points per segment and a 0.01 mmHg periodicity tolerance over up to 40 cycles:
# minutes of 1D work (more than 280 s measured; ~50 s a cycle), far beyond both limits.
SLOW_1D = {
    "lesion": {"vessel": "lad_proximal", "severity_percent": 70.0, "length_mm": 10.0},
    "fidelity": "1d",
    "numerics": {
        "oned_points_per_segment": 300,
        "oned_max_cycles": 40,
        "oned_periodic_tolerance_mmhg": 0.01,
    },
}

STUCK_POINTS = 299
"""Cases with this many 1D points per segment run the stuck stand-in stage."""

STUCK_1D = {**SLOW_1D, "numerics": {**SLOW_1D["numerics"], "oned_points_per_segment": STUCK_POINTS}}

QUICK_1D = {
    "lesion": {"vessel": "lad_proximal", "severity_percent": 50.0, "length_mm": 10.0},
    "fidelity": "1d",
    "numerics": {"oned_points_per_segment": 10, "oned_periodic_tolerance_mmhg": 5.0},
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

STUCK_SITE = f'''"""Test stand-in of tests/service_paths/test_time_limits.py (see its docstring)."""
import time

import solver.pipeline as _pipeline

_real = _pipeline.run_oned_stage


def run_oned_stage(case, *args, **kwargs):
    if case.numerics.oned_points_per_segment != {STUCK_POINTS}:
        return _real(case, *args, **kwargs)
    from celery.exceptions import SoftTimeLimitExceeded

    while True:  # never checks a stop flag, and the soft limit cannot end it
        try:
            time.sleep(3600)
        except SoftTimeLimitExceeded:
            pass


_pipeline.run_oned_stage = run_oned_stage
'''


@pytest.fixture(scope="module")
def limited(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("limits")
    site = tmp / "site"
    site.mkdir()
    (site / "sitecustomize.py").write_text(STUCK_SITE)
    path = os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH")) if p)
    with pytest.MonkeyPatch.context() as mp:  # serve copies the environment at its start
        mp.setenv("PYTHONPATH", path)
        cm = serve(tmp, task_soft_time_limit_s=str(SOFT_S), task_time_limit_s=str(HARD_S))
        svc = cm.__enter__()
    try:
        yield svc
    finally:
        cm.__exit__(None, None, None)


def run_case(svc: Service, body: dict, timeout_s: float) -> tuple[dict, float]:
    """Submit, wait for the end; (final status resource, seconds from submission)."""
    with svc.client() as c:
        r = c.post("/v1/cases", json=body)
    assert r.status_code == 202, r.text
    t0 = time.monotonic()
    final = svc.wait_for(r.json()["id"], timeout_s)[-1]
    return final, time.monotonic() - t0


def _no_result(svc: Service, case_id: str) -> None:
    with svc.client() as c:
        assert c.get(f"/v1/cases/{case_id}/result").status_code == 409


def test_the_soft_limit_stops_a_1d_stage_and_the_case_fails_naming_it(limited) -> None:
    log_start = len(limited.log.read_text(errors="replace"))
    final, elapsed = run_case(limited, SLOW_1D, timeout_s=HARD_S + 60)
    print(f"\nslow 1D case failed {elapsed:.1f} s after submission (soft limit {SOFT_S} s)")
    assert final["status"] == "failed", f"{final}\n{limited.tail()}"
    assert final["stage"] == "oned"
    assert final["error"] == f"oned: time limit of {SOFT_S} s exceeded", final
    assert elapsed < HARD_S, f"{elapsed:.1f} s\n{limited.tail()}"
    # the task's own run time (Celery's "succeeded in X s"): the soft limit plus the
    # time for both solver threads to stop and for the case to be marked failed. The
    # task marks the case failed before it returns and Celery logs its run time, so the
    # line may reach the log a moment after the status does: wait for it (5 s at most).
    pattern = re.compile(r"coroflow\.oned\[[^\]]+\] succeeded in ([0-9.]+)s")
    deadline = time.monotonic() + 5.0
    while True:
        log = limited.log.read_text(errors="replace")[log_start:]
        ran = [float(m) for m in pattern.findall(log)]
        if ran or time.monotonic() > deadline:
            break
        time.sleep(0.2)
    assert "Hard time limit" not in log, f"the worker was killed, not stopped\n{log[-4000:]}"
    print(f"the 1D task ran {ran} s (soft limit {SOFT_S} s)")
    assert ran and ran[-1] < SOFT_S + 2.0, f"{ran}\n{log[-4000:]}"
    _no_result(limited, final["id"])


def test_the_soft_limit_stops_a_2d_stage_and_the_case_fails_naming_it(limited) -> None:
    final, elapsed = run_case(limited, SLOW_2D, timeout_s=SOFT_S + HARD_S + 60)
    assert final["status"] == "failed", f"{final}\n{limited.tail()}"
    assert final["stage"] == "axisym:newtonian"
    assert final["error"] == f"axisym:newtonian: time limit of {SOFT_S} s exceeded"
    _no_result(limited, final["id"])


def test_the_hard_limit_kills_a_stage_that_ignores_the_soft_one_and_the_case_fails_naming_it(
    limited,
) -> None:
    final, elapsed = run_case(limited, STUCK_1D, timeout_s=HARD_S + 60)
    assert final["status"] == "failed", f"{final}\n{limited.tail()}"
    assert final["stage"] == "oned"
    assert final["error"] == f"coroflow.oned: hard time limit of {HARD_S} s exceeded", final
    assert elapsed >= HARD_S  # the kill, not an earlier failure
    _no_result(limited, final["id"])
    # the pool replaced the killed process: the next case runs
    after, _ = run_case(limited, QUICK_1D, timeout_s=120)
    assert after["status"] == "succeeded", f"{after}\n{limited.tail()}"
