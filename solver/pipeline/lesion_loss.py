"""The lumped lesion-loss law of the two-way coupling (two_way.py), SI.

The lesion's excess loss over its reference lumen, dp = a Q + b Q^2, with its excess
inertance rho int (1/A - 1/A_ref) dx; and the Poiseuille resistance of a reference
lumen, which the 1D model keeps itself.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import nnls

from solver.geometry import StenosisProfile

if TYPE_CHECKING:
    from solver.axisym import AxisymGeometry


def reference_resistance(
    geom: AxisymGeometry, x_from: float, x_to: float, lesion: tuple[float, float], mu: float
) -> float:
    """Poiseuille resistance 8 mu int dx / (pi r_ref^4) of the reference lumen between
    two 2D sections, Pa s/m^3; across the lesion (x in ``lesion``) the reference radius
    is interpolated linearly between the lesion's ends."""
    x = np.linspace(x_from, x_to, 4001)
    r = np.asarray(geom.radius(x), float)
    lo, hi = lesion
    r_lo, r_hi = (float(v) for v in np.asarray(geom.radius(np.array([lo, hi])), float))
    inside = (x > lo) & (x < hi)
    r[inside] = r_lo + (r_hi - r_lo) * (x[inside] - lo) / (hi - lo)
    return float(np.trapezoid(8.0 * mu / (math.pi * r**4), x))


def excess_inertance(profile: StenosisProfile, rho: float, n: int = 4001) -> float:
    """rho int (1/A - 1/A_ref) dx over the lesion of a segment profile, Pa s^2/m^3."""
    x = np.linspace(profile.lesion_start_m, profile.lesion_end_m, n)
    area = np.asarray(profile.area(x), float)
    ref = math.pi * np.asarray(profile.reference_radius(x), float) ** 2
    return float(rho * np.trapezoid(1.0 / area - 1.0 / ref, x))


def fit_excess_loss(q: ArrayLike, dp: ArrayLike, r_ref: float) -> tuple[float, float, float]:
    """(a, b, rms residual in Pa) of dp - r_ref Q = a Q + b Q^2, a, b >= 0."""
    q = np.asarray(q, float)
    y = np.asarray(dp, float) - r_ref * q
    m = np.column_stack([q, q * q])
    scale = np.array([1.0 / max(q.max(), 1e-30), 1.0 / max(q.max(), 1e-30) ** 2])
    coef, _ = nnls(m * scale, y)
    a, b = coef * scale
    resid = float(np.sqrt(np.mean((m @ np.array([a, b]) - y) ** 2)))
    return float(a), float(b), resid
