"""Sparse direct solves for the 2D solver.

SuperLU (scipy) with the COLAMD column ordering is the default: it needs no extra
dependency. PARDISO (``pypardiso``) or UMFPACK (``scikit-umfpack``) are used when
``linear_solver`` asks for them and they are importable (see docs/axisym.md for
the measured comparison that decided the default).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import ParamSpec, TypeVar

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

Solve = Callable[[NDArray[np.float64]], NDArray[np.float64]]
P = ParamSpec("P")
R = TypeVar("R")


def single_threaded_blas(func: Callable[P, R]) -> Callable[P, R]:
    """Decorator limiting BLAS to one thread while ``func`` runs: the solver's BLAS
    calls are small (batched 6x7 element products, vector norms, triangular solves),
    and threaded BLAS on a shared 2-core machine more than doubled the wall time
    (measured: one bench cycle 56 s threaded vs 24 s single-threaded at load ~7-9)."""

    @functools.wraps(func)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with threadpool_limits(limits=1, user_api="blas"):
            return func(*args, **kwargs)

    return wrapper


def available_solvers() -> list[str]:
    """Names of the direct solvers importable here."""
    names = ["superlu"]
    try:
        import pypardiso  # noqa: F401

        names.append("pardiso")
    except ImportError:
        pass
    try:
        import scikits.umfpack  # noqa: F401

        names.append("umfpack")
    except ImportError:
        pass
    return names


def factorize(A: sp.csr_matrix, solver: str = "superlu") -> Solve:
    """Factorize A once; return x = solve(b)."""
    if solver == "auto":
        solver = "superlu"
    if solver == "superlu":
        lu = spla.splu(A.tocsc(), permc_spec="COLAMD", options={"SymmetricMode": False})
        return lu.solve
    if solver == "pardiso":
        import pypardiso

        ps = pypardiso.PyPardisoSolver()
        ps.set_phase(12)
        Ac = A.tocsr()
        ps.factorize(Ac)

        def solve(b: NDArray[np.float64]) -> NDArray[np.float64]:
            return ps.solve(Ac, b)

        return solve
    if solver == "umfpack":
        import scikits.umfpack as um

        lu = um.splu(A.tocsc())
        return lu.solve
    raise ValueError(f"linear_solver: unknown solver {solver!r} (have {available_solvers()})")


REFINE_MAX_IT = 8


class ReusedFactorization:
    """Direct solve that reuses the LU of an earlier matrix.

    For a matrix A close to the factorized one, x is found by iterative
    refinement x <- x + LU^-1 (b - A x) (a preconditioned Richardson iteration;
    the correction falls ~30x per sweep between consecutive time steps) until
    the correction is below ``rtol`` times the solution (max norms); if that takes
    more than REFINE_MAX_IT sweeps or stalls, A is factorized afresh.
    """

    def __init__(self, kind: str, enabled: bool = True) -> None:
        self.kind = kind
        self.enabled = enabled
        self.lu: Solve | None = None
        self.factorizations = 0
        self.solves = 0
        self.sweeps = 0

    def solve(
        self,
        A: sp.csr_matrix,
        b: NDArray[np.float64],
        x0: NDArray[np.float64] | None = None,
        rtol: float = 1e-8,
    ) -> NDArray[np.float64]:
        self.solves += 1
        if self.lu is not None and self.enabled:
            x = self.lu(b)
            last = np.inf
            for _ in range(REFINE_MAX_IT):
                self.sweeps += 1
                dx = self.lu(b - A @ x)
                dn = float(np.max(np.abs(dx)))
                x = x + dx
                if dn <= rtol * float(np.max(np.abs(x))):
                    return x
                if not np.isfinite(dn) or dn > 0.6 * last:
                    break
                last = dn
        self.lu = factorize(A, self.kind)
        self.factorizations += 1
        return self.lu(b)
