"""Heart-driven waveforms: aortic-root pressure (inlet) and left-ventricular pressure.

The aortic-root pressure is built from sigmoid functions, as in the method paper
(Roy et al., section 2.1.2, which gives no formula; the construction below is ours):

- a sigmoid upstroke when the aortic valve opens, followed by a slow systolic
  decline (ejection);
- a falling sigmoid at aortic valve closure (the incisura, dicrotic notch);
- a rising sigmoid just after it (the dicrotic wave) carrying an exponential
  diastolic decay that reaches the end-diastolic minimum at the next upstroke.

The normalised shape is scaled so that its maximum is the systolic and its
minimum the diastolic pressure. Timing scales with heart rate: left-ventricular
ejection time LVET = 0.413 - 0.0017 HR s (Weissler et al. 1968, Circulation
37:149, men), isovolumic contraction 0.045 s and isovolumic relaxation 0.07 s
(typical adult values, Guyton & Hall ch. 9), both shortened in proportion when
the period is short.

The left-ventricular pressure is consistent with it: it rises from the
end-diastolic pressure during isovolumic contraction, follows the aortic
pressure during ejection (valve open), falls during isovolumic relaxation and
stays near zero (2 to 8 mmHg) during filling. It drives the intramyocardial
pressure of the coronary outlets.

The cycle starts (t = 0) at the onset of isovolumic contraction. The timing in
:class:`CardiacTiming` is for the model's own use (coronary Pim); diastole for
the clinical indices must be found from the pressure waveform itself.

All times in s, pressures in Pa.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver.units import MMHG_TO_PA

LV_EARLY_DIASTOLIC_MMHG: float = 2.0
"""LV pressure just after isovolumic relaxation (near zero, typical adult)."""
LV_END_DIASTOLIC_MMHG: float = 8.0
"""LV end-diastolic pressure (normal 5-12 mmHg)."""


@dataclass(frozen=True)
class CardiacTiming:
    """Cardiac-cycle events, s from the onset of isovolumic contraction."""

    period_s: float
    valve_open_s: float
    """Aortic valve opening: end of isovolumic contraction, start of the upstroke."""
    valve_close_s: float
    """Aortic valve closure (dicrotic notch): end of systole."""
    relaxation_end_s: float
    """End of isovolumic relaxation (LV pressure near zero)."""

    @classmethod
    def from_heart_rate(cls, heart_rate_bpm: float) -> CardiacTiming:
        if not 20.0 <= heart_rate_bpm <= 250.0:
            raise ValueError(f"heart_rate_bpm {heart_rate_bpm} outside 20..250")
        period = 60.0 / heart_rate_bpm
        lvet = float(np.clip(0.413 - 0.0017 * heart_rate_bpm, 0.15, 0.42 * period))
        shrink = min(1.0, period / 0.857)  # shorten isovolumic phases at high rate
        ivc = 0.045 * shrink
        ivr = 0.07 * shrink
        return cls(period, ivc, ivc + lvet, ivc + lvet + ivr)


def _sigmoid(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def _aortic_shape(t: NDArray[np.float64], tm: CardiacTiming) -> NDArray[np.float64]:
    """Un-normalised aortic shape over one period, t in [0, T)."""
    T = tm.period_s
    lvet = tm.valve_close_s - tm.valve_open_s
    tau_up = 0.012 * lvet / 0.29  # upstroke 10-90 % in ~50 ms at rest
    tau_notch = 0.004
    t_up = tm.valve_open_s + 3.0 * tau_up
    # systolic part: rise, slow decline, fall at valve closure; zero at t = 0
    x0 = (0.0 - t_up) / tau_up
    rise = (_sigmoid((t - t_up) / tau_up) - _sigmoid(np.asarray(x0))) / (
        1.0 - _sigmoid(np.asarray(x0))
    )
    decline = 1.0 - 0.28 * np.clip((t - t_up) / lvet, 0.0, None)
    fall = 1.0 - _sigmoid((t - tm.valve_close_s) / tau_notch)
    systolic = rise * decline * fall
    # diastolic part: dicrotic wave after the notch, exponential decay to zero at the
    # next upstroke (s measured from the notch, wrapping around the period)
    s = np.mod(t - tm.valve_close_s, T)
    t_dia = T - tm.valve_close_s + t_up
    tau_d = 0.45 * (T - lvet)
    decay = (np.exp(-s / tau_d) - np.exp(-t_dia / tau_d)) / (1.0 - np.exp(-t_dia / tau_d))
    decay = np.clip(decay, 0.0, None)
    onset = _sigmoid((s - 0.3 * tau_notch) / tau_notch)
    onset0 = _sigmoid(np.asarray(-0.3))
    onset = (onset - onset0) / (1.0 - onset0)
    dicrotic = 0.7 * onset * decay
    return systolic + dicrotic


def aortic_pressure(
    t_s: ArrayLike,
    systolic_pa: float,
    diastolic_pa: float,
    heart_rate_bpm: float,
) -> NDArray[np.float64]:
    """Aortic-root pressure at times t_s (periodic), Pa."""
    if systolic_pa <= diastolic_pa:
        raise ValueError("systolic pressure must exceed diastolic pressure")
    tm = CardiacTiming.from_heart_rate(heart_rate_bpm)
    grid = np.linspace(0.0, tm.period_s, 4001)
    ref = _aortic_shape(grid, tm)
    lo, hi = ref.min(), ref.max()
    t = np.mod(np.asarray(t_s, dtype=float), tm.period_s)
    f = (_aortic_shape(t, tm) - lo) / (hi - lo)
    return diastolic_pa + (systolic_pa - diastolic_pa) * f


def lv_pressure(
    t_s: ArrayLike,
    systolic_pa: float,
    diastolic_pa: float,
    heart_rate_bpm: float,
) -> NDArray[np.float64]:
    """Left-ventricular pressure consistent with :func:`aortic_pressure`, Pa."""
    tm = CardiacTiming.from_heart_rate(heart_rate_bpm)
    T = tm.period_s
    t = np.mod(np.asarray(t_s, dtype=float), T)
    p_ao = aortic_pressure(t, systolic_pa, diastolic_pa, heart_rate_bpm)
    # filling pressure: near zero after relaxation, rising to end-diastolic at t = T
    p_early = MMHG_TO_PA * LV_EARLY_DIASTOLIC_MMHG
    p_ed = MMHG_TO_PA * LV_END_DIASTOLIC_MMHG
    frac = np.clip((t - tm.relaxation_end_s) / (T - tm.relaxation_end_s), 0.0, 1.0)
    p_fill = p_early + (p_ed - p_early) * frac**2
    ivc = tm.valve_open_s
    ivr = tm.relaxation_end_s - tm.valve_close_s
    # baseline the ventricle relaxes to: end-diastolic before closure, then filling
    to_early = _sigmoid((t - tm.valve_close_s) / (0.05 * ivr))
    base = np.where(t < tm.relaxation_end_s, p_ed + (p_early - p_ed) * to_early, p_fill)
    # activation: 0 in filling, 1 while the valve is open (zero at t = 0)
    a0 = _sigmoid(np.asarray(-0.5 / 0.12))
    act_on = np.clip((_sigmoid((t - 0.5 * ivc) / (0.12 * ivc)) - a0) / (1.0 - a0), 0.0, 1.0)
    act_off = 1.0 - _sigmoid((t - (tm.valve_close_s + 0.4 * ivr)) / (0.12 * ivr))
    act = act_on * act_off
    return base + (p_ao - base) * act


def periodic_table(
    func: Callable[[NDArray[np.float64]], ArrayLike], period_s: float, n: int = 4000
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Sample a periodic function on n + 1 points over one period (for the kernel)."""
    t = np.linspace(0.0, period_s, n + 1)
    return t, np.asarray(func(t), dtype=float)
