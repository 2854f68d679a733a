"""Grid-independence study: observed order and grid convergence index (GCI).

Pure functions follow Celik, Ghia, Roache, Freitas, Coleman & Raad 2008,
"Procedure for estimation and reporting of uncertainty due to discretization in
CFD applications", J Fluids Eng 130:078001 (the ASME V&V procedure):

1. representative cell size h = (A / N)^(1/2) in 2D (A the domain area, or 1);
2. three grids h1 < h2 < h3 (1 finest), ratios r21 = h2/h1, r32 = h3/h2;
3. eps32 = phi3 - phi2, eps21 = phi2 - phi1, s = sign(eps32/eps21);
   apparent order p = |ln|eps32/eps21| + q(p)| / ln r21,
   q(p) = ln[(r21^p - s) / (r32^p - s)], solved by fixed-point iteration;
4. extrapolated value phi_ext21 = (r21^p phi1 - phi2) / (r21^p - 1);
5. approximate relative error e_a21 = |(phi1 - phi2)/phi1|, extrapolated relative
   error e_ext21 = |(phi_ext21 - phi1)/phi_ext21|, and the fine-grid convergence
   index GCI_fine21 = 1.25 e_a21 / (r21^p - 1).

s < 0 flags oscillatory convergence (reported, the formulas still apply with |.|).

:func:`run_grid_study` drives :func:`solver.axisym.solve_steady` over mesh levels and
returns a :class:`GridStudy` (per-level values, errors against the finest level,
observed order and GCI of the three finest levels, and the recommended level: the
coarsest whose pressure drop is within ``tolerance`` of the finest).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from solver.axisym import AxisymGeometry, AxisymSettings
    from solver.rheology import ViscosityModel

SAFETY_FACTOR_THREE_GRIDS = 1.25
"""Fs of Celik et al. 2008 for a three-grid study."""


@dataclass(frozen=True)
class GCIResult:
    """Celik et al. 2008 step 3-5 quantities for one variable (grids 1 finest)."""

    phi: tuple[float, float, float]
    h: tuple[float, float, float]
    r21: float
    r32: float
    order: float
    extrapolated: float
    e_a21: float
    e_ext21: float
    gci_fine21: float
    gci_coarse32: float
    oscillatory: bool
    converged_iteration: bool

    def asymptotic_ratio(self) -> float:
        """GCI_32 / (r21^p GCI_21): ~1 in the asymptotic range."""
        return self.gci_coarse32 / (self.r21**self.order * self.gci_fine21)


def representative_size(n_cells: float, area: float = 1.0, dim: int = 2) -> float:
    """h = (area / N)^(1/dim)."""
    if n_cells <= 0:
        raise ValueError("n_cells must be positive")
    return float((area / n_cells) ** (1.0 / dim))


def observed_order(
    phi: Sequence[float],
    h: Sequence[float],
    *,
    tol: float = 1e-12,
    max_iter: int = 500,
) -> tuple[float, bool]:
    """Apparent order p from three solutions ``phi`` on sizes ``h`` (both finest first).

    Returns (p, iteration_converged). Raises ValueError for h not strictly increasing
    or a zero difference (no order can be inferred).
    """
    phi1, phi2, phi3 = (float(v) for v in phi)
    h1, h2, h3 = (float(v) for v in h)
    if not (0.0 < h1 < h2 < h3):
        raise ValueError("h: grid sizes must satisfy 0 < h1 < h2 < h3 (finest first)")
    r21, r32 = h2 / h1, h3 / h2
    eps21, eps32 = phi2 - phi1, phi3 - phi2
    if eps21 == 0.0 or eps32 == 0.0:
        raise ValueError("phi: two grids give identical values; the order is undefined")
    ratio = eps32 / eps21
    s = 1.0 if ratio > 0 else -1.0
    log_ratio = math.log(abs(ratio))
    p = abs(log_ratio) / math.log(r21)  # constant-ratio starting guess
    for _ in range(max_iter):
        num, den = r21**p - s, r32**p - s
        q = 0.0 if num <= 0.0 or den <= 0.0 else math.log(num / den)
        p_new = abs(log_ratio + q) / math.log(r21)
        if abs(p_new - p) <= tol * max(1.0, p):
            return p_new, True
        p = p_new
    return p, False


def gci(
    phi: Sequence[float],
    n_cells: Sequence[float] | None = None,
    *,
    h: Sequence[float] | None = None,
    area: float = 1.0,
    dim: int = 2,
    safety_factor: float = SAFETY_FACTOR_THREE_GRIDS,
) -> GCIResult:
    """Celik et al. 2008 GCI from three solutions, finest first.

    Give either ``n_cells`` (cell counts, finest first) or ``h`` directly.
    """
    if h is None:
        if n_cells is None:
            raise ValueError("give n_cells or h")
        h = [representative_size(n, area, dim) for n in n_cells]
    h1, h2, h3 = (float(v) for v in h)
    phi1, phi2, phi3 = (float(v) for v in phi)
    p, ok = observed_order((phi1, phi2, phi3), (h1, h2, h3))
    r21, r32 = h2 / h1, h3 / h2
    ext21 = (r21**p * phi1 - phi2) / (r21**p - 1.0)
    e_a21 = abs((phi1 - phi2) / phi1)
    e_a32 = abs((phi2 - phi3) / phi2)
    e_ext21 = abs((ext21 - phi1) / ext21)
    return GCIResult(
        phi=(phi1, phi2, phi3),
        h=(h1, h2, h3),
        r21=r21,
        r32=r32,
        order=p,
        extrapolated=ext21,
        e_a21=e_a21,
        e_ext21=e_ext21,
        gci_fine21=safety_factor * e_a21 / (r21**p - 1.0),
        gci_coarse32=safety_factor * e_a32 / (r32**p - 1.0),
        oscillatory=(phi3 - phi2) / (phi2 - phi1) < 0.0,
        converged_iteration=ok,
    )


def relative_errors(values: Sequence[float]) -> list[float]:
    """|phi_i - phi_finest| / |phi_finest| (the last value is the finest)."""
    v = np.asarray(values, dtype=float)
    return [float(e) for e in np.abs(v - v[-1]) / abs(v[-1])]


def pick_level(levels: Sequence[int], values: Sequence[float], tolerance: float) -> int:
    """Coarsest level whose value and every finer one's is within ``tolerance`` of the next.

    Levels are ordered coarse to fine; the criterion is the change under one
    refinement, |phi_k - phi_(k+1)| / |phi_(k+1)| < tolerance, required from k on.
    The finest level is returned when no coarser one qualifies.
    """
    lv = list(levels)
    v = np.asarray(values, dtype=float)
    change = np.abs(v[:-1] - v[1:]) / np.abs(v[1:])
    chosen = lv[-1]
    for k in range(len(lv) - 2, -1, -1):
        if change[k] < tolerance:
            chosen = lv[k]
        else:
            break
    return chosen


# --------------------------------------------------------------------------- runner


@dataclass
class LevelResult:
    """One mesh level of a study."""

    level: int
    n_elements: int
    n_unknowns: int
    pressure_drop_pa: float
    peak_velocity_m_s: float
    wall_time_s: float


@dataclass
class GridStudy:
    """Per-level results (coarse to fine), errors against the finest, order and GCI."""

    levels: list[LevelResult]
    tolerance: float
    recommended_level: int
    pressure_drop_error: list[float] = field(default_factory=list)
    peak_velocity_error: list[float] = field(default_factory=list)
    pressure_drop_gci: GCIResult | None = None
    peak_velocity_gci: GCIResult | None = None
    description: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def table(self) -> str:
        """Plain-text table for the CLI."""
        lines = [
            f"{'level':>5} {'elements':>9} {'unknowns':>9} {'dp [Pa]':>12} {'err dp':>9} "
            f"{'v_peak [m/s]':>13} {'err v':>9} {'time [s]':>9}"
        ]
        for lr, edp, ev in zip(
            self.levels, self.pressure_drop_error, self.peak_velocity_error, strict=True
        ):
            lines.append(
                f"{lr.level:>5d} {lr.n_elements:>9d} {lr.n_unknowns:>9d} "
                f"{lr.pressure_drop_pa:>12.4f} {100 * edp:>8.3f}% "
                f"{lr.peak_velocity_m_s:>13.5f} {100 * ev:>8.3f}% {lr.wall_time_s:>9.2f}"
            )
        for name, g in (
            ("pressure drop", self.pressure_drop_gci),
            ("peak velocity", self.peak_velocity_gci),
        ):
            if g is None:
                continue
            lines.append(
                f"{name}: observed order p = {g.order:.2f}, extrapolated {g.extrapolated:.6g}, "
                f"GCI_fine = {100 * g.gci_fine21:.3f}%, e_ext = {100 * g.e_ext21:.3f}%"
                + (" (oscillatory)" if g.oscillatory else "")
            )
        lines.append(
            f"recommended level: {self.recommended_level} (pressure drop changes < "
            f"{100 * self.tolerance:g}% under refinement)"
        )
        return "\n".join(lines)


def _result_value(res: Any, *names: str) -> float:
    """The first of ``names`` that ``res`` has, called if it is a method. Duck-typed on
    purpose (``Any``): a :class:`~solver.axisym.SteadyResult` has ``pressure_drop_pa`` as a
    method, the tests' stand-in results as a plain attribute."""
    for n in names:
        if hasattr(res, n):
            v = getattr(res, n)
            return float(v() if callable(v) else v)
    raise AttributeError(f"solver result has none of {names}")


