"""Results of the 2D axisymmetric solver (SI units; ``to_summary`` is JSON-safe)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from solver.units import PA_TO_MMHG

Array = NDArray[np.float64]


@dataclass
class FieldSnapshot:
    """Velocity, pressure and viscosity at the mesh vertices at one time.

    Plot with ``matplotlib.tri.Triangulation(x_m, r_m, triangles)``.
    """

    t_s: float
    x_m: Array
    r_m: Array
    triangles: NDArray[np.int64]
    ux_m_s: Array
    ur_m_s: Array
    pressure_pa: Array
    viscosity_pa_s: Array
    shear_rate_1_s: Array


@dataclass
class MeshInfo:
    level: int
    n_elements: int
    n_unknowns: int
    quality: dict[str, float]


class _MeshCounts:
    """Element and unknown counts of a result's mesh (``self.mesh``: MeshInfo)."""

    mesh: MeshInfo

    @property
    def n_elements(self) -> int:
        return self.mesh.n_elements

    @property
    def n_unknowns(self) -> int:
        return self.mesh.n_unknowns


@dataclass
class SteadyResult(_MeshCounts):
    """Steady solution for one flow rate.

    Attributes:
        flow_m3_s: inlet flow rate.
        axis_x_m / axis_pressure_pa: area-averaged section pressure along x.
        section_flow_m3_s: flow rate through each axis section.
        flow_check: max |Q(x)/Q_in - 1| over the sections.
        wall_x_m / wall_shear_stress_pa: signed WSS (positive = downstream) at
            wall edge midpoints.
        separation_x_m / reattachment_x_m: WSS zero crossings on the lateral wall
            (reattachments within 2 outlet diameters of the outlet are dropped).
        recirculation_at_outlet: reversed near-wall flow at the outlet: the
            recirculation is longer than the domain (lengthen the outlet).
        markers_m: named sections of the geometry (segment_start, segment_end, ...).
        axis_recovery_pa: per section, the pressure rise still to come downstream
            if the profile relaxed to Poiseuille without wall friction (momentum
            balance, :meth:`~solver.axisym.postprocess.Sections.momentum_recovery_pa`).
    """

    flow_m3_s: float
    model_name: str
    axis_x_m: Array
    axis_pressure_pa: Array
    section_flow_m3_s: Array
    flow_check: float
    peak_velocity_m_s: float
    wall_x_m: Array
    wall_shear_stress_pa: Array
    separation_x_m: list[float]
    reattachment_x_m: list[float]
    snapshot: FieldSnapshot
    mesh: MeshInfo
    newton_iterations: int
    continuation_steps: int
    wall_time_s: float
    markers_m: dict[str, float] = field(default_factory=dict)
    recirculation_at_outlet: bool = False
    axis_recovery_pa: Array | None = None

    def recovered_pressure_at(self, x_m: ArrayLike) -> Array | float:
        """Section pressure plus the recovery still to come (far-field equivalent), Pa."""
        if self.axis_recovery_pa is None:
            raise ValueError("this result carries no momentum-recovery data")
        rec = np.interp(np.asarray(x_m, float), self.axis_x_m, self.axis_recovery_pa)
        v = np.asarray(self.pressure_at(x_m)) + rec
        return float(v) if np.ndim(v) == 0 else v

    @property
    def viscosity_field(self) -> Array:
        return self.snapshot.viscosity_pa_s

    def pressure_at(self, x_m: ArrayLike) -> Array | float:
        """Area-averaged section pressure at x (linear between axis sections), Pa."""
        v = np.interp(np.asarray(x_m, float), self.axis_x_m, self.axis_pressure_pa)
        return float(v) if np.ndim(v) == 0 else v

    def pressure_drop_pa(self, x_a: float | None = None, x_b: float | None = None) -> float:
        """p(x_a) - p(x_b); default segment start to segment end (or inlet to outlet)."""
        xa = x_a if x_a is not None else self.markers_m.get("segment_start", self.axis_x_m[0])
        xb = x_b if x_b is not None else self.markers_m.get("segment_end", self.axis_x_m[-1])
        return float(self.pressure_at(xa)) - float(self.pressure_at(xb))

    def reattachment_length_m(self) -> float | None:
        """Last reattachment minus the throat x (None without separation)."""
        if not self.reattachment_x_m:
            return None
        x0 = self.markers_m.get("throat", self.separation_x_m[0] if self.separation_x_m else 0.0)
        return float(self.reattachment_x_m[-1] - x0)

    def to_summary(self) -> dict[str, Any]:
        dp = self.pressure_drop_pa()
        rl = self.reattachment_length_m()
        return {
            "mode": "steady",
            "rheology": self.model_name,
            "flow_m3_s": self.flow_m3_s,
            "pressure_drop_pa": dp,
            "pressure_drop_mmhg": dp * PA_TO_MMHG,
            "inlet_pressure_pa": float(self.axis_pressure_pa[0]),
            "outlet_pressure_pa": float(self.axis_pressure_pa[-1]),
            "peak_velocity_m_s": self.peak_velocity_m_s,
            "separation_x_m": self.separation_x_m,
            "reattachment_x_m": self.reattachment_x_m,
            "reattachment_length_m": rl,
            "recirculation_at_outlet": self.recirculation_at_outlet,
            "outlet_recovery_pa": None
            if self.axis_recovery_pa is None
            else float(self.axis_recovery_pa[-1]),
            "flow_check": self.flow_check,
            "mesh_level": self.mesh.level,
            "n_elements": self.mesh.n_elements,
            "n_unknowns": self.mesh.n_unknowns,
            "mesh_quality": self.mesh.quality,
            "newton_iterations": self.newton_iterations,
            "continuation_steps": self.continuation_steps,
            "wall_time_s": self.wall_time_s,
            "markers_m": self.markers_m,
        }


