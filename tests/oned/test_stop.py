"""Stopping a 1D run (solver/stop.py): a flag set from another thread stops the solver
within one batch of macro steps and the 1D stage within one batch of each of its
threads; a flag that is never set, and the batching itself, change no bit.

Bound: a batch is about BATCH_CELL_UPDATES = 1e5 cell updates, 2-9 ms of kernel time
at the 20-90 ns per cell update measured on this machine (bench/bench_oned.py), so a
set flag is seen within ~10 ms of kernel time. The tests allow STOP_BOUND_S = 0.5 s
from set() to the raise: the 2 shared cores run other jobs (the threads may wait for
a core), and the raise includes waking the waiting thread and, for the stage, joining
both solver threads. The measured latencies are printed (pytest -s).
"""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

import solver.oned.solver as oned_solver
from solver.geometry import StenosisProfile
from solver.oned import OneDSettings, default_network, kernel, solve_network
from solver.pipeline import run_oned_stage
from solver.spec import CaseSpec
from solver.stop import StopFlag, Stopped, stopping

STOP_BOUND_S = 0.5

TIMINGS = {"wall_time_s", "kernel_time_s", "ns_per_cell_update"}


def _lad_lesion(net):
    seg = net.segment("lad_proximal")
    return {
        "lad_proximal": StenosisProfile(
            seg.length_m, seg.r_prox_m, seg.r_dist_m, 0.5, 0.01, 0.5 * seg.length_m
        )
    }


def _same_bits(a, b) -> None:
    assert a.cycles_used == b.cycles_used and a.converged == b.converged
    assert a.mass_balance_error == b.mass_balance_error
    for seg in a.segments:
        np.testing.assert_array_equal(a.locations(seg), b.locations(seg))
        for q in ("pressure", "flow", "area"):
            np.testing.assert_array_equal(a.field(seg, q), b.field(seg, q))
    sa = {k: v for k, v in a.statistics.items() if k not in TIMINGS}
    sb = {k: v for k, v in b.statistics.items() if k not in TIMINGS}
    assert sa == sb


@pytest.fixture(scope="module")
def small():
    net = default_network()
    settings = OneDSettings(points_per_segment=10, max_cycles=3, raise_if_not_periodic=False)
    return net, settings, _lad_lesion(net)


def test_batches_and_a_flag_never_set_change_no_bit(small, monkeypatch) -> None:
    """One kernel call per cycle (the solver before batching) against the default
    batches with a flag that is never set, and against batches of a few macro steps."""
    net, settings, lesion = small
    monkeypatch.setattr(oned_solver, "BATCH_CELL_UPDATES", 10**12)  # one call per cycle
    whole = solve_network(net, settings, stenoses=lesion)
    monkeypatch.setattr(oned_solver, "BATCH_CELL_UPDATES", 100_000)
    flagged = solve_network(net, settings, stenoses=lesion, stop=StopFlag())
    monkeypatch.setattr(oned_solver, "BATCH_CELL_UPDATES", 3_000)  # odd-sized batches
    small_batches = solve_network(net, settings, stenoses=lesion)
    _same_bits(whole, flagged)
    _same_bits(whole, small_batches)


def test_a_cfl_retry_keeps_the_same_bits_in_batches(small, monkeypatch) -> None:
    """A CFL failure reported at the end of the first cycle (injected): the cycle is
    rerun with finer steps and its counts (Newton iterations, junction residual) are
    dropped, in batches as in one call per cycle."""
    net, settings, lesion = small
    real = kernel.run_macro_steps
    results = []
    for batch in (10**12, 3_000):
        injected: list[int] = []

        def fail_first_cycle_once(m_start, m_stop, dt_macro, t_start, *rest, injected=injected):
            code = real(m_start, m_stop, dt_macro, t_start, *rest)
            steps = rest[-9].shape[0] * rest[-13]  # samples per cycle x sample_every
            if t_start == 0.0 and not injected and m_stop == steps and code == kernel.ERR_NONE:
                injected.append(m_start)
                info = rest[-3]
                info[0], info[1] = kernel.ERR_CFL, 0
                return kernel.ERR_CFL
            return code

        monkeypatch.setattr(oned_solver, "BATCH_CELL_UPDATES", batch)
        monkeypatch.setattr(kernel, "run_macro_steps", fail_first_cycle_once)
        results.append(solve_network(net, settings, stenoses=lesion))
        assert injected, "the CFL failure was not injected"
        assert (injected[0] == 0) == (batch == 10**12)  # one call, or the last batch
    assert results[0].statistics["cfl_retries"] == 1
    _same_bits(results[0], results[1])


def _run_in_thread(target) -> tuple[threading.Thread, dict]:
    out: dict = {}

    def run() -> None:
        try:
            out["result"] = target()
        except BaseException as exc:  # noqa: BLE001 - handed to the test
            out["raised_at"] = time.perf_counter()
            out["error"] = exc

    thread = threading.Thread(target=run, name="test-stop-runner")
    thread.start()
    return thread, out


