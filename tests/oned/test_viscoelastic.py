"""Optional Kelvin-Voigt wall viscosity: damps high frequencies, keeps mass."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from solver.oned import OneDSettings, solve_network
from solver.oned.network import Blood, ReflectionOutlet

from .conftest import pulse_inlet, single, vessel


def test_wall_viscosity_damps_the_pulse_and_conserves_mass():
    """A Gaussian flow pulse (1/e half-width 10 ms) over 1 m: the viscous wall (Gamma =
    2/3 sqrt(pi) phi h with phi = 3 kPa s, h = 1 mm: Alastruey et al. 2011's Kelvin-Voigt
    form; here Gamma ~ 3.5 Pa s m) must lower the arriving peak by what linear theory
    says, while the elastic and the viscous runs both conserve volume to round-off.

    Linear theory (the pulse is small: u / c ~ 0.006): the Kelvin-Voigt wall makes the
    wave speed c(omega) = c0 sqrt(1 + i omega tau), tau = 2 Gamma / (beta A0), and a
    forward wave p = (rho c / A0) Q exp(-i omega x / c); the pulse is short (high in
    frequency content, where Kelvin-Voigt damping is strongest), so the peak falls by
    81.5 % over 1 m. Tolerance 2 percentage points: the scheme's own damping of the
    elastic pulse at 200 points is 1.5 % (and largely cancels in the ratio); measured
    81.43 % (81.68 % at 400 points)."""
    seg = vessel(length=1.0)
    inlet = pulse_inlet(1e-5, 0.05, 0.01, 1.0)
    blood = Blood(viscosity_pa_s=0.0)
    settings = OneDSettings(
        points_per_segment=200,
        max_cycles=1,
        min_cycles=1,
        raise_if_not_periodic=False,
        initial_pressure_pa=0.0,
        sample_rate_hz=5000.0,
    )
    gamma = 2.0 / 3.0 * np.sqrt(np.pi) * 3000.0 * 1e-3
    peaks = []
    for g in (None, gamma):
        sol = solve_network(
            single(replace(seg, wall_viscosity_pa_s_m=g), inlet, ReflectionOutlet(0.0), blood),
            settings,
        )
        peaks.append(sol.sample("v", 1.0, "pressure").max())
        assert sol.statistics["volume_conservation_error"] < 1e-10
    # the linear theory of the docstring, by FFT of the inlet pulse
    a0 = np.pi * seg.r_prox_m**2
    beta = np.sqrt(np.pi) * seg.young_modulus_pa * seg.wall_thickness_m / (0.75 * a0)
    c0 = np.sqrt(beta * np.sqrt(a0) / (2.0 * blood.density_kg_m3))
    tau = 2.0 * gamma / (beta * a0)
    n = 2**15
    t = np.arange(n) / n
    q_hat = np.fft.rfft(np.interp(t, inlet.t_s, inlet.q_m3_s))
    omega = 2.0 * np.pi * np.fft.rfftfreq(n, 1.0 / n)
    theory = []
    for tt in (0.0, tau):
        c = c0 * np.sqrt(1.0 + 1j * omega * tt)
        p_hat = blood.density_kg_m3 * c / a0 * q_hat * np.exp(-1j * omega * seg.length_m / c)
        theory.append(np.fft.irfft(p_hat, n).max())
    damping = 1.0 - peaks[1] / peaks[0]
    assert abs(damping - (1.0 - theory[1] / theory[0])) <= 0.02, (peaks, theory)
    assert peaks[1] > 0.0  # damped, still a positive pulse
