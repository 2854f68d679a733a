"""Developed inlet velocity profiles u_x(r, t) for a prescribed flow rate Q(t).

- parabolic: Poiseuille profile scaled to the instantaneous Q(t) (quasi-steady;
  exact for steady Newtonian flow, and the default);
- womersley: the periodic Womersley solution for Q(t) (Newtonian, viscosity
  ``mu``): Q(t) = sum_n B_n e^{i n w t}, alpha_n = R sqrt(n w rho / mu),
  L_n = i^{3/2} alpha_n,
  u_n(r) = B_n L_n / (pi R^2) [J0(L_n) - J0(L_n r/R)] / [L_n J0(L_n) - 2 J1(L_n)]
  (Womersley 1955; LITERATURE.md), n = 0 the Poiseuille term.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.special import jv

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


def periodic_interpolant(t_s: Array, y: Array) -> Callable[[float], float]:
    """Linear interpolation of one period of samples, extended periodically."""
    t0, period = float(t_s[0]), float(t_s[-1] - t_s[0])

    def f(t: float) -> float:
        return float(np.interp(t0 + (t - t0) % period, t_s, y))

    return f


def fourier_flow(t_s: Array, q: Array, n_harmonics: int = 24) -> tuple[float, CArray]:
    """(period, B_n for n = 0..N) with Q(t) = Re sum_n B_n exp(i n w (t - t0))."""
    period = float(t_s[-1] - t_s[0])
    m = 512
    tt = t_s[0] + period * np.arange(m) / m
    qq = np.interp(tt, t_s, q)
    c = np.fft.rfft(qq) / m
    B = c[: n_harmonics + 1].copy()
    B[1:] *= 2.0
    return period, B


def womersley_profile(
    r: Array, radius: float, B: CArray, period: float, mu: float, rho: float
) -> CArray:
    """Complex harmonic profiles (N+1, len(r)) such that
    u(r, t) = Re sum_n P[n] exp(i n w t)."""
    w = 2.0 * np.pi / period
    out = np.zeros((B.size, r.size), complex)
    out[0] = 2.0 * B[0].real / (np.pi * radius**2) * (1.0 - (r / radius) ** 2)
    for n in range(1, B.size):
        alpha = radius * np.sqrt(n * w * rho / mu)
        L = 1j**1.5 * alpha
        num = jv(0, L) - jv(0, L * r / radius)
        den = L * jv(0, L) - 2.0 * jv(1, L)
        out[n] = B[n] * L / (np.pi * radius**2) * num / den
    return out


def womersley_pressure_gradient(
    B: CArray, radius: float, period: float, mu: float, rho: float
) -> CArray:
    """Complex harmonics of dp/dx for the flow harmonics B (LITERATURE.md):
    dp/dz_n = B_n mu alpha_n^2 / (i pi R^4 [1 - 2 J1(L_n)/(L_n J0(L_n))]); n = 0:
    -8 mu B_0 / (pi R^4)."""
    w = 2.0 * np.pi / period
    out = np.zeros(B.size, complex)
    out[0] = -8.0 * mu * B[0].real / (np.pi * radius**4)
    for n in range(1, B.size):
        alpha = radius * np.sqrt(n * w * rho / mu)
        L = 1j**1.5 * alpha
        out[n] = (
            B[n]
            * mu
            * alpha**2
            / (1j * np.pi * radius**4 * (1.0 - 2.0 * jv(1, L) / (L * jv(0, L))))
        )
    return out
