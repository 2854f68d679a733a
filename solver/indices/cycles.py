"""Whole-cycle handling of sampled periodic signals: validation, trimming and folding.

A waveform here is (t_s, values) sampled on a strictly increasing time axis that
covers at least one cardiac period. Indices are averaged over an integer number
of periods (the last ones when the record is longer), and the diastolic timings
are found on the ensemble-averaged cycle, which also suppresses beat-to-beat noise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver.indices.errors import WaveformError

_COVER_TOL = 0.02
"""A record may fall short of a whole number of periods by this fraction of a period."""


@dataclass(frozen=True)
class FoldedCycle:
    """One cycle of one or more signals, ensemble-averaged over whole cycles.

    Attributes:
        t0_s: time of the cycle start in the input's time axis, s.
        period_s: cardiac period, s.
        phase_s: sample times within the cycle, uniform on [0, period), s.
        signals: the averaged signals, one array per input signal, same length as phase_s.
        cycles: number of whole cycles averaged.
    """

    t0_s: float
    period_s: float
    phase_s: NDArray[np.float64]
    signals: tuple[NDArray[np.float64], ...]
    cycles: int

    @property
    def dt_s(self) -> float:
        return self.period_s / self.phase_s.size

    def window_mean(self, index: int, start_s: float, end_s: float) -> float:
        """Time-average of signal ``index`` over [start_s, end_s] (cycle time, wraps), by
        periodic linear interpolation and the trapezoidal rule."""
        if end_s <= start_s:
            raise WaveformError(f"empty averaging window [{start_s:.4f}, {end_s:.4f}] s")
        n = max(64, int(np.ceil((end_s - start_s) / self.dt_s)) * 8)
        tt = np.linspace(start_s, end_s, n + 1)
        yy = np.interp(tt, self.phase_s, self.signals[index], period=self.period_s)
        return float(np.trapezoid(yy, tt) / (end_s - start_s))

    def mean(self, index: int) -> float:
        """Whole-cycle mean of signal ``index``."""
        return float(np.mean(self.signals[index]))


def validate(
    t_s: ArrayLike, *signals: ArrayLike, period_s: float, names: tuple[str, ...] = ()
) -> tuple[NDArray[np.float64], tuple[NDArray[np.float64], ...]]:
    """Check and convert a sampled record; raise :class:`WaveformError` on bad input."""
    names = names or tuple(f"signal {i}" for i in range(len(signals)))
    if not np.isfinite(period_s) or period_s <= 0.0:
        raise WaveformError(f"period_s must be a positive number, got {period_s!r}")
    t = np.asarray(t_s, dtype=float)
    if t.ndim != 1 or t.size < 8:
        raise WaveformError(f"time axis needs at least 8 samples, got {t.size}")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0.0):
        raise WaveformError("time axis must be finite and strictly increasing")
    out = []
    for name, sig in zip(names, signals, strict=True):
        y = np.asarray(sig, dtype=float)
        if y.shape != t.shape:
            raise WaveformError(f"{name} has {y.size} samples but the time axis has {t.size}")
        if not np.all(np.isfinite(y)):
            raise WaveformError(f"{name} contains NaN or infinite values")
        out.append(y)
    dt = float(np.median(np.diff(t)))
    span = float(t[-1] - t[0]) + dt
    if span < (1.0 - _COVER_TOL) * period_s:
        raise WaveformError(
            f"waveform is truncated: it covers {span:.3f} s, less than one cardiac cycle "
            f"({period_s:.3f} s); supply at least one whole cycle"
        )
    if dt > period_s / 40.0:
        raise WaveformError(
            f"waveform is sampled too coarsely ({1.0 / dt:.1f} Hz) for a {period_s:.3f} s "
            f"cycle; need at least 40 samples per cycle"
        )
    return t, tuple(out)


def fold(
    t_s: ArrayLike, *signals: ArrayLike, period_s: float, names: tuple[str, ...] = ()
) -> FoldedCycle:
    """Ensemble-average signals over the last whole cycles of a record.

    A record of exactly one period (with or without its closing sample) is one cycle.
    """
    t, ys = validate(t_s, *signals, period_s=period_s, names=names)
    dt = float(np.median(np.diff(t)))
    span = float(t[-1] - t[0]) + dt
    cycles = max(1, int(np.floor(span / period_s + _COVER_TOL)))
    t_end = t[-1] + dt  # the record is taken to close one sample after its last one
    t0 = t_end - cycles * period_s
    m = max(40, int(round(period_s / dt)))
    phase = np.arange(m, dtype=np.float64) * (period_s / m)
    folded = []
    for y in ys:
        # periodic extension of a one-cycle record; plain interpolation otherwise
        acc = np.zeros(m)
        for k in range(cycles):
            tk = t0 + k * period_s + phase
            if span < period_s:  # one cycle, a few samples short: close it periodically
                acc += np.interp(tk - t[0], t - t[0], y, period=span)
            else:
                acc += np.interp(tk, t, y)
        folded.append(acc / cycles)
    return FoldedCycle(
        t0_s=float(t0),
        period_s=float(period_s),
        phase_s=phase,
        signals=tuple(folded),
        cycles=cycles,
    )
