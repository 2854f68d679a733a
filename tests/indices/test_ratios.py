"""FFR, iFR, dPR, Pd/Pa and pressure drop on synthetic waveforms with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from solver.indices import (
    WaveformError,
    dpr,
    ffr,
    hyperaemia_indices,
    ifr,
    pressure_drop,
    rest_indices,
)
from tests.indices.synthetic import AorticShape, ratio_profile, sample_times

SHAPE = AorticShape()
T = SHAPE.period_s


def _record(rate_hz=500.0, cycles=1, t0=0.0, r_sys=0.95, r_dia=0.85, slope=0.0):
    t = sample_times(T, rate_hz, cycles=cycles, t0_s=t0)
    pa = SHAPE.pa(t)
    return t, pa, pa * ratio_profile(t, SHAPE, r_sys, r_dia, slope)


def _exact_means(t0: float, cycles: int, r_sys: float, r_dia: float) -> tuple[float, float, float]:
    """Independent fine quadrature over exactly `cycles` periods: (mean Pa, mean Pd, max dp)."""
    tt = np.linspace(t0, t0 + cycles * T, 200001)
    pa = SHAPE.pa(tt)
    pd = pa * ratio_profile(tt, SHAPE, r_sys, r_dia)
    span = cycles * T
    return (
        float(np.trapezoid(pa, tt) / span),
        float(np.trapezoid(pd, tt) / span),
        float(np.max(pa - pd)),
    )


# Records are sampled at 1 kHz, not an integer number of samples per cycle, and the
# waveform has kinks (notch, upstroke): resampling onto the cycle costs ~1e-5 relative.
MEAN_RTOL = 1e-4


def _exact_window_ratio(r_dia: float, slope: float, start: float, end: float) -> float:
    """Independent quadrature of mean Pd / mean Pa on a fine grid over a known window."""
    tt = np.linspace(start, end, 20001)
    pa = SHAPE.pa(tt)
    pd = pa * ratio_profile(tt, SHAPE, 0.0, r_dia, slope)
    return float(np.trapezoid(pd, tt) / np.trapezoid(pa, tt))


@pytest.mark.parametrize("rate_hz", [200.0, 1000.0])
def test_ifr_and_dpr_equal_constant_diastolic_ratio(rate_hz: float) -> None:
    # Pd/Pa is constant (0.85) over all of diastole: any correct window gives 0.85;
    # a window leaking into systole (ratio 0.95) would not. Tolerance: the ratio of the
    # means of Pd = 0.85 Pa over any window inside [t_notch - 0.1 s, T] is 0.85 exactly,
    # whatever the quadrature, so 1e-6 for both (measured: 0 to 1e-16 at 200 and 1000 Hz).
    t, pa, pd = _record(rate_hz)
    assert ifr(t, pa, pd, T) == pytest.approx(0.85, abs=1e-6)
    assert dpr(t, pa, pd, T) == pytest.approx(0.85, abs=1e-6)


def test_ifr_with_ratio_varying_in_diastole() -> None:
    # Pd/Pa rises 0.1 per second through diastole: the answer depends on the window.
    # Reference: the window from the construction's own landmarks. Tolerance: a 10 ms
    # landmark error moves the window mean by <= slope * 10 ms = 1e-3.
    slope = 0.1
    t, pa, pd = _record(1000.0, slope=slope)
    dia = T - SHAPE.t_notch_s
    start, end = SHAPE.t_notch_s + 0.25 * dia, T - 0.005
    expected = _exact_window_ratio(0.85, slope, start, end)
    assert ifr(t, pa, pd, T) == pytest.approx(expected, abs=slope * 0.010)
    # and differs measurably from the whole-diastole dPR
    whole = _exact_window_ratio(0.85, slope, SHAPE.t_notch_s, T)
    assert dpr(t, pa, pd, T) == pytest.approx(whole, abs=slope * 0.010)
    assert abs(expected - whole) > 5 * slope * 0.001


def test_ffr_and_pd_pa_are_whole_cycle_mean_ratios() -> None:
    t, pa, pd = _record(1000.0, cycles=3, r_sys=0.7, r_dia=0.8)
    mean_pa, mean_pd, _ = _exact_means(0.0, 3, 0.7, 0.8)
    assert ffr(t, pa, pd, T) == pytest.approx(mean_pd / mean_pa, rel=MEAN_RTOL)
    rest = rest_indices(t, pa, pd, T)
    assert rest.pd_pa == pytest.approx(mean_pd / mean_pa, rel=MEAN_RTOL)
    assert rest.mean_pa_mmhg == pytest.approx(mean_pa, rel=MEAN_RTOL)


def test_partial_leading_cycle_is_dropped() -> None:
    # 2 whole cycles preceded by 40 % of a cycle where Pd is wildly off: only whole
    # (the last) cycles count.
    t, pa, pd = _record(1000.0, cycles=2)
    n_part = int(0.4 * t.size / 2)
    t_pre = t[:n_part] - n_part / 1000.0
    t_all = np.concatenate([t_pre, t])
    pa_all = np.concatenate([pa[:n_part], pa])
    pd_all = np.concatenate([0.3 * pa[:n_part], pd])
    mean_pa, mean_pd, _ = _exact_means(0.0, 2, 0.95, 0.85)
    assert ffr(t_all, pa_all, pd_all, T) == pytest.approx(mean_pd / mean_pa, rel=MEAN_RTOL)


def test_pressure_drop_mean_and_peak() -> None:
    t, pa, pd = _record(1000.0, cycles=2)
    mean_dp, peak_dp = pressure_drop(t, pa, pd, T)
    mean_pa, mean_pd, max_dp = _exact_means(0.0, 2, 0.95, 0.85)
    assert mean_dp == pytest.approx(mean_pa - mean_pd, abs=MEAN_RTOL * mean_pa)
    # the peak is resolved to one 1 ms sample: |d(dp)/dt| <~ 30 mmHg/s -> 0.03 mmHg
    assert peak_dp == pytest.approx(max_dp, abs=0.03)
    hyp = hyperaemia_indices(t, pa, pd, T)
    assert hyp.mean_pressure_drop_mmhg == pytest.approx(mean_dp)
    assert hyp.peak_pressure_drop_mmhg == pytest.approx(peak_dp)


@pytest.mark.parametrize("shift_fraction", [0.1, 0.37, 0.62, 0.9])
def test_shift_invariance(shift_fraction: float) -> None:
    # the same beat, recorded from another phase and another clock: same indices.
    base = rest_indices(*_record(500.0, slope=0.1), T)
    t, pa, pd = _record(500.0, t0=12.3 + shift_fraction * T, slope=0.1)
    shifted = rest_indices(t, pa, pd, T)
    # tolerance: one 2 ms sample of landmark jitter x slope 0.1/s, plus quadrature
    assert shifted.ifr == pytest.approx(base.ifr, abs=5e-4)
    assert shifted.dpr == pytest.approx(base.dpr, abs=5e-4)
    assert shifted.pd_pa == pytest.approx(base.pd_pa, rel=MEAN_RTOL)


def test_noisy_record_gives_clean_answer() -> None:
    t, pa, pd = _record(500.0, cycles=5, slope=0.1)
    rng = np.random.default_rng(7)
    pa_n = pa + rng.normal(0.0, 0.5, t.size)
    pd_n = pd + rng.normal(0.0, 0.5, t.size)
    clean = rest_indices(t, pa, pd, T)
    noisy = rest_indices(t, pa_n, pd_n, T)
    # 0.5 mmHg noise averaged over ~5 x 250 samples: ratio noise ~ 0.5/80/sqrt(1250) ~ 2e-4;
    # landmark jitter <= 5 ms x slope 0.1 = 5e-4. Clinical reporting resolution is 0.01.
    assert noisy.ifr == pytest.approx(clean.ifr, abs=2e-3)
    assert noisy.pd_pa == pytest.approx(clean.pd_pa, abs=1e-3)


def test_timing_waveform_used_for_diastole() -> None:
    # With a separate (aortic) timing pressure, the diastole comes from it: a flat Pa
    # can then still give an iFR.
    t, pa, pd = _record(500.0)
    flat_pa = np.full(t.size, 90.0)
    pd_flat = 0.85 * flat_pa
    assert ifr(t, flat_pa, pd_flat, T, timing=pa) == pytest.approx(0.85, abs=1e-9)
    with pytest.raises(WaveformError, match="flat"):
        ifr(t, flat_pa, pd_flat, T)


def test_non_positive_pa_rejected() -> None:
    t, pa, pd = _record(200.0)
    with pytest.raises(WaveformError, match="mean Pa"):
        ffr(t, -pa, pd, T)


def test_truncated_record_rejected_for_ffr() -> None:
    t, pa, pd = _record(200.0)
    with pytest.raises(WaveformError, match="truncated"):
        ffr(t[:100], pa[:100], pd[:100], T)
