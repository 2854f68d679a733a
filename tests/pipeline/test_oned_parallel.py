"""The 1D stage solves rest and hyperaemia in parallel threads (the kernel releases the GIL)."""

from __future__ import annotations

import threading
import time

import pytest

import solver.oned
from solver.oned import kernel
from solver.oned.errors import NotPeriodicError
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


def test_the_time_stepping_kernel_releases_the_gil() -> None:
    """Without nogil the two threads would take turns and gain nothing."""
    assert kernel.run_macro_steps.targetoptions.get("nogil") is True


def test_rest_and_hyperaemia_run_at_the_same_time(monkeypatch) -> None:
    """Each condition waits at a two-party barrier before solving: run one after the
    other, the first would time out there (BrokenBarrierError) and the stage fail.
    Progress reports are serialised (never two at once) and end at 100 %."""
    real = solver.oned.solve_network
    barrier = threading.Barrier(2, timeout=30)

    def together(net, settings, stenoses=None, progress=None, stop=None):
        barrier.wait()
        return real(net, settings, stenoses=stenoses, progress=progress, stop=stop)

    monkeypatch.setattr(solver.oned, "solve_network", together)
    busy = threading.Lock()
    reports: list[float] = []

    def progress(stage: str, percent: float) -> None:
        assert busy.acquire(blocking=False), "two progress reports at once"
        try:
            reports.append(percent)
            time.sleep(0.001)
        finally:
            busy.release()

    st = run_oned_stage(CASE, progress, threads=2)
    assert set(st.traces) == {"rest", "hyperaemia"}
    assert reports[-1] == pytest.approx(100.0)
    assert all(0.0 <= r <= 100.0 for r in reports)


def test_a_failing_condition_stops_the_other_and_names_its_reason(monkeypatch) -> None:
    """Hyperaemia would report progress for 20 s; rest fails after 0.1 s. The stage must
    raise rest's reason within a few progress reports of the failure, not wait."""
    hyperaemia_reports = []

    def fake(net, settings, stenoses=None, progress=None, stop=None):
        if "hyperaemia" in net.name:
            for i in range(2000):
                progress(i / 2000)
                hyperaemia_reports.append(i)
                time.sleep(0.01)
            raise AssertionError("hyperaemia was not stopped")
        time.sleep(0.1)
        raise NotPeriodicError("largest cycle-to-cycle change 0.8 mmHg after 30 cycles")

    monkeypatch.setattr(solver.oned, "solve_network", fake)
    t0 = time.perf_counter()
    with pytest.raises(CaseFailed, match="periodic state at rest"):
        run_oned_stage(CASE, lambda stage, percent: None, threads=2)
    assert time.perf_counter() - t0 < 5.0
    assert len(hyperaemia_reports) < 500


@pytest.mark.parametrize("autoregulation", [False, True])
def test_one_thread_never_overlaps_solves(monkeypatch, autoregulation: bool) -> None:
    """threads=1: never two solves at once, the autoregulation's unobstructed run
    included."""
    real = solver.oned.solve_network
    running = threading.Semaphore(1)

    def alone(net, settings, stenoses=None, progress=None, stop=None):
        assert running.acquire(blocking=False), "two 1D solves at once with threads=1"
        try:
            return real(net, settings, stenoses=stenoses, progress=progress, stop=stop)
        finally:
            running.release()

    monkeypatch.setattr(solver.oned, "solve_network", alone)
    case = CaseSpec.model_validate(
        {**CASE.model_dump(), "patient": {"resting_autoregulation": autoregulation}}
    )
    st = run_oned_stage(case, threads=1)
    assert set(st.traces) == {"rest", "hyperaemia"}
    if autoregulation:
        assert st.statistics["rest"]["autoregulation"]["runs"] >= 2