def study_from_levels(
    levels: list[LevelResult], tolerance: float = 0.01, description: str = ""
) -> GridStudy:
    """Assemble a :class:`GridStudy` from per-level results (coarse to fine)."""
    if len(levels) < 2:
        raise ValueError("levels: a grid study needs at least two mesh levels (three for GCI)")
    levels = sorted(levels, key=lambda lr: lr.level)
    dp = [lr.pressure_drop_pa for lr in levels]
    vp = [lr.peak_velocity_m_s for lr in levels]
    study = GridStudy(
        levels=levels,
        tolerance=tolerance,
        recommended_level=pick_level([lr.level for lr in levels], dp, tolerance),
        pressure_drop_error=relative_errors(dp),
        peak_velocity_error=relative_errors(vp),
        description=description,
    )
    if len(levels) >= 3:
        fine = levels[-3:][::-1]  # finest first
        n = [lr.n_elements for lr in fine]
        for attr, key in (
            ("pressure_drop_gci", "pressure_drop_pa"),
            ("peak_velocity_gci", "peak_velocity_m_s"),
        ):
            try:
                setattr(study, attr, gci([getattr(lr, key) for lr in fine], n))
            except ValueError:
                setattr(study, attr, None)
    return study


def run_grid_study(
    geometry: AxisymGeometry,
    flow_m3_s: float,
    model: ViscosityModel,
    levels: Sequence[int] = (0, 1, 2, 3),
    *,
    tolerance: float = 0.01,
    settings_factory: Callable[[int], AxisymSettings] | None = None,
    pressure_sections_m: tuple[float, float] | None = None,
    progress: Callable[[int, LevelResult], None] | None = None,
) -> GridStudy:
    """Steady solves of ``geometry`` at ``flow_m3_s`` with ``model`` on each mesh level.

    The pressure drop is the section-averaged p(x_a) - p(x_b) between
    ``pressure_sections_m`` (default: inlet and outlet of the geometry).
    """
    from solver.axisym import AxisymSettings, solve_steady

    if len(levels) < 3:
        raise ValueError("levels: give at least three mesh levels for an observed order and GCI")
    make = settings_factory or (lambda lv: AxisymSettings(mesh_level=lv))
    out: list[LevelResult] = []
    for lv in sorted(levels):
        try:
            res = solve_steady(geometry, flow_m3_s, model, make(lv))
        except Exception as exc:
            reason = getattr(exc, "reason", None) or str(exc)
            raise RuntimeError(f"grid study, mesh level {lv}: {reason}") from exc
        if pressure_sections_m is None:
            dp = _result_value(res, "pressure_drop_pa")
        else:
            xa, xb = pressure_sections_m
            dp = float(res.pressure_at(xa)) - float(res.pressure_at(xb))
        lr = LevelResult(
            level=int(lv),
            n_elements=int(_result_value(res, "n_elements")),
            n_unknowns=int(_result_value(res, "n_unknowns", "n_dofs")),
            pressure_drop_pa=dp,
            peak_velocity_m_s=_result_value(res, "peak_velocity_m_s"),
            wall_time_s=_result_value(res, "wall_time_s"),
        )
        out.append(lr)
        if progress is not None:
            progress(int(lv), lr)
    return study_from_levels(out, tolerance)


def plot_grid_study(study: GridStudy, path: str) -> None:
    """Figure like the method paper's Figure 6: peak velocity and pressure drop against
    element count, with the relative error against the finest mesh."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = [lr.n_elements for lr in study.levels]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, err, label in (
        (axes[0], "peak_velocity_m_s", study.peak_velocity_error, "peak velocity [m/s]"),
        (axes[1], "pressure_drop_pa", study.pressure_drop_error, "pressure drop [Pa]"),
    ):
        vals = [getattr(lr, key) for lr in study.levels]
        ax.plot(n, vals, "o-", color="C0")
        ax.set_xscale("log")
        ax.set_xlabel("number of elements")
        ax.set_ylabel(label, color="C0")
        ax2 = ax.twinx()
        ax2.plot(n[:-1], [100 * e for e in err[:-1]], "s--", color="C3")
        ax2.set_ylabel("error vs finest [%]", color="C3")
        for lr, v in zip(study.levels, vals, strict=True):
            ax.annotate(
                f"L{lr.level}", (lr.n_elements, v), textcoords="offset points", xytext=(4, 4)
            )
    fig.suptitle(study.description or "grid independence")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
