"""Newton iteration for the steady generalized-Newtonian Navier-Stokes equations.

Full Newton: the Jacobian contains the convection term rho (du.grad) u and the
viscosity derivative 4 mu'(gamma)/gamma (D(u):D(du)) (D(u):D(v)), so the
iteration converges quadratically near the solution. A backtracking step
(halving, at most 4 times) guards the first iterations.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from solver.axisym.assembly import FlowState
from solver.axisym.linsolve import ReusedFactorization, factorize
from solver.axisym.problem import Problem
from solver.stop import StopFlag

Array = NDArray[np.float64]
log = logging.getLogger(__name__)
FIRST_STEP_RATE = 10.0
"""Assumed constant C of e_(k+1) = C e_k^2 before a rate has been observed (the
steady solves here show C ~ 3-7); only matters when the first update is tiny, as
in an implicit time step started from the extrapolated solution."""
INNER_RTOL = 1e-4
"""Relative accuracy of a Newton correction solved with a reused factorization
(inexact Newton: the outer convergence stays fast while the correction error is
well below the correction itself)."""


class ViscosityModel(Protocol):
    @property
    def name(self) -> str: ...  # read-only: the models define it as a class attribute

    def viscosity(self, shear_rate_1_s: Array) -> Array: ...

    def dviscosity(self, shear_rate_1_s: Array) -> Array: ...


@dataclass
class NewtonReport:
    converged: bool
    iterations: int
    update: float
    reason: str = ""


def _norm(v: Array) -> float:
    """2-norm without BLAS (threaded BLAS dot is slow on a loaded machine)."""
    return float(np.sqrt(np.sum(v * v)))


@dataclass
class _Eval:
    """Residual at U and what the Jacobian needs."""

    U: Array
    R: Array
    Kp: Array
    st: FlowState
    gam: Array
    mu: Array


def _evaluate(
    prob: Problem, U: Array, F: Array, model: ViscosityModel, rho: float, mass_coef: float
) -> _Eval:
    d = prob.disc
    st = d.state(U)
    gam = st.shear_rate()
    mu = model.viscosity(gam)
    mu_out = model.viscosity(d.outlet_shear_rate(U)) if d.out_elem.size else None
    bf = d.outlet_ux(U) if d.out_elem.size else None
    Kp = d.element_matrices(mu, rho, conv=st, mu_out=mu_out, backflow=bf, mass_coef=mass_coef)
    R = d.matrix(d.scatter(Kp)) @ U - F
    R[prob.bc_dofs] = 0.0
    return _Eval(U, R, Kp, st, gam, mu)


def _jacobian(prob: Problem, ev: _Eval, model: ViscosityModel, rho: float, picard: bool) -> Array:
    d = prob.disc
    if picard:
        return prob.apply_dirichlet(d.scatter(ev.Kp))
    extra = d.element_matrices(
        ev.mu,
        rho,
        conv=ev.st,
        newton=True,
        dmu=model.dviscosity(ev.gam),
        visc_state=ev.st,
        base=False,
        out_newton=(ev.U, model.dviscosity(d.outlet_shear_rate(ev.U))) if d.out_elem.size else None,
    )
    return prob.apply_dirichlet(d.scatter(ev.Kp + extra))


def residual_and_jacobian(
    prob: Problem,
    U: Array,
    F: Array,
    model: ViscosityModel,
    rho: float,
    want_jacobian: bool = True,
    picard: bool = False,
    mass_coef: float = 0.0,
) -> tuple[Array, Array | None]:
    """Residual R(U) = K(U) U - F (zero on Dirichlet rows) and Jacobian CSR data
    (``picard``: the Oseen/Picard matrix K(U) instead of the Jacobian).
    ``mass_coef`` adds mass_coef * rho M (implicit time steps)."""
    ev = _evaluate(prob, U, F, model, rho, mass_coef)
    if not want_jacobian:
        return ev.R, None
    return ev.R, _jacobian(prob, ev, model, rho, picard)


def stokes_guess(
    prob: Problem, U_bc: Array, F: Array, mu_ref: float, solver: str = "superlu"
) -> Array:
    """Stokes solution with constant viscosity mu_ref for the Dirichlet data of U_bc."""
    d = prob.disc
    K = d.element_matrices(
        np.full(d.wq.shape, mu_ref),
        1.0,
        conv=None,
        mu_out=np.full(d.out_w.shape, mu_ref) if d.out_elem.size else None,
    )
    A = d.matrix(prob.apply_dirichlet(d.scatter(K)))
    b = F.copy()
    b[prob.bc_dofs] = U_bc[prob.bc_dofs]
    return factorize(A, solver)(b)


def newton(
    prob: Problem,
    U0: Array,
    F: Array,
    model: ViscosityModel,
    rho: float,
    tol: float,
    max_it: int,
    solver: str = "superlu",
    picard_until: float = 0.0,
    mass_coef: float = 0.0,
    linear: ReusedFactorization | None = None,
    stop: StopFlag | None = None,
) -> tuple[Array, NewtonReport]:
    """Newton iteration from U0 (whose Dirichlet values are the boundary data).

    Picard (Oseen) steps are taken while the relative update exceeds
    ``picard_until`` (0: Newton from the start). Stops when the update, or the
    update predicted for the next step from the observed quadratic rate, is
    below ``tol``. ``linear``: an object with ``solve(A, b, x0)`` (e.g. the
    factorization-reusing solver of the transient loop) instead of a fresh LU.
    ``stop``: checked before every iteration (raises :class:`~solver.stop.Stopped`).
    """
    d = prob.disc
    nv = 2 * d.n2
    use_picard = picard_until > 0.0
    ev = _evaluate(prob, U0.copy(), F, model, rho, mass_coef)
    rn = _norm(ev.R)
    fn = _norm(F)
    upd = np.inf
    prev = np.inf
    for it in range(1, max_it + 1):
        if stop is not None:
            stop.check()
        data = _jacobian(prob, ev, model, rho, use_picard)
        if linear is not None:
            dU = -linear.solve(d.matrix(data), ev.R, rtol=INNER_RTOL)
        else:
            dU = -factorize(d.matrix(data), solver)(ev.R)
        if not np.all(np.isfinite(dU)):
            return ev.U, NewtonReport(False, it, np.inf, "singular or non-finite Newton step")
        U = ev.U
        scale = max(float(np.max(np.abs(U[:nv]))), 1e-30)
        full = float(np.max(np.abs(dU[:nv]))) / scale
        if not use_picard and upd < 1e-2 and full < tol:
            # converging: a correction below the tolerance needs no residual check
            return U + dU, NewtonReport(True, it, full)
        lam = 1.0
        for _ in range(6):
            evn = _evaluate(prob, U + lam * dU, F, model, rho, mass_coef)
            rnn = _norm(evn.R)
            if use_picard or (np.isfinite(rnn) and (rnn < rn or rnn < 1e-10 * fn)):
                break
            lam *= 0.5
        else:
            return U, NewtonReport(
                False, it, upd, "line search failed (residual does not decrease)"
            )
        if not np.isfinite(rnn):
            return U, NewtonReport(False, it, upd, "non-finite residual")
        step_upd = lam * float(np.max(np.abs(dU[:nv]))) / scale
        prev, upd = upd, step_upd
        log.debug("newton it %d lam %g update %.2e residual %.3e", it, lam, upd, rnn)
        if use_picard:
            predicted = np.inf
        elif np.isfinite(prev):
            predicted = upd**3 / prev**2  # observed quadratic rate
        else:
            predicted = FIRST_STEP_RATE * upd**2  # first step: assumed rate constant
        if lam == 1.0 and not use_picard and (upd < tol or predicted < tol):
            return evn.U, NewtonReport(True, it, upd)
        use_picard = use_picard and step_upd > picard_until
        ev, rn = evn, rnn
    return ev.U, NewtonReport(False, max_it, upd, f"no convergence in {max_it} Newton iterations")
