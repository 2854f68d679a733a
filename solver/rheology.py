"""Generalized Newtonian blood viscosity models mu(shear rate), SI units.

One module shared by the whole solver (1D friction, 2D axisymmetric momentum,
analytic references). Every model maps the shear-rate magnitude
gamma_dot = sqrt(2 D:D) [1/s] to an apparent viscosity mu [Pa s], and gives the
derivative d mu / d gamma_dot for Newton linearisation.

Models (``name`` as in :data:`solver.spec.RHEOLOGY_NAMES`):

- ``newtonian``: mu = mu_N.
- ``power_law``: mu = k gamma^(n-1), clipped to [mu_min, mu_max].
- ``carreau_yasuda``: mu = mu_inf + (mu0 - mu_inf) [1 + (lambda gamma)^a]^((n-1)/a);
  a = 2 is the Carreau model.
- ``casson``: sqrt(tau) = sqrt(tau_y) + sqrt(mu_c gamma), regularised after
  Papanastasiou (1987): mu = [sqrt(mu_c) + sqrt(tau_y/gamma)(1 - exp(-sqrt(m gamma)))]^2.

Default parameters and their sources
------------------------------------
- Density: 1060 kg/m^3 (the method paper, ``reference/seed-paper-roy-et-al.md`` 2.1.1).
- Newtonian: mu = 0.0035 Pa s, the nominal high-shear viscosity of whole blood
  (``reference/LITERATURE.md``, "Blood rheology"; e.g. Hund, Kameneva & Antaki,
  Fluids 2017;2:10, "commonly assumed ... nominal viscosity typically of 3.5 cP").
- Carreau-Yasuda: Cho & Kensey 1991 (Biorheology 28:241-262) Carreau fit to
  human blood: mu0 = 0.056 Pa s, mu_inf = 0.00345 Pa s, lambda = 3.313 s,
  n = 0.3568, a = 2. Chosen over the Boyd et al. 2007 set (Phys Fluids
  19:093103; lambda = 1.902 s, n = 0.22, a = 1.25, kept as
  :data:`BOYD_2007_CARREAU_YASUDA`) because Cho & Kensey is the primary fit to
  blood data and the method paper reports its results as "Carreau".
- Power law: Johnston et al. 2004 (J Biomech 37:709-720, "Non-Newtonian blood
  flow in human right coronary arteries: steady state simulations", Table 1):
  k = 0.035 Pa s^n, n = 0.6, as given in ``LITERATURE.md`` (marked unverified
  there; the primary table could not be retrieved with the project's search
  tools, so treat the values as a secondary citation). The unbounded law is
  unphysical at both ends; we bound mu to [mu_inf, mu0] of the Carreau set above,
  [0.00345, 0.056] Pa s. With these values mu = mu_max below gamma ~ 0.31 1/s and
  mu = mu_min above gamma ~ 327 1/s.
- Casson: tau_y = 0.005 Pa, mu_c = 0.0035 Pa s, the upper end of the range
  tau_y ~ 0.004-0.005 Pa and mu_c ~ 0.0035 Pa s of ``LITERATURE.md`` (normal
  haematocrit; primary source not verified here). Papanastasiou (1987, J Rheol
  31:385) parameter m = 100 s: the regularisation term exp(-sqrt(m gamma)) is
  below 5e-5 for gamma >= 1 1/s, and the zero-shear viscosity is finite,
  (sqrt(mu_c) + sqrt(tau_y m))^2 ~ 0.59 Pa s.

Zero shear rate
---------------
Every model returns a finite viscosity at gamma = 0: Newtonian trivially;
power law: mu_max for n < 1 (mu_min for n > 1), because the unbounded law gives
mu -> inf (0); Carreau-Yasuda: mu0; regularised Casson: (sqrt(mu_c) + sqrt(tau_y m))^2.
Derivatives that are singular at gamma = 0 (Casson; Carreau-Yasuda with a < 1;
power law at its bounds is not singular) are evaluated at
max(gamma, :data:`SHEAR_RATE_FLOOR_1_S`) so they stay finite.
Negative inputs are read as magnitudes (|gamma|).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver.spec import RHEOLOGY_NAMES

BLOOD_DENSITY_KG_M3: float = 1060.0
"""Blood density, kg/m^3 (method paper, section 2.1.1)."""

SHEAR_RATE_FLOOR_1_S: float = 1e-8
"""Shear rate at which singular derivatives are evaluated when gamma is below it, 1/s."""

FloatArray = NDArray[np.float64]


def _magnitude(shear_rate_1_s: ArrayLike) -> FloatArray:
    return np.abs(np.asarray(shear_rate_1_s, dtype=float))


@runtime_checkable
class ViscosityModel(Protocol):
    """What the solvers need from a rheology model (all quantities SI)."""

    @property
    def name(self) -> str:
        """Model name (a class attribute of the models: read-only here)."""
        ...

    def viscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        """Apparent viscosity mu(gamma_dot), Pa s, same shape as the input."""
        ...

    def dviscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        """d mu / d gamma_dot, Pa s^2, same shape as the input."""
        ...

    def parameters(self) -> dict[str, float]:
        """Parameter values keyed by the :mod:`solver.spec` field names."""
        ...


class _ModelBase:
    """Shared helpers: stress, max/min viscosity, description."""

    name: ClassVar[str]

    def viscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:  # pragma: no cover
        raise NotImplementedError

    def dviscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:  # pragma: no cover
        raise NotImplementedError

    def parameters(self) -> dict[str, float]:
        # every subclass is a dataclass; this base is not, hence the ignore
        return {k: float(v) for k, v in asdict(self).items()}  # type: ignore[call-overload]

    def shear_stress(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        """tau = mu(gamma) gamma, Pa."""
        g = _magnitude(shear_rate_1_s)
        return self.viscosity(g) * g

    def zero_shear_viscosity(self) -> float:
        """mu(0), Pa s (finite for every model here)."""
        return float(self.viscosity(np.array([0.0]))[0])

    def __str__(self) -> str:
        args = ", ".join(f"{k}={v:g}" for k, v in self.parameters().items())
        return f"{self.name}({args})"


def _check_positive(**values: float) -> None:
    for key, v in values.items():
        if not np.isfinite(v) or v <= 0.0:
            raise ValueError(f"{key}: must be a positive finite number, got {v!r}")


@dataclass(frozen=True)
class Newtonian(_ModelBase):
    """Constant viscosity ``viscosity_pa_s`` (default 0.0035 Pa s)."""

    viscosity_pa_s: float = 0.0035
    name: ClassVar[str] = "newtonian"

    def __post_init__(self) -> None:
        _check_positive(viscosity_pa_s=self.viscosity_pa_s)

    def viscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        return np.full_like(_magnitude(shear_rate_1_s), self.viscosity_pa_s)

    def dviscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        return np.zeros_like(_magnitude(shear_rate_1_s))


@dataclass(frozen=True)
class PowerLaw(_ModelBase):
    """Bounded power law mu = clip(k gamma^(n-1), mu_min, mu_max).

    Defaults: Johnston et al. 2004 (k = 0.035 Pa s^n, n = 0.6), bounded to
    [0.00345, 0.056] Pa s (mu_inf, mu0 of Cho & Kensey 1991). At gamma = 0 the
    unbounded law is infinite (n < 1) or zero (n > 1); the bound applies. The
    derivative is zero where a bound is active.
    """

    consistency_pa_s_n: float = 0.035
    flow_index: float = 0.6
    viscosity_min_pa_s: float = 0.00345
    viscosity_max_pa_s: float = 0.056
    name: ClassVar[str] = "power_law"

    def __post_init__(self) -> None:
        _check_positive(
            consistency_pa_s_n=self.consistency_pa_s_n,
            flow_index=self.flow_index,
            viscosity_min_pa_s=self.viscosity_min_pa_s,
            viscosity_max_pa_s=self.viscosity_max_pa_s,
        )
        if self.viscosity_min_pa_s > self.viscosity_max_pa_s:
            raise ValueError(
                f"viscosity_min_pa_s: lower bound {self.viscosity_min_pa_s} Pa s exceeds "
                f"viscosity_max_pa_s {self.viscosity_max_pa_s} Pa s"
            )

    def _unbounded(self, g: FloatArray) -> FloatArray:
        n = self.flow_index
        with np.errstate(divide="ignore", over="ignore"):
            if n < 1.0:
                return np.where(g > 0.0, self.consistency_pa_s_n * g ** (n - 1.0), np.inf)
            return self.consistency_pa_s_n * g ** (n - 1.0)

    def viscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        g = _magnitude(shear_rate_1_s)
        return np.clip(self._unbounded(g), self.viscosity_min_pa_s, self.viscosity_max_pa_s)

    def dviscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        g = _magnitude(shear_rate_1_s)
        mu = self._unbounded(g)
        inside = (mu > self.viscosity_min_pa_s) & (mu < self.viscosity_max_pa_s)
        gs = np.maximum(g, SHEAR_RATE_FLOOR_1_S)
        n = self.flow_index
        with np.errstate(over="ignore"):
            d = self.consistency_pa_s_n * (n - 1.0) * gs ** (n - 2.0)
        return np.where(inside, d, 0.0)

    def shear_rate_bounds(self) -> tuple[float, float]:
        """Shear rates (1/s) between which the bounds are inactive (ordered low, high)."""
        k, n = self.consistency_pa_s_n, self.flow_index
        if n == 1.0:
            return (0.0, np.inf)
        a = (self.viscosity_max_pa_s / k) ** (1.0 / (n - 1.0))
        b = (self.viscosity_min_pa_s / k) ** (1.0 / (n - 1.0))
        return (min(a, b), max(a, b))


@dataclass(frozen=True)
class CarreauYasuda(_ModelBase):
    """mu = mu_inf + (mu0 - mu_inf) [1 + (lambda gamma)^a]^((n-1)/a); a = 2 is Carreau.

    Defaults: Cho & Kensey 1991 Carreau fit (mu0 0.056, mu_inf 0.00345 Pa s,
    lambda 3.313 s, n 0.3568, a 2). lambda = 0 gives the Newtonian mu0.
    """

    viscosity_zero_pa_s: float = 0.056
    viscosity_inf_pa_s: float = 0.00345
    relaxation_time_s: float = 3.313
    flow_index: float = 0.3568
    yasuda_exponent: float = 2.0
    name: ClassVar[str] = "carreau_yasuda"

    def __post_init__(self) -> None:
        _check_positive(
            viscosity_zero_pa_s=self.viscosity_zero_pa_s,
            viscosity_inf_pa_s=self.viscosity_inf_pa_s,
            flow_index=self.flow_index,
            yasuda_exponent=self.yasuda_exponent,
        )
        if not np.isfinite(self.relaxation_time_s) or self.relaxation_time_s < 0.0:
            raise ValueError(
                f"relaxation_time_s: must be a non-negative finite number, got "
                f"{self.relaxation_time_s!r}"
            )
        if self.viscosity_inf_pa_s > self.viscosity_zero_pa_s:
            raise ValueError(
                f"viscosity_inf_pa_s: {self.viscosity_inf_pa_s} Pa s exceeds "
                f"viscosity_zero_pa_s {self.viscosity_zero_pa_s} Pa s (blood is shear-thinning)"
            )
        if self.flow_index > 1.0:
            raise ValueError(f"flow_index: must be <= 1 (shear-thinning), got {self.flow_index}")

    def viscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        g = _magnitude(shear_rate_1_s)
        a, n = self.yasuda_exponent, self.flow_index
        base = 1.0 + (self.relaxation_time_s * g) ** a
        return self.viscosity_inf_pa_s + (
            self.viscosity_zero_pa_s - self.viscosity_inf_pa_s
        ) * base ** ((n - 1.0) / a)

    def dviscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        g = np.maximum(_magnitude(shear_rate_1_s), SHEAR_RATE_FLOOR_1_S)
        a, n, lam = self.yasuda_exponent, self.flow_index, self.relaxation_time_s
        if lam == 0.0:
            return np.zeros_like(g)
        lg = lam * g
        base = 1.0 + lg**a
        return (
            (self.viscosity_zero_pa_s - self.viscosity_inf_pa_s)
            * (n - 1.0)
            * lam
            * lg ** (a - 1.0)
            * base ** ((n - 1.0 - a) / a)
        )


BOYD_2007_CARREAU_YASUDA: dict[str, float] = {
    "viscosity_zero_pa_s": 0.056,
    "viscosity_inf_pa_s": 0.00345,
    "relaxation_time_s": 1.902,
    "flow_index": 0.22,
    "yasuda_exponent": 1.25,
}
"""Carreau-Yasuda set of Boyd, Buick & Green 2007 (Phys Fluids 19:093103), as an alternative."""


def _one_minus_exp_over_z(z: FloatArray) -> FloatArray:
    """(1 - exp(-z)) / z, 1 at z = 0, without cancellation."""
    small = z < 1e-6
    zs = np.where(small, 1.0, z)
    return np.where(small, 1.0 - 0.5 * z, -np.expm1(-zs) / zs)


def _g_over_z3(z: FloatArray) -> FloatArray:
    """[1 - (1 + z) exp(-z)] / z^3, stable for small z (series 1/(2z) - 1/3 + z/8)."""
    small = z < 1e-3
    zs = np.where(small, 1.0, z)
    direct = (-np.expm1(-zs) - zs * np.exp(-zs)) / zs**3
    zz = np.where(small, z, 1.0)
    series = 0.5 / zz - 1.0 / 3.0 + zz / 8.0 - zz**2 / 30.0
    return np.where(small, series, direct)


@dataclass(frozen=True)
class Casson(_ModelBase):
    """Papanastasiou-regularised Casson model.

    mu = [sqrt(mu_c) + sqrt(tau_y / gamma) (1 - exp(-sqrt(m gamma)))]^2.
    Tends to the ideal Casson law for m gamma >> 1; finite at gamma = 0:
    (sqrt(mu_c) + sqrt(tau_y m))^2. tau_y = 0 gives the Newtonian mu_c.
    """

    yield_stress_pa: float = 0.005
    casson_viscosity_pa_s: float = 0.0035
    regularisation_s: float = 100.0
    name: ClassVar[str] = "casson"

    def __post_init__(self) -> None:
        _check_positive(
            casson_viscosity_pa_s=self.casson_viscosity_pa_s,
            regularisation_s=self.regularisation_s,
        )
        if not np.isfinite(self.yield_stress_pa) or self.yield_stress_pa < 0.0:
            raise ValueError(
                f"yield_stress_pa: must be a non-negative finite number, got "
                f"{self.yield_stress_pa!r}"
            )

    def _sqrt_terms(self, g: FloatArray) -> tuple[FloatArray, FloatArray]:
        m = self.regularisation_s
        z = np.sqrt(m * g)
        # sqrt(tau_y/gamma) (1 - e^-z) = sqrt(tau_y m) (1 - e^-z)/z
        f = np.sqrt(self.yield_stress_pa * m) * _one_minus_exp_over_z(z)
        return z, f

    def viscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        g = _magnitude(shear_rate_1_s)
        _, f = self._sqrt_terms(g)
        return (np.sqrt(self.casson_viscosity_pa_s) + f) ** 2

    def dviscosity(self, shear_rate_1_s: ArrayLike) -> FloatArray:
        g = np.maximum(_magnitude(shear_rate_1_s), SHEAR_RATE_FLOOR_1_S)
        z, f = self._sqrt_terms(g)
        m = self.regularisation_s
        # df/dgamma = -sqrt(tau_y) m^(3/2) [1 - (1+z) e^-z] / (2 z^3)
        dfdg = -np.sqrt(self.yield_stress_pa) * m**1.5 * _g_over_z3(z) / 2.0
        return 2.0 * (np.sqrt(self.casson_viscosity_pa_s) + f) * dfdg


_MODELS: dict[str, type[_ModelBase]] = {
    cls.name: cls for cls in (Newtonian, PowerLaw, CarreauYasuda, Casson)
}
assert set(_MODELS) == set(RHEOLOGY_NAMES), "rheology models out of step with solver.spec"


def default_model(name: str) -> ViscosityModel:
    """The model ``name`` (one of :data:`solver.spec.RHEOLOGY_NAMES`) with literature defaults."""
    try:
        cls = _MODELS[name]
    except KeyError:
        raise ValueError(
            f"rheology: unknown model {name!r}; expected one of {', '.join(RHEOLOGY_NAMES)}"
        ) from None
    return cls()


def from_parameters(name: str, **overrides: float | None) -> ViscosityModel:
    """Model ``name`` with the given parameters (spec field names); None keeps the default."""
    base = default_model(name)
    given = {k: v for k, v in overrides.items() if v is not None}
    unknown = set(given) - set(base.parameters())
    if unknown:
        raise ValueError(f"{sorted(unknown)[0]}: unknown parameter of rheology model {name!r}")
    # every model is a dataclass; the ViscosityModel protocol does not say so
    return replace(base, **given)  # type: ignore[type-var]


def from_choice(choice: Any) -> ViscosityModel:
    """Model for a spec ``RheologyChoice`` (None fields mean the literature default).

    Raises ValueError naming the field for an invalid combination (e.g.
    ``viscosity_inf_pa_s`` above ``viscosity_zero_pa_s``).
    """
    params = choice.parameters.model_dump()
    try:
        return from_parameters(choice.model, **params)
    except ValueError as exc:
        raise ValueError(f"rheology.{choice.model}.parameters.{exc}") from None


__all__ = [
    "BLOOD_DENSITY_KG_M3",
    "BOYD_2007_CARREAU_YASUDA",
    "SHEAR_RATE_FLOOR_1_S",
    "Casson",
    "CarreauYasuda",
    "Newtonian",
    "PowerLaw",
    "ViscosityModel",
    "default_model",
    "from_choice",
    "from_parameters",
]
