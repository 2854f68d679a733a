"""Pressure-ratio indices and the trans-lesion pressure drop, from Pa(t) and Pd(t).

Definitions (LITERATURE.md; Pijls et al. 1996; Sen et al. 2012):

- FFR: mean Pd / mean Pa over whole cycles at maximal hyperaemia;
- resting Pd/Pa: the same ratio at rest;
- iFR: mean Pd / mean Pa over the wave-free period at rest (from 25 % of the way
  into diastole to 5 ms before its end);
- dPR: mean Pd / mean Pa over the whole of diastole at rest;
- pressure drop dp(t) = Pa(t) - Pd(t): its whole-cycle mean and its peak.

Ratios are ratios of means (not means of the instantaneous ratio), as the
clinical definitions. Pressures in mmHg, times in s. The diastole is found on the
``timing`` pressure (default Pa): the aortic / guide-catheter pressure in the clinic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from solver.indices.cycles import FoldedCycle, fold
from solver.indices.diastole import DiastoleTiming, timing_from_cycle
from solver.indices.errors import WaveformError


@dataclass(frozen=True)
class RestIndices:
    """Resting indices: iFR, dPR, whole-cycle Pd/Pa, pressure drop (mmHg)."""

    ifr: float
    dpr: float
    pd_pa: float
    mean_pa_mmhg: float
    mean_pd_mmhg: float
    mean_pressure_drop_mmhg: float
    peak_pressure_drop_mmhg: float
    timing: DiastoleTiming


@dataclass(frozen=True)
class HyperaemiaIndices:
    """Hyperaemic indices: FFR and pressure drop (mmHg)."""

    ffr: float
    mean_pa_mmhg: float
    mean_pd_mmhg: float
    mean_pressure_drop_mmhg: float
    peak_pressure_drop_mmhg: float


def _fold(
    t_s: ArrayLike,
    pa: ArrayLike,
    pd: ArrayLike,
    period_s: float,
    timing: ArrayLike | None = None,
) -> FoldedCycle:
    signals = [pa, pd] + ([timing] if timing is not None else [])
    names = ("Pa", "Pd", "timing pressure")[: len(signals)]
    cyc = fold(t_s, *signals, period_s=period_s, names=names)
    if cyc.mean(0) <= 0.0:
        raise WaveformError(f"mean Pa must be positive, got {cyc.mean(0):.3g} mmHg")
    return cyc


def _ratio(cyc: FoldedCycle, start: float, end: float) -> float:
    return cyc.window_mean(1, start, end) / cyc.window_mean(0, start, end)


def whole_cycle_ratio(t_s: ArrayLike, pa: ArrayLike, pd: ArrayLike, period_s: float) -> float:
    """mean Pd / mean Pa over the whole cycles of the record."""
    cyc = _fold(t_s, pa, pd, period_s)
    return cyc.mean(1) / cyc.mean(0)


def ffr(t_s: ArrayLike, pa: ArrayLike, pd: ArrayLike, period_s: float) -> float:
    """Fractional flow reserve: whole-cycle mean Pd / mean Pa (a hyperaemic record)."""
    return whole_cycle_ratio(t_s, pa, pd, period_s)


def ifr(
    t_s: ArrayLike,
    pa: ArrayLike,
    pd: ArrayLike,
    period_s: float,
    timing: ArrayLike | None = None,
) -> float:
    """Instantaneous wave-free ratio of a resting record."""
    cyc = _fold(t_s, pa, pd, period_s, timing)
    win = timing_from_cycle(cyc, 2 if timing is not None else 0).wave_free_window()
    return _ratio(cyc, *win)


def dpr(
    t_s: ArrayLike,
    pa: ArrayLike,
    pd: ArrayLike,
    period_s: float,
    timing: ArrayLike | None = None,
) -> float:
    """Diastolic pressure ratio (whole diastole) of a resting record."""
    cyc = _fold(t_s, pa, pd, period_s, timing)
    tm = timing_from_cycle(cyc, 2 if timing is not None else 0)
    return _ratio(cyc, tm.notch_s, tm.end_diastole_s)


def pressure_drop(
    t_s: ArrayLike, pa: ArrayLike, pd: ArrayLike, period_s: float
) -> tuple[float, float]:
    """(mean, peak) of Pa - Pd over the whole cycles, in the input unit (mmHg)."""
    cyc = _fold(t_s, pa, pd, period_s)
    dp = cyc.signals[0] - cyc.signals[1]
    return float(np.mean(dp)), float(np.max(dp))


def rest_indices(
    t_s: ArrayLike,
    pa: ArrayLike,
    pd: ArrayLike,
    period_s: float,
    timing: ArrayLike | None = None,
) -> RestIndices:
    """All resting indices of one record (diastole found once)."""
    cyc = _fold(t_s, pa, pd, period_s, timing)
    tm = timing_from_cycle(cyc, 2 if timing is not None else 0)
    dp = cyc.signals[0] - cyc.signals[1]
    return RestIndices(
        ifr=_ratio(cyc, *tm.wave_free_window()),
        dpr=_ratio(cyc, tm.notch_s, tm.end_diastole_s),
        pd_pa=cyc.mean(1) / cyc.mean(0),
        mean_pa_mmhg=cyc.mean(0),
        mean_pd_mmhg=cyc.mean(1),
        mean_pressure_drop_mmhg=float(np.mean(dp)),
        peak_pressure_drop_mmhg=float(np.max(dp)),
        timing=tm,
    )


def hyperaemia_indices(
    t_s: ArrayLike, pa: ArrayLike, pd: ArrayLike, period_s: float
) -> HyperaemiaIndices:
    """All hyperaemic indices of one record."""
    cyc = _fold(t_s, pa, pd, period_s)
    dp = cyc.signals[0] - cyc.signals[1]
    return HyperaemiaIndices(
        ffr=cyc.mean(1) / cyc.mean(0),
        mean_pa_mmhg=cyc.mean(0),
        mean_pd_mmhg=cyc.mean(1),
        mean_pressure_drop_mmhg=float(np.mean(dp)),
        peak_pressure_drop_mmhg=float(np.max(dp)),
    )
