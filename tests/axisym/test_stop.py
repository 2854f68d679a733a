"""Stopping a 2D run (solver/stop.py): a flag set from another thread stops a transient
run at its next time step or Newton/Picard iteration, and a steady solve at its next
Newton iteration; a flag that is never set changes no bit.

Bound: the flag is checked before every Newton (or Picard) iteration, so the run stops
within one iteration: an assembly and a linear solve, tens of ms at the mesh levels
used here. The test allows STOP_BOUND_S = 0.5 s, for the 2 shared cores (other jobs
run beside it) and for the bookkeeping of a finished step; measured latencies are
printed (pytest -s).
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from solver.axisym import AxisymGeometry, AxisymSettings, solve_steady, solve_transient
from solver.geometry import StenosisProfile
from solver.stop import StopFlag, Stopped
from tests.axisym.conftest import ConstantViscosity

STOP_BOUND_S = 0.5
MU = 0.0035
PERIOD = 0.8


@pytest.fixture(scope="module")
def geom() -> AxisymGeometry:
    prof = StenosisProfile(0.01, 1.5e-3, 1.5e-3, 0.5, 0.006, 0.005)
    return AxisymGeometry.from_stenosis(prof, inlet_length_m=0.006, outlet_length_m=0.02)


def _cycle() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.linspace(0.0, PERIOD, 41)
    q = 1.0e-6 * (1.0 + 0.4 * np.sin(2.0 * np.pi * t / PERIOD))
    return t, q, np.full_like(t, 1.0e4)


@pytest.mark.parametrize("nonlinear", ["newton", "picard"])
def test_a_flag_set_from_another_thread_stops_a_transient_run(geom, nonlinear) -> None:
    t, q, p = _cycle()
    settings = AxisymSettings(mesh_level=0, transient_nonlinear=nonlinear)
    flag = StopFlag()
    stepped = threading.Event()
    out: dict = {}

    def run() -> None:
        try:
            out["result"] = solve_transient(
                geom,
                t,
                q,
                p,
                ConstantViscosity(MU),
                settings,
                cycles=20,  # minutes: it is only ever stopped
                progress=lambda frac: stepped.set(),
                stop=flag,
            )
        except Stopped as exc:
            out["raised_at"] = time.perf_counter()
            out["error"] = exc

    thread = threading.Thread(target=run)
    thread.start()
    assert stepped.wait(120), "no time step"
    time.sleep(0.2)
    t_set = time.perf_counter()
    flag.set("test: stop the 2D run")
    thread.join(30)
    assert not thread.is_alive()
    assert "result" not in out and out["error"].reason == "test: stop the 2D run"
    latency = out["raised_at"] - t_set
    print(f"\n2D transient ({nonlinear}) stopped {latency * 1e3:.1f} ms after the flag was set")
    assert latency < STOP_BOUND_S


def test_a_set_flag_stops_a_steady_solve(geom) -> None:
    flag = StopFlag()
    flag.set("test: before the first Newton iteration")
    with pytest.raises(Stopped, match="before the first"):
        solve_steady(geom, 1.0e-6, ConstantViscosity(MU), AxisymSettings(), stop=flag)


def test_a_flag_never_set_changes_no_bit(geom) -> None:
    model = ConstantViscosity(MU)
    steady = [
        solve_steady(geom, 1.0e-6, model, AxisymSettings(), stop=s) for s in (None, StopFlag())
    ]
    np.testing.assert_array_equal(steady[0].axis_pressure_pa, steady[1].axis_pressure_pa)
    np.testing.assert_array_equal(steady[0].wall_shear_stress_pa, steady[1].wall_shear_stress_pa)
    assert steady[0].newton_iterations == steady[1].newton_iterations
    t, q, p = _cycle()
    settings = AxisymSettings(time_steps_per_cycle=16)
    runs = [
        solve_transient(geom, t, q, p, model, settings, cycles=1, stop=s)
        for s in (None, StopFlag())
    ]
    np.testing.assert_array_equal(runs[0].axis_pressure_pa, runs[1].axis_pressure_pa)
    np.testing.assert_array_equal(runs[0].peak_velocity_m_s, runs[1].peak_velocity_m_s)
    assert runs[0].linear_solves == runs[1].linear_solves
