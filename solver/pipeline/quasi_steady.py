"""Quasi-steady 2D lesion model: steady 2D solves characterise the lesion, the cycle
is then rebuilt from the 1D inflow.

For one rheology, steady 2D solutions at a few flow rates spanning the cycle's range
(both conditions) give the section-pressure differences dp_ab(Q) = p(x_a) - p(x_b)
(measuring points) and dp_bo(Q) = p(x_b) - p(outlet). Over the cycle:

    Pd(t) = p_out(t) + dp_bo(Q(t)) + L_bo dQ/dt
    Pa(t) = Pd(t)    + dp_ab(Q(t)) + L_ab dQ/dt

with the lumen inertance L = rho * integral dx / A(x) between the sections (the
unsteady term of the 1D momentum balance). dp(Q) is interpolated monotonically
(PCHIP) through the solved points and (0, 0); a negative flow uses -dp(|Q|) (the
lesion taken as symmetric for the small reversed flows of early systole).

The outlet. The 1D pressure handed to the 2D outlet is that of a 1D model, which
knows no jet: its lesion loss (Borda-Carnot) is taken as fully recovered. In the 2D
model the jet of a severe lesion at hyperaemic flow is still recirculating at the
outlet (laminar reattachment lies 10-25 diameters downstream), and the pressure there
is still rising. So the 1D pressure is matched to the 2D outlet pressure *plus the
recovery still to come* (momentum balance to a Poiseuille far field,
:meth:`solver.axisym.SteadyResult.recovered_pressure_at`). Measured on the 70 %/10 mm
lesion (steady, level 0; p(x_b) minus the far-field pressure): at 2.7 ml/s the outlet
at 6 / 12 / 20 / 30 diameters past x_b gives -2.49 / -4.44 / -5.90 / -6.16 mmHg
uncorrected and -5.62 / -6.23 / -6.53 / -6.26 mmHg with the recovery. At 1.4 ml/s it
gives -0.94 / -1.18 / -0.98 / -0.63 uncorrected and -1.24 / -1.23 / -0.98 / -0.63 with
it. The 20 and 30 diameter values also include the Poiseuille friction past the
reattachment, 0.38 and 0.70 mmHg at 1.4 ml/s.

Why: FFR and Pd/Pa are cycle means, to which the linear inertance term contributes
nothing, and iFR's wave-free window is the part of diastole where the flow is
nearly steady; the steady 2D solve keeps the separation and jet losses that the 1D
area profile misses (2D axisymmetric steady flow gave FFR diagnostic accuracy 0.99
against 3D unsteady on 200 idealised geometries, J Biomech 2019;82:313 --
LITERATURE.md). What is lost: the lag of the separation zone behind the flow
(Womersley number ~ 2-3 in the LAD). ``numerics.axisym_mode = "transient"`` runs
the time-stepped model instead.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PchipInterpolator

from solver.pipeline.errors import CaseFailed
from solver.stop import StopFlag

if TYPE_CHECKING:
    from solver.axisym import AxisymGeometry, AxisymSettings, SteadyResult
    from solver.rheology import ViscosityModel

FLOW_FRACTIONS: tuple[float, ...] = (0.15, 0.4, 0.7, 1.0)
"""Steady solves at these fractions of the cycle's largest |Q| (both conditions)."""


THROAT_RE_MAX: float = 1500.0
"""Flows whose throat Reynolds number (mean throat velocity, throat diameter, the
model's high-shear viscosity) exceeds this are not solved steadily; the curve is
extrapolated there instead. 1500 is the top of the range the 2D model is required to
handle (a 70-90 % stenosis at hyperaemic flow). Up to it the steady Newton solves of
the seed study's 40, 50 and 70 % lesions converge for all four rheologies at mesh
level 0 (measured; the peak hyperaemic flow of the 70 %/10 mm lesion is at Re ~1490).
Above it a steady laminar jet is not what the flow does. At the earlier limit of 1000
the FFR of those lesions differed by at most 0.002 from this one's, so the dp = aQ +
bQ^2 extrapolation is accurate where it is still used."""


def throat_reynolds(
    q_m3_s: NDArray[np.float64], throat_radius_m: float, rho: float, mu: float
) -> NDArray[np.float64]:
    """4 rho Q / (pi d mu) at the throat."""
    return 4.0 * rho * np.asarray(q_m3_s, float) / (np.pi * 2.0 * throat_radius_m * mu)


