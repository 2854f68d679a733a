"""A discretised lumen: mesh, operators, boundary dofs and the inlet profile.

Meshes and their discretisations are cached per (geometry, mesh level, mesh
parameters) so that several rheology models, or a steady and a transient solve,
share one mesh, one sparsity pattern and one set of geometric factors.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from solver.axisym.assembly import Discretisation
from solver.axisym.geometry import AxisymGeometry
from solver.axisym.mesh import Mesh, MeshParameters, build_mesh

if TYPE_CHECKING:
    from matplotlib.tri import TriFinder

Array = NDArray[np.float64]


@dataclass
class Problem:
    """Mesh + discretisation + Dirichlet data of one lumen."""

    geom: AxisymGeometry
    mesh: Mesh
    disc: Discretisation
    bc_dofs: NDArray[np.int64]
    inlet_ux_dofs: NDArray[np.int64]
    inlet_r: Array  # radius of each inlet ux dof, m
    inlet_radius: float
    _trifinder: TriFinder | None = field(default=None, init=False, repr=False, compare=False)
    """Point location on the mesh, built on first use (postprocess._locate)."""

    def __post_init__(self) -> None:
        d = self.disc
        row = d._entry_row
        isbc = np.zeros(d.n_dofs, bool)
        isbc[self.bc_dofs] = True
        self._bc_entries = isbc[row]
        diag = (row == d._indices) & self._bc_entries
        self._bc_diag = np.nonzero(diag)[0]
        self.is_bc = isbc

    def apply_dirichlet(self, data: Array) -> Array:
        """Replace Dirichlet rows of CSR data by identity rows (in place)."""
        data[self._bc_entries] = 0.0
        data[self._bc_diag] = 1.0
        return data

    def parabolic_inlet(self, flow_m3_s: float) -> Array:
        """Poiseuille profile at the inlet dofs carrying flow Q, m/s."""
        R = self.inlet_radius
        return 2.0 * flow_m3_s / (np.pi * R**2) * (1.0 - (self.inlet_r / R) ** 2)


_CACHE: dict[tuple[Hashable, ...], Problem] = {}


def _key(geom: AxisymGeometry, level: int, par: MeshParameters) -> tuple[Hashable, ...]:
    return (
        geom.x_m.tobytes(),
        geom.r_m.tobytes(),
        tuple(sorted(geom.markers_m.items())),
        geom.smooth,
        level,
        par,
    )


def get_problem(geom: AxisymGeometry, level: int, par: MeshParameters) -> Problem:
    """Build (or reuse) the discretised lumen."""
    key = _key(geom, level, par)
    if key in _CACHE:
        return _CACHE[key]
    mesh = build_mesh(geom, level, par)
    disc = Discretisation(mesh)
    n2 = mesh.n_nodes
    wall = mesh.wall_nodes
    inlet = np.setdiff1d(mesh.inlet_nodes, wall)
    bc = np.unique(
        np.concatenate([wall, wall + n2, inlet, inlet + n2, mesh.axis_nodes + n2])
    ).astype(np.int64)
    prob = Problem(
        geom=geom,
        mesh=mesh,
        disc=disc,
        bc_dofs=bc,
        inlet_ux_dofs=inlet.astype(np.int64),
        inlet_r=mesh.nodes[inlet, 1],
        inlet_radius=geom.inlet_radius_m,
    )
    if len(_CACHE) > 8:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = prob
    return prob