def test_a_flag_set_from_another_thread_stops_a_solve_within_the_bound() -> None:
    """The default network at the default resolution (about 5 cycles of ~0.3-0.8 s):
    the flag is set in the middle of the first cycle."""
    net = default_network()
    flag = StopFlag()
    reported = threading.Event()
    thread, out = _run_in_thread(
        lambda: solve_network(
            net, OneDSettings(), _lad_lesion(net), progress=lambda f: reported.set(), stop=flag
        )
    )
    assert reported.wait(120), "no progress report"  # 0.25 s into the first cycle
    t_set = time.perf_counter()
    flag.set("test: stop now")
    thread.join(30)
    assert not thread.is_alive()
    assert isinstance(out.get("error"), Stopped), out
    assert out["error"].reason == "test: stop now"
    latency = out["raised_at"] - t_set
    print(f"\n1D solve stopped {latency * 1e3:.1f} ms after the flag was set")
    assert latency < STOP_BOUND_S


CASE = CaseSpec.model_validate(  # examples/lad_70pct_10mm_1d.json
    {
        "lesion": {"vessel": "lad_proximal", "severity_percent": 70.0, "length_mm": 10.0},
        "fidelity": "1d",
    }
)


def test_a_flag_set_from_another_thread_stops_both_threads_of_the_1d_stage() -> None:
    """The 1D stage at the default resolution, with the resting autoregulation (three
    solves at once at the start: rest, its unobstructed target run, hyperaemia). The
    flag of the enclosing ``stopping`` block is the stage's default. When the stage
    raises, no solver thread is left."""
    flag = StopFlag()
    moving = threading.Event()

    def progress(_stage: str, percent: float) -> None:
        if percent > 0.0:
            moving.set()

    def stage():
        with stopping(flag):
            return run_oned_stage(CASE, progress)

    thread, out = _run_in_thread(stage)
    assert moving.wait(120), "no progress report"
    time.sleep(0.3)
    t_set = time.perf_counter()
    flag.set("test: cancelled")
    thread.join(30)
    assert not thread.is_alive()
    assert isinstance(out.get("error"), Stopped), out
    assert out["error"].reason == "test: cancelled"
    latency = out["raised_at"] - t_set
    print(f"\n1D stage (both threads) stopped {latency * 1e3:.1f} ms after the flag was set")
    assert latency < STOP_BOUND_S
    assert [t.name for t in threading.enumerate() if t.name.startswith("oned")] == []


class _SoftLimit(Exception):
    """Stands for Celery's SoftTimeLimitExceeded."""


def test_an_exception_from_a_signal_in_the_waiting_thread_stops_both_threads() -> None:
    """Celery's soft time limit: SIGUSR1 to the worker process, whose handler raises in
    the main thread, here while the 1D stage waits for its solver threads. The stage
    sets its flag, both threads stop within a batch, and the exception comes out."""
    raised: list[float] = []

    def handler(signum, frame):
        raised.append(time.perf_counter())
        raise _SoftLimit("soft time limit")

    old = signal.signal(signal.SIGUSR1, handler)
    moving = threading.Event()

    def progress(_stage: str, percent: float) -> None:
        if percent > 0.0:
            moving.set()

    def fire() -> None:
        moving.wait(120)
        time.sleep(0.3)
        os.kill(os.getpid(), signal.SIGUSR1)

    timer = threading.Thread(target=fire)
    timer.start()
    try:
        with pytest.raises(_SoftLimit):
            run_oned_stage(CASE, progress)
        out_at = time.perf_counter()
    finally:
        timer.join()
        signal.signal(signal.SIGUSR1, old)
    assert raised, "the signal did not arrive"
    latency = out_at - raised[0]
    print(f"\n1D stage out {latency * 1e3:.1f} ms after the signal, its threads stopped")
    assert latency < STOP_BOUND_S
    assert [t.name for t in threading.enumerate() if t.name.startswith("oned")] == []


def test_a_flag_set_before_the_start_stops_at_the_first_batch() -> None:
    flag = StopFlag()
    flag.set("too late")
    with pytest.raises(Stopped, match="too late"):
        run_oned_stage(CASE, stop=flag)


def test_the_flag() -> None:
    parent = StopFlag()
    child = parent.child()
    assert not parent.is_set() and not child.is_set() and child.reason is None
    child.check()  # not set: nothing happens
    child.set("child only")
    assert child.is_set() and not parent.is_set()
    other = parent.child()
    parent.set("first")
    parent.set("second")  # the first reason wins
    assert parent.reason == "first" and other.reason == "first" and child.reason == "child only"
    with pytest.raises(Stopped, match="first"):
        other.check()

    watched = StopFlag()

    def cancelled(_stage: str, _percent: float) -> None:
        raise KeyError("gone")

    with pytest.raises(KeyError):
        watched.watch(cancelled)("oned", 1.0)
    assert watched.is_set() and "KeyError" in (watched.reason or "")
