"""Transient solve: inlet flow Q(t), outlet pressure p_out(t), BDF2 in time.

Time discretisation: BDF2 (second order, A-stable), the first step BDF1, fixed
dt = period / time_steps_per_cycle. Nonlinearities:

- "semi-implicit" (default): convection velocity and viscosity are evaluated at
  the second-order extrapolation u* = 2 u^n - u^(n-1), so each step is one linear
  (Oseen) solve. The extrapolation error is O(dt^2), the order of BDF2 itself;
  ``tests/axisym/test_transient.py`` shows it is below the BDF2 error.
- "picard": fixed-point iteration per step on u* = u^(n+1) to
  ``picard_tolerance``.

Linear solves reuse factorizations: the LU of a recent step's matrix
preconditions GMRES for the following steps (the matrix changes little from one
step to the next); it is refreshed when GMRES needs more than 25 iterations or
fails. The initial state is the steady solution for Q(t0), p_out(t0) (the Stokes
solution if that steady solve fails), and ``cycles`` periods are run; the last
is reported.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver.axisym.errors import SolverDivergedError
from solver.axisym.geometry import AxisymGeometry
from solver.axisym.inflow import fourier_flow, periodic_interpolant, womersley_profile
from solver.axisym.linsolve import ReusedFactorization, single_threaded_blas
from solver.axisym.nonlinear import ViscosityModel, newton, stokes_guess
from solver.axisym.output import make_mesh_info, make_snapshot, section_positions
from solver.axisym.postprocess import (
    build_sections,
    build_wall,
    sign_changes,
    trim_outlet_zone,
    wall_shear_stress,
)
from solver.axisym.problem import get_problem
from solver.axisym.results import TransientResult
from solver.axisym.settings import AxisymSettings
from solver.axisym.steady import steady_state
from solver.stop import StopFlag

Array = NDArray[np.float64]
log = logging.getLogger(__name__)


def _check_inputs(t_s: Array, q: Array, p: Array) -> None:
    if t_s.ndim != 1 or t_s.size < 3:
        raise ValueError("t_s: need at least 3 time samples over one period")
    if q.shape != t_s.shape or p.shape != t_s.shape:
        raise ValueError("q_m3_s and p_out_pa must have the shape of t_s")
    if np.any(np.diff(t_s) <= 0):
        raise ValueError("t_s must be strictly increasing")
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(p))):
        raise ValueError("q_m3_s and p_out_pa must be finite")


@single_threaded_blas
def solve_transient(
    geom: AxisymGeometry,
    t_s: ArrayLike,
    q_m3_s: ArrayLike,
    p_out_pa: ArrayLike,
    model: ViscosityModel,
    settings: AxisymSettings | None = None,
    cycles: int = 1,
    progress: Callable[[float], None] | None = None,
    stop: StopFlag | None = None,
) -> TransientResult:
    """Run ``cycles`` periods of the periodic inputs (one period sampled at t_s);
    report the last.

    Args:
        t_s: sample times of one period, s (period = t_s[-1] - t_s[0]).
        q_m3_s: inlet flow rate at t_s, m^3/s.
        p_out_pa: outlet pressure at t_s, Pa.
        model: viscosity model (``viscosity``/``dviscosity`` of the shear rate).
        progress: optional callable(fraction in [0, 1]).
        stop: checked at every time step and every Newton or Picard iteration; when it
            is set the run raises :class:`~solver.stop.Stopped` with its reason.
    """
    settings = settings or AxisymSettings()
    t_s = np.asarray(t_s, float)
    q = np.asarray(q_m3_s, float)
    pin = np.asarray(p_out_pa, float)
    _check_inputs(t_s, q, pin)
    if cycles < 1:
        raise ValueError("cycles must be >= 1")
    t_start = time.perf_counter()
    prob = get_problem(geom, settings.mesh_level, settings.mesh_parameters)
    d = prob.disc
    rho = settings.density_kg_m3
    period = float(t_s[-1] - t_s[0])
    nsteps = settings.time_steps_per_cycle
    dt = period / nsteps
    Qf = periodic_interpolant(t_s, q)
    Pf = periodic_interpolant(t_s, pin)
    t0 = float(t_s[0])
    if settings.inflow_profile == "womersley":
        _, B = fourier_flow(t_s, q)
        prof = womersley_profile(
            prob.inlet_r, prob.inlet_radius, B, period, settings.womersley_viscosity_pa_s, rho
        )
        w = 2.0 * np.pi / period
        harm = np.arange(B.size)

        def inlet(t: float) -> Array:
            return np.real(np.exp(1j * harm * w * (t - t0)) @ prof)
    else:

        def inlet(t: float) -> Array:
            return prob.parabolic_inlet(Qf(t))

    # initial state
    try:
        U0, _, _ = steady_state(prob, Qf(t0), model, settings, Pf(t0), stop=stop)
    except SolverDivergedError:
        U_bc = np.zeros(d.n_dofs)
        U_bc[prob.inlet_ux_dofs] = prob.parabolic_inlet(Qf(t0))
        mu_ref = float(np.asarray(model.viscosity(np.array([100.0])))[0])
        U0 = stokes_guess(prob, U_bc, Pf(t0) * d.outlet_load, mu_ref, settings.linear_solver)
    if settings.inflow_profile == "womersley":
        U0[prob.inlet_ux_dofs] = inlet(t0)

    xs = section_positions(geom, settings.axis_samples)
    sec = build_sections(prob, xs)
    wall = build_wall(prob)
    mass = d.mass_matrix_data(rho)
    Mm = d.matrix(mass)
    lin = ReusedFactorization(settings.linear_solver, enabled=settings.reuse_factorization)
    total = nsteps * cycles
    snap_every = max(1, nsteps // max(1, settings.snapshots))
    n2 = d.n2
    rec_t, rec_q, rec_p, rec_ps, rec_qs, rec_peak = [], [], [], [], [], []
    rec_mr = []
    snaps, wss_list, seps, reas = [], [], [], []
    at_outlet = False
    U_prev, U_cur = U0.copy(), U0.copy()
    for k in range(1, total + 1):
        if stop is not None:
            stop.check()
        t = t0 + k * dt
        if k == 1:
            a0, rhs_hist = 1.0, U_cur
            w_star = U_cur
        else:
            a0, rhs_hist = 1.5, 2.0 * U_cur - 0.5 * U_prev
            w_star = 2.0 * U_cur - U_prev
        g_in = inlet(t)
        p_out = Pf(t)
        base_rhs = (Mm @ rhs_hist) / dt + p_out * d.outlet_load
        U_new = w_star.copy()
        mode = settings.transient_nonlinear
        iters = settings.max_picard_iterations if mode == "picard" else 1
        if mode == "newton":
            guess = w_star.copy()
            guess[prob.bc_dofs] = 0.0
            guess[prob.inlet_ux_dofs] = g_in
            U_new, rep = newton(
                prob,
                guess,
                base_rhs,
                model,
                rho,
                settings.transient_newton_tolerance,
                settings.max_newton_iterations,
                settings.linear_solver,
                mass_coef=a0 / dt,
                linear=lin,
                stop=stop,
            )
            if not rep.converged:
                raise SolverDivergedError(
                    f"implicit time step at t = {t:.4f} s did not converge ({rep.reason}): "
                    "reduce the time step (time_steps_per_cycle) or refine the mesh"
                )
            iters = 0
        for _ in range(iters):
            if stop is not None:
                stop.check()
            st = d.state(w_star)
            mu = model.viscosity(st.shear_rate())
            mu_out = model.viscosity(d.outlet_shear_rate(w_star)) if d.out_elem.size else None
            bf = d.outlet_ux(w_star) if d.out_elem.size else None
            K = d.element_matrices(
                mu, rho, conv=st, mass_coef=a0 / dt, mu_out=mu_out, backflow=bf, skew=True
            )
            A = d.matrix(prob.apply_dirichlet(d.scatter(K)))
            b = base_rhs.copy()
            b[prob.bc_dofs] = 0.0
            b[prob.inlet_ux_dofs] = g_in
            U_new = lin.solve(A, b, U_new)
            if iters == 1:
                break
            vs = max(float(np.max(np.abs(U_new[: 2 * n2]))), 1e-30)
            change = float(np.max(np.abs(U_new[: 2 * n2] - w_star[: 2 * n2]))) / vs
            w_star = U_new
            if change < settings.picard_tolerance:
                break
        if not np.all(np.isfinite(U_new)):
            raise SolverDivergedError(
                f"transient solve produced non-finite values at t = {t:.4f} s: reduce the time "
                "step (time_steps_per_cycle), refine the mesh or check the inputs"
            )
        vmax = float(np.max(np.abs(U_new[: 2 * n2])))
        if vmax > 50.0 * (np.max(np.abs(q)) / (np.pi * geom.min_radius()[1] ** 2) + 1e-12):
            raise SolverDivergedError(
                f"transient solve blew up at t = {t:.4f} s (velocity {vmax:.3g} m/s): reduce "
                "the time step (time_steps_per_cycle) or refine the mesh"
            )
        U_prev, U_cur = U_cur, U_new
        log.debug("step %d t %.4f vmax %.3f factorizations %d", k, t, vmax, lin.factorizations)
        if k > total - nsteps:
            j = k - (total - nsteps)
            rec_t.append(t)
            rec_q.append(Qf(t))
            rec_p.append(p_out)
            rec_ps.append(sec.pressure @ U_cur[2 * n2 :])
            rec_qs.append(sec.flow @ U_cur[:n2])
            rec_mr.append(sec.momentum_recovery_pa(U_cur[:n2], rho))
            rec_peak.append(float(np.max(np.hypot(U_cur[:n2], U_cur[n2 : 2 * n2]))))
            if j % snap_every == 0:
                snaps.append(make_snapshot(prob, U_cur, model, t))
                wss = wall_shear_stress(prob, wall, U_cur, model)
                wss_list.append(wss)
                s_, r_ = sign_changes(wall.x_m, wss, wall.lateral)
                r_, out_ = trim_outlet_zone(
                    wall.x_m, wss, wall.lateral, r_, geom.x_end_m, geom.outlet_radius_m
                )
                at_outlet = at_outlet or out_
                seps.append(s_)
                reas.append(r_)
        if progress is not None:
            progress(k / total)
    qs = np.array(rec_qs)
    qin = np.array(rec_q)
    qscale = max(float(np.max(np.abs(qin))), 1e-300)
    return TransientResult(
        model_name=model.name,
        t_s=np.array(rec_t),
        inlet_flow_m3_s=qin,
        outlet_pressure_pa=np.array(rec_p),
        axis_x_m=xs,
        axis_pressure_pa=np.array(rec_ps),
        section_flow_m3_s=qs,
        flow_check=float(np.max(np.abs(qs - qin[:, None]))) / qscale,
        peak_velocity_m_s=np.array(rec_peak),
        wall_x_m=wall.x_m,
        wall_shear_stress_pa=np.array(wss_list),
        separation_x_m=seps,
        reattachment_x_m=reas,
        snapshots=snaps,
        mesh=make_mesh_info(prob),
        dt_s=dt,
        cycles=cycles,
        linear_solves=lin.solves,
        factorizations=lin.factorizations,
        wall_time_s=time.perf_counter() - t_start,
        markers_m=dict(geom.markers_m),
        recirculation_at_outlet=at_outlet,
        axis_recovery_pa=np.array(rec_mr),
    )
