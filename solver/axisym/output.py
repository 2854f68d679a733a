"""Small builders shared by the steady and transient result assembly."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from solver.axisym.geometry import AxisymGeometry
from solver.axisym.nonlinear import ViscosityModel
from solver.axisym.postprocess import vertex_fields
from solver.axisym.problem import Problem
from solver.axisym.results import FieldSnapshot, MeshInfo


def section_positions(geom: AxisymGeometry, n: int) -> NDArray[np.float64]:
    """n uniform sections from inlet to outlet plus the geometry's markers, m."""
    xs = np.linspace(geom.x_start_m, geom.x_end_m, max(2, n))
    extra = [v for v in geom.markers_m.values() if geom.x_start_m <= v <= geom.x_end_m]
    return np.unique(np.concatenate([xs, np.array(extra, float)]))


def make_mesh_info(prob: Problem) -> MeshInfo:
    return MeshInfo(
        level=prob.mesh.level,
        n_elements=prob.mesh.n_elements,
        n_unknowns=prob.disc.n_dofs,
        quality=prob.mesh.quality(),
    )


def make_snapshot(
    prob: Problem, U: NDArray[np.float64], model: ViscosityModel, t_s: float
) -> FieldSnapshot:
    mesh, d = prob.mesh, prob.disc
    nv = mesh.n_vertices
    gam, mu = vertex_fields(prob, U, model)
    return FieldSnapshot(
        t_s=float(t_s),
        x_m=mesh.nodes[:nv, 0].copy(),
        r_m=mesh.nodes[:nv, 1].copy(),
        triangles=mesh.tri[:, :3].copy(),
        ux_m_s=U[:nv].copy(),
        ur_m_s=U[d.n2 : d.n2 + nv].copy(),
        pressure_pa=U[2 * d.n2 :].copy(),
        viscosity_pa_s=np.asarray(mu, float),
        shear_rate_1_s=gam,
    )