def inertance(geom: AxisymGeometry, x_a: float, x_b: float, rho: float, n: int = 2001) -> float:
    """rho * integral_{x_a}^{x_b} dx / A(x) of the 2D lumen, Pa s^2 / m^3."""
    x = np.linspace(x_a, x_b, n)
    area = np.pi * np.asarray(geom.radius(x), float) ** 2
    return float(rho * np.trapezoid(1.0 / area, x))


class PressureDropCurve:
    """Monotone dp(Q) through (0, 0) and the solved points, odd-extended to Q < 0.

    Above the largest solved flow, dp = a Q + b Q^2 fitted (least squares) to the
    solved points: the viscous plus convective form of a stenosis loss (Young & Tsai
    1973), used where the steady 2D solve does not converge.
    """

    def __init__(self, q: np.ndarray, dp: np.ndarray) -> None:
        order = np.argsort(q)
        qq = np.concatenate([[0.0], np.asarray(q, float)[order]])
        dd = np.concatenate([[0.0], np.asarray(dp, float)[order]])
        self.q_max = float(qq[-1])
        self._f = PchipInterpolator(qq, dd, extrapolate=False)
        m = np.column_stack([qq[1:], qq[1:] ** 2])
        self.ab = np.linalg.lstsq(m, dd[1:], rcond=None)[0]
        # continuous join at q_max: shift the quadratic to the last solved point
        self._shift = float(dd[-1] - (self.ab[0] * qq[-1] + self.ab[1] * qq[-1] ** 2))

    def _pos(self, q: np.ndarray) -> np.ndarray:
        inside = q <= self.q_max
        out = np.empty_like(q)
        out[inside] = self._f(q[inside])
        qo = q[~inside]
        out[~inside] = self.ab[0] * qo + self.ab[1] * qo**2 + self._shift
        return out

    def __call__(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, float)
        return np.sign(q) * self._pos(np.abs(q))


def characterise(
    geom: AxisymGeometry,
    model: ViscosityModel,
    settings: AxisymSettings,
    flows: NDArray[np.float64],
    x_a: float,
    x_b: float,
    outlet_resistance: float = 0.0,
    stop: StopFlag | None = None,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    list[SteadyResult],
    float,
    str | None,
]:
    """Steady solves at increasing flows until one fails (>= 2 must succeed):
    (flows solved, dp_ab, dp_bo, results, wall s, failure reason or None).

    dp_bo is p(x_b) minus the far-field-equivalent pressure at the section where the
    1D outlet pressure is taken: the recovered outlet pressure plus
    ``outlet_resistance`` x Q, the Poiseuille loss of the stretch of 2D extension that
    lies beyond that section (Pa s/m^3; 0 when the 2D outlet is that section).
    ``stop``: checked by every steady solve (each Newton iteration)."""
    from solver.axisym import SolverDivergedError, solve_steady

    x_out = geom.x_end_m
    done, dab, dbo, results = [], [], [], []
    reason = None
    t0 = time.perf_counter()
    for q in np.sort(np.asarray(flows, float)):
        try:
            res = solve_steady(geom, float(q), model, settings, stop=stop)
        except SolverDivergedError as exc:
            reason = exc.reason
            break
        pa, pb = (float(res.pressure_at(x)) for x in (x_a, x_b))
        po = float(res.recovered_pressure_at(x_out)) + outlet_resistance * float(q)
        done.append(float(q))
        dab.append(pa - pb)
        dbo.append(pb - po)
        results.append(res)
    if len(done) < 2:
        raise CaseFailed(
            f"2D steady solves ({model.name}) failed below {flows[min(len(done), len(flows) - 1)] * 1e6:.2f} "
            f"ml/s: {reason}; try numerics.axisym_mode = 'transient'"
        )
    return np.array(done), np.array(dab), np.array(dbo), results, time.perf_counter() - t0, reason


def rebuild(
    t_s: np.ndarray,
    period_s: float,
    q: np.ndarray,
    p_out: np.ndarray,
    dp_ab: PressureDropCurve,
    dp_bo: PressureDropCurve,
    l_ab: float,
    l_bo: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(Pa, Pd) over the cycle, Pa, from the inflow and the outlet pressure."""
    n = q.size
    dt = period_s / n
    dqdt = (np.roll(q, -1) - np.roll(q, 1)) / (2.0 * dt)  # periodic central difference
    pd = p_out + dp_bo(q) + l_bo * dqdt
    pa = pd + dp_ab(q) + l_ab * dqdt
    return pa, pd
