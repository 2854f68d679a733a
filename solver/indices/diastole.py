"""Diastolic timing found from a pressure waveform (not from the model's known timings).

On the ensemble-averaged cycle of the (aortic / proximal) pressure, lightly smoothed
with a periodic Savitzky-Golay filter:

1. upstroke: the steepest rise dp/dt of the cycle;
2. end-diastole: the pressure minimum in the quarter cycle before the upstroke
   (the end-diastolic minimum before the next upstroke, Sen et al. 2012);
3. systolic peak: the pressure maximum in the half cycle after end-diastole;
4. dicrotic notch (aortic valve closure, start of diastole): after the steepest fall
   that follows the systolic peak, the first local pressure minimum (the incisura);
   where the waveform has no true minimum there, the point of largest curvature
   d2p/dt2, where the fall is arrested.

Diastole runs from the notch to the next end-diastole. The iFR wave-free period
starts 25 % of the way into diastole and ends 5 ms before its end.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import savgol_filter

from solver.indices.cycles import FoldedCycle, fold
from solver.indices.errors import WaveformError

SMOOTHING_WINDOW_S: float = 0.03
"""Savitzky-Golay window, s: short against the notch (~50-100 ms wide), long against noise."""

MIN_PULSE_PRESSURE: float = 2.0
"""Smallest pulse pressure (max - min over the cycle, input units: mmHg) that has a
detectable diastole; a flatter waveform is rejected."""

WAVE_FREE_START_FRACTION: float = 0.25
WAVE_FREE_END_MARGIN_S: float = 0.005


@dataclass(frozen=True)
class DiastoleTiming:
    """Cycle landmarks, s, as times within the folded cycle (0 <= t < period; the
    end-diastole is given after the notch, so it may exceed the period: it wraps).

    Attributes:
        period_s: cardiac period.
        upstroke_s: steepest pressure rise.
        systolic_peak_s: systolic pressure maximum.
        notch_s: dicrotic notch = start of diastole.
        end_diastole_s: end-diastolic minimum = end of diastole (> notch_s).
        t0_s: where cycle time 0 lies on the input record's time axis.
    """

    period_s: float
    upstroke_s: float
    systolic_peak_s: float
    notch_s: float
    end_diastole_s: float
    t0_s: float = 0.0

    @property
    def diastole_s(self) -> float:
        """Length of diastole, s."""
        return self.end_diastole_s - self.notch_s

    def wave_free_window(self) -> tuple[float, float]:
        """iFR window (start, end) in cycle time, s (Sen et al. 2012)."""
        start = self.notch_s + WAVE_FREE_START_FRACTION * self.diastole_s
        end = self.end_diastole_s - WAVE_FREE_END_MARGIN_S
        if end <= start:
            raise WaveformError(
                f"diastole of {self.diastole_s * 1e3:.0f} ms is too short for a wave-free period"
            )
        return start, end

    def on_record(self, cycle_time_s: float) -> float:
        """A cycle time mapped onto the input record's time axis (the last cycle), s."""
        return self.t0_s + cycle_time_s


# np.argmin or np.argmax
_ArgExtremum = Callable[[NDArray[np.float64]], np.intp]


def _smooth(y: NDArray[np.float64], dt: float, deriv: int = 0) -> NDArray[np.float64]:
    win = max(5, int(round(SMOOTHING_WINDOW_S / dt)) | 1)
    win = min(win, (y.size // 2) | 1)
    return savgol_filter(y, win, 3, deriv=deriv, delta=dt, mode="wrap")


def _arg_in(values: NDArray[np.float64], start: int, stop: int, fn: _ArgExtremum) -> int:
    """Index (absolute, may exceed the cycle length) of fn over periodic range [start, stop)."""
    n = values.size
    idx = np.arange(start, stop)
    return int(idx[fn(values[idx % n])])


def _vertex(values: NDArray[np.float64], i: int, fn: _ArgExtremum) -> float:
    """Sub-sample position of the extremum at index i (parabola through i-1, i, i+1)."""
    n = values.size
    ym, y0, yp = values[(i - 1) % n], values[i % n], values[(i + 1) % n]
    den = ym - 2.0 * y0 + yp
    if den == 0.0:
        return float(i)
    return float(i) + float(np.clip(0.5 * (ym - yp) / den, -0.5, 0.5))


def timing_from_cycle(cycle: FoldedCycle, index: int = 0) -> DiastoleTiming:
    """Find the diastolic landmarks of signal ``index`` of a folded cycle."""
    p_raw = cycle.signals[index]
    n = p_raw.size
    dt = cycle.dt_s
    pulse = float(np.max(p_raw) - np.min(p_raw))
    if pulse < MIN_PULSE_PRESSURE:
        raise WaveformError(
            f"pressure waveform is flat (pulse pressure {pulse:.2f} < {MIN_PULSE_PRESSURE} mmHg): "
            "no systole or diastole can be found in it"
        )
    p = _smooth(p_raw, dt)
    dp = _smooth(p_raw, dt, deriv=1)
    d2p = _smooth(p_raw, dt, deriv=2)
    q = lambda frac: max(2, int(round(frac * n)))  # noqa: E731  (samples in a cycle fraction)

    up = int(np.argmax(dp))
    ed = _arg_in(p, up - q(0.25), up + 1, np.argmin)  # may be negative: periodic
    peak = _arg_in(p, ed, ed + q(0.5), np.argmax)
    next_ed = ed + n
    steep = _arg_in(dp, peak, min(peak + q(0.4), next_ed), np.argmin)
    search_end = min(steep + q(0.2), next_ed - q(0.1))
    if search_end <= steep + 1:
        raise WaveformError("no diastole found after the systolic peak: check the waveform")
    idx = np.arange(steep, search_end)
    rising = np.nonzero((dp[idx[:-1] % n] < 0.0) & (dp[idx[1:] % n] >= 0.0))[0]
    if rising.size:  # a true incisura: sub-sample zero crossing of dp/dt
        i = int(idx[rising[0]])
        a, b = dp[i % n], dp[(i + 1) % n]
        notch = i + float(-a / (b - a))
    else:  # no minimum: where the fall is arrested most sharply
        notch = _vertex(d2p, _arg_in(d2p, steep, search_end, np.argmax), np.argmax)
    if p[int(round(notch)) % n] - p[ed % n] < 0.0:
        raise WaveformError("dicrotic notch found below end-diastolic pressure: check the waveform")
    next_ed_f = _vertex(p, next_ed, np.argmin)

    base = np.floor(notch / n) * n  # express the notch inside [0, period)
    return DiastoleTiming(
        period_s=cycle.period_s,
        upstroke_s=(_vertex(dp, up, np.argmax) % n) * dt,
        systolic_peak_s=(_vertex(p, peak, np.argmax) % n) * dt,
        notch_s=(notch - base) * dt,
        end_diastole_s=(next_ed_f - base) * dt,
        t0_s=cycle.t0_s,
    )


def find_diastole(t_s: ArrayLike, p: ArrayLike, period_s: float) -> DiastoleTiming:
    """Diastolic landmarks of a pressure record (mmHg) over >= 1 whole period."""
    return timing_from_cycle(fold(t_s, p, period_s=period_s, names=("pressure",)))