@dataclass
class TransientResult(_MeshCounts):
    """Transient solution over the reported (last) cycle.

    Attributes:
        t_s: output times (every time step of the last cycle), s.
        axis_x_m: section positions; axis_pressure_pa: (nt, ns) section averages.
        section_flow_m3_s: (nt, ns); flow_check: max |Q(x,t) - Q_in(t)| / max |Q_in|.
        peak_velocity_m_s: (nt,) largest nodal speed.
        wall_x_m, wall_shear_stress_pa: (n_snap, n_wall) WSS at the snapshot times.
        separation_x_m / reattachment_x_m: per snapshot lists.
        snapshots: field snapshots over the last cycle.
        axis_recovery_pa: (nt, ns) momentum recovery still to come downstream of
            each section (see :class:`SteadyResult`).
    """

    model_name: str
    t_s: Array
    inlet_flow_m3_s: Array
    outlet_pressure_pa: Array
    axis_x_m: Array
    axis_pressure_pa: Array
    section_flow_m3_s: Array
    flow_check: float
    peak_velocity_m_s: Array
    wall_x_m: Array
    wall_shear_stress_pa: Array
    separation_x_m: list[list[float]]
    reattachment_x_m: list[list[float]]
    snapshots: list[FieldSnapshot]
    mesh: MeshInfo
    dt_s: float
    cycles: int
    linear_solves: int
    factorizations: int
    wall_time_s: float
    markers_m: dict[str, float] = field(default_factory=dict)
    recirculation_at_outlet: bool = False
    axis_recovery_pa: Array | None = None

    def _at(self, table: Array, x_m: float) -> Array:
        x = float(x_m)
        ax = self.axis_x_m
        j = int(np.searchsorted(ax, x))
        if j <= 0:
            return table[:, 0].copy()
        if j >= ax.size:
            return table[:, -1].copy()
        w = (x - ax[j - 1]) / (ax[j] - ax[j - 1])
        return (1 - w) * table[:, j - 1] + w * table[:, j]

    def pressure_at(self, x_m: float) -> Array:
        """Time series of the area-averaged section pressure at x, Pa."""
        return self._at(self.axis_pressure_pa, x_m)

    def recovered_pressure_at(self, x_m: float) -> Array:
        """Time series of the section pressure plus the recovery still to come, Pa."""
        if self.axis_recovery_pa is None:
            raise ValueError("this result carries no momentum-recovery data")
        return self._at(self.axis_pressure_pa, x_m) + self._at(self.axis_recovery_pa, x_m)

    def pressure_drop_pa(self, x_a: float | None = None, x_b: float | None = None) -> Array:
        xa = x_a if x_a is not None else self.markers_m.get("segment_start", self.axis_x_m[0])
        xb = x_b if x_b is not None else self.markers_m.get("segment_end", self.axis_x_m[-1])
        return self.pressure_at(xa) - self.pressure_at(xb)

    def to_summary(self) -> dict[str, Any]:
        dp = self.pressure_drop_pa()
        rea = [r for rs in self.reattachment_x_m for r in rs]
        return {
            "mode": "transient",
            "rheology": self.model_name,
            "mean_flow_m3_s": float(np.mean(self.inlet_flow_m3_s)),
            "mean_pressure_drop_pa": float(np.mean(dp)),
            "mean_pressure_drop_mmhg": float(np.mean(dp)) * PA_TO_MMHG,
            "peak_pressure_drop_pa": float(np.max(dp)),
            "peak_pressure_drop_mmhg": float(np.max(dp)) * PA_TO_MMHG,
            "peak_velocity_m_s": float(np.max(self.peak_velocity_m_s)),
            "max_reattachment_x_m": max(rea) if rea else None,
            "recirculation_at_outlet": self.recirculation_at_outlet,
            "max_outlet_recovery_pa": None
            if self.axis_recovery_pa is None
            else float(np.max(self.axis_recovery_pa[:, -1])),
            "flow_check": self.flow_check,
            "mesh_level": self.mesh.level,
            "n_elements": self.mesh.n_elements,
            "n_unknowns": self.mesh.n_unknowns,
            "mesh_quality": self.mesh.quality,
            "dt_s": self.dt_s,
            "cycles": self.cycles,
            "time_steps": int(self.t_s.size),
            "linear_solves": self.linear_solves,
            "factorizations": self.factorizations,
            "wall_time_s": self.wall_time_s,
            "markers_m": self.markers_m,
        }
