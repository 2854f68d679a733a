"""Steady solve for one inlet flow rate.

Newton's method (see :mod:`solver.axisym.nonlinear`) from the Stokes solution,
with continuation in the flow rate (i.e. in the Reynolds number) when a direct
Newton solve fails: the flow is raised in steps that grow after each success and
halve after each failure. If the step falls below 1/64 of the target flow the
solve stops with :class:`SolverDivergedError` and the Reynolds number reached.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from solver.axisym.errors import SolverDivergedError
from solver.axisym.geometry import AxisymGeometry
from solver.axisym.linsolve import single_threaded_blas
from solver.axisym.nonlinear import ViscosityModel, newton, stokes_guess
from solver.axisym.output import make_mesh_info, make_snapshot, section_positions
from solver.axisym.postprocess import (
    build_sections,
    build_wall,
    peak_velocity,
    sign_changes,
    trim_outlet_zone,
    wall_shear_stress,
)
from solver.axisym.problem import Problem, get_problem
from solver.axisym.results import SteadyResult
from solver.axisym.settings import AxisymSettings
from solver.stop import StopFlag

Array = NDArray[np.float64]


def throat_reynolds(geom: AxisymGeometry, flow_m3_s: float, rho: float, mu: float) -> float:
    """Re = rho U d / mu at the narrowest section."""
    _, r = geom.min_radius()
    return rho * abs(flow_m3_s) / (np.pi * r**2) * 2.0 * r / mu


def steady_state(
    prob: Problem,
    flow_m3_s: float,
    model: ViscosityModel,
    settings: AxisymSettings,
    p_out: float,
    U_guess: Array | None = None,
    stop: StopFlag | None = None,
) -> tuple[Array, int, int]:
    """Converged unknown vector, Newton iterations, continuation steps. ``stop``:
    checked at every continuation step and Newton iteration."""
    d = prob.disc
    rho = settings.density_kg_m3
    F = p_out * d.outlet_load

    def with_bc(U: Array, q: float) -> Array:
        V = U.copy()
        V[prob.bc_dofs] = 0.0
        V[prob.inlet_ux_dofs] = prob.parabolic_inlet(q)
        return V

    total_its = 0
    steps = 0
    if U_guess is not None:
        U, rep = newton(
            prob,
            with_bc(U_guess, flow_m3_s),
            F,
            model,
            rho,
            settings.newton_tolerance,
            settings.max_newton_iterations,
            settings.linear_solver,
            stop=stop,
        )
        total_its += rep.iterations
        if rep.converged:
            return U, total_its, 1
    s_done, U_done = 0.0, np.zeros(d.n_dofs)
    U_done[2 * d.n2 :] = p_out
    # Stokes start with the viscosity at the inlet Poiseuille wall shear rate
    R_in = prob.inlet_radius
    gamma_ref = max(4.0 * abs(flow_m3_s) / (np.pi * R_in**3), 1.0)
    mu_ref = float(np.asarray(model.viscosity(np.array([gamma_ref])))[0])
    stokes = stokes_guess(prob, with_bc(U_done, flow_m3_s), F, mu_ref, settings.linear_solver)
    step = 1.0
    last = ""
    while s_done < 1.0:
        if stop is not None:
            stop.check()
        s_try = min(1.0, s_done + step)
        if s_done > 0:
            guess = U_done * (s_try / s_done)
            guess[2 * d.n2 :] = p_out + (U_done[2 * d.n2 :] - p_out) * (s_try / s_done) ** 2
        else:
            guess = stokes * s_try
            guess[2 * d.n2 :] = p_out + (stokes[2 * d.n2 :] - p_out) * s_try
        U, rep = newton(
            prob,
            with_bc(guess, s_try * flow_m3_s),
            F,
            model,
            rho,
            settings.newton_tolerance,
            settings.max_newton_iterations,
            settings.linear_solver,
            stop=stop,
        )
        total_its += rep.iterations
        steps += 1
        if rep.converged:
            s_done, U_done = s_try, U
            step = min(2.0 * step, 1.0)
        else:
            last = rep.reason
            step *= 0.5
            if step < 1.0 / 64.0:
                mu_ref = float(np.mean(model.viscosity(np.array([100.0]))))
                re_done = throat_reynolds(prob.geom, s_done * flow_m3_s, rho, mu_ref)
                re_goal = throat_reynolds(prob.geom, flow_m3_s, rho, mu_ref)
                if re_goal < 50.0:
                    raise SolverDivergedError(
                        f"steady Newton solve failed ({last}) at a low Reynolds number "
                        f"(throat Re ~{re_goal:.1g}): the viscosity model is too stiff for "
                        "Newton (e.g. a large Casson regularisation parameter or a very small "
                        "power-law index); lower the regularisation or refine the mesh."
                    )
                raise SolverDivergedError(
                    f"steady Newton solve failed ({last}); continuation reached "
                    f"{100 * s_done:.0f}% of the flow (throat Re ~{re_done:.0f} of "
                    f"~{re_goal:.0f}). A steady axisymmetric solution may not exist at this "
                    "Reynolds number: use the transient solver, refine the mesh "
                    "(mesh_level) or lengthen the outlet extension."
                )
    return U_done, total_its, steps


@single_threaded_blas
def solve_steady(
    geom: AxisymGeometry,
    flow_m3_s: float,
    model: ViscosityModel,
    settings: AxisymSettings | None = None,
    stop: StopFlag | None = None,
) -> SteadyResult:
    """Steady axisymmetric flow for inlet flow Q, m^3/s (parabolic inlet profile),
    and outlet pressure ``settings.outlet_pressure_pa``; raises
    :class:`SolverDivergedError` with a reason when Newton fails, and
    :class:`~solver.stop.Stopped` when ``stop`` is set (checked at every Newton
    iteration)."""
    settings = settings or AxisymSettings()
    if not np.isfinite(flow_m3_s) or flow_m3_s < 0.0:
        raise ValueError("flow_m3_s must be a finite, non-negative flow rate (m^3/s)")
    t0 = time.perf_counter()
    prob = get_problem(geom, settings.mesh_level, settings.mesh_parameters)
    p_out = settings.outlet_pressure_pa
    U, its, steps = steady_state(prob, flow_m3_s, model, settings, p_out, stop=stop)
    d = prob.disc
    xs = section_positions(geom, settings.axis_samples)
    sec = build_sections(prob, xs)
    p_sec = sec.pressure @ U[2 * d.n2 :]
    q_sec = sec.flow @ U[: d.n2]
    qref = max(abs(flow_m3_s), 1e-300)
    wall = build_wall(prob)
    wss = wall_shear_stress(prob, wall, U, model)
    sep, rea = sign_changes(wall.x_m, wss, wall.lateral)
    rea, at_outlet = trim_outlet_zone(
        wall.x_m, wss, wall.lateral, rea, geom.x_end_m, geom.outlet_radius_m
    )
    snap = make_snapshot(prob, U, model, 0.0)
    return SteadyResult(
        flow_m3_s=float(flow_m3_s),
        model_name=model.name,
        axis_x_m=xs,
        axis_pressure_pa=p_sec,
        section_flow_m3_s=q_sec,
        flow_check=float(np.max(np.abs(q_sec - flow_m3_s)) / qref) if flow_m3_s > 0 else 0.0,
        peak_velocity_m_s=peak_velocity(prob, U),
        wall_x_m=wall.x_m,
        wall_shear_stress_pa=wss,
        separation_x_m=sep,
        reattachment_x_m=rea,
        snapshot=snap,
        mesh=make_mesh_info(prob),
        newton_iterations=its,
        continuation_steps=steps,
        wall_time_s=time.perf_counter() - t0,
        markers_m=dict(geom.markers_m),
        recirculation_at_outlet=at_outlet,
        axis_recovery_pa=sec.momentum_recovery_pa(U[: d.n2], settings.density_kg_m3),
    )
