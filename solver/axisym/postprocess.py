"""Derived quantities of a P2-P1 solution: section averages, flow check, wall shear
stress, separation/reattachment, peak velocity and the viscosity field.

Section quantities use a 48-point Gauss rule in r on each section; the rule is
turned once into sparse sampling matrices (section pressure = S_p p, section
flow = S_q u_x) so a transient run evaluates them at every step for the cost of
two sparse products.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from matplotlib.tri import Triangulation
from numpy.typing import NDArray

from solver.axisym.nonlinear import ViscosityModel
from solver.axisym.problem import Problem
from solver.axisym.reference import p2

Array = NDArray[np.float64]
SECTION_POINTS = 48


@dataclass
class Sections:
    """Sampling matrices at sections x_m."""

    x_m: Array
    radius_m: Array
    pressure: sp.csr_matrix  # (ns, n1): area-averaged pressure
    flow: sp.csr_matrix  # (ns, n2): 2 pi int u_x r dr
    axial_velocity: sp.csr_matrix  # (ns * SECTION_POINTS, n2): u_x at the Gauss points
    weights: Array  # (ns, SECTION_POINTS): 2 pi r dr of the Gauss points, m^2

    def momentum_recovery_pa(self, u_x: Array, rho: float) -> Array:
        """Pressure rise still to come downstream of each section, Pa.

        Control-volume momentum balance from the section to a far section where the
        profile is Poiseuille again, wall friction in between neglected (it is small
        and of either sign in a recirculation zone): p_far - p = (M - 4 rho Q^2 / (3 A)) / A
        with M = rho int u_x^2 dA the section's momentum flux. Zero for a developed
        Newtonian profile; positive downstream of a stenosis, where the jet has not yet
        spread (a flatter developed shear-thinning profile gives a few tenths of a pascal
        below zero at coronary flows).
        """
        u = (self.axial_velocity @ u_x).reshape(self.weights.shape)
        area = np.pi * self.radius_m**2
        m = rho * np.sum(self.weights * u * u, axis=1)
        q = self.flow @ u_x
        return (m - 4.0 * rho * q * q / (3.0 * area)) / area


def _locate(prob: Problem, x: Array, r: Array) -> tuple[NDArray[np.int64], Array]:
    """Element index and reference coordinates (xi, eta) of points (x, r)."""
    mesh = prob.mesh
    if prob._trifinder is None:
        tr = Triangulation(
            mesh.nodes[: mesh.n_vertices, 0], mesh.nodes[: mesh.n_vertices, 1], mesh.tri[:, :3]
        )
        prob._trifinder = tr.get_trifinder()
    e = np.asarray(prob._trifinder(x, r))
    if np.any(e < 0):
        bad = np.nonzero(e < 0)[0][:3]
        raise ValueError(f"points outside the mesh: {list(zip(x[bad], r[bad], strict=True))}")
    d = prob.disc
    rel = np.stack([x, r], 1) - d.p0[e]
    ref = np.einsum("nkd,nd->nk", d.invJ[e], rel)
    return e.astype(np.int64), ref


def build_sections(prob: Problem, x_m: Array) -> Sections:
    """Sampling matrices for the section average of p and the flow rate of u_x."""
    geom = prob.geom
    L = geom.x_end_m - geom.x_start_m
    xs = np.clip(np.asarray(x_m, float), geom.x_start_m + 1e-9 * L, geom.x_end_m - 1e-9 * L)
    R = prob.mesh.wall_radius(xs) * (1.0 - 1e-12)
    g, w = np.polynomial.legendre.leggauss(SECTION_POINTS)
    s = 0.5 * (g + 1.0)
    ws = 0.5 * w
    ns = xs.size
    px = np.repeat(xs, SECTION_POINTS)
    pr = (R[:, None] * s[None, :]).ravel()
    wr = (R[:, None] ** 2 * (ws * s)[None, :]).ravel()  # weight r dr
    e, ref = _locate(prob, px, pr)
    phi, _ = p2(ref)
    lam = np.stack([1.0 - ref[:, 0] - ref[:, 1], ref[:, 0], ref[:, 1]], 1)
    rows = np.repeat(np.arange(ns), SECTION_POINTS)
    tri = prob.mesh.tri[e]
    area = np.repeat(0.5 * R**2, SECTION_POINTS)
    Sp = sp.csr_matrix(
        ((lam * (wr / area)[:, None]).ravel(), (np.repeat(rows, 3), tri[:, :3].ravel())),
        shape=(ns, prob.disc.n1),
    )
    Sq = sp.csr_matrix(
        ((phi * (2.0 * np.pi * wr)[:, None]).ravel(), (np.repeat(rows, 6), tri.ravel())),
        shape=(ns, prob.disc.n2),
    )
    Su = sp.csr_matrix(
        (phi.ravel(), (np.repeat(np.arange(ns * SECTION_POINTS), 6), tri.ravel())),
        shape=(ns * SECTION_POINTS, prob.disc.n2),
    )
    return Sections(
        x_m=np.asarray(x_m, float),
        radius_m=R,
        pressure=Sp,
        flow=Sq,
        axial_velocity=Su,
        weights=(2.0 * np.pi * wr).reshape(ns, SECTION_POINTS),
    )


@dataclass
class WallSampler:
    """Wall edge midpoints: position, outward normal and element gradients."""

    x_m: Array
    r_m: Array
    normal: Array  # (k, 2) outward
    elem: NDArray[np.int64]
    dphi: Array  # (k, 6, 2)
    lateral: NDArray[np.bool_]  # False on step faces


def build_wall(prob: Problem) -> WallSampler:
    mesh, d = prob.mesh, prob.disc
    we = mesh.wall_edges
    e, le = we[:, 0], we[:, 1]
    a = mesh.tri[e, le]
    b = mesh.tri[e, (le + 1) % 3]
    pa, pb = mesh.nodes[a], mesh.nodes[b]
    mid = 0.5 * (pa + pb)
    t = pb - pa
    n = np.stack([t[:, 1], -t[:, 0]], 1)  # outward for counter-clockwise triangles
    n /= np.linalg.norm(n, axis=1)[:, None]
    ref_mid = np.array([[0.5, 0.0], [0.5, 0.5], [0.0, 0.5]])[le]
    _, dref = p2(ref_mid)
    dphi = np.einsum("nak,nkd->nad", dref, d.invJ[e])
    return WallSampler(
        x_m=mid[:, 0], r_m=mid[:, 1], normal=n, elem=e, dphi=dphi, lateral=np.abs(n[:, 0]) < 0.9
    )


def wall_shear_stress(prob: Problem, wall: WallSampler, U: Array, model: ViscosityModel) -> Array:
    """Signed WSS t.(2 mu D).n at wall edge midpoints, Pa (t = (n_r, -n_x): positive
    where the near-wall flow goes downstream)."""
    n2 = prob.disc.n2
    tri = prob.mesh.tri[wall.elem]
    gx = np.einsum("na,nad->nd", U[:n2][tri], wall.dphi)
    gr = np.einsum("na,nad->nd", U[n2 : 2 * n2][tri], wall.dphi)
    # at the wall u = 0 so u_r/r = 0; shear rate from the in-plane gradient
    dxx, drr, dxr = gx[:, 0], gr[:, 1], 0.5 * (gx[:, 1] + gr[:, 0])
    gam = np.sqrt(2.0 * (dxx**2 + drr**2 + 2.0 * dxr**2))
    mu = model.viscosity(gam)
    nx, nr = wall.normal[:, 0], wall.normal[:, 1]
    tx, tr = nr, -nx
    # (2D) n = [2 dxx nx + 2 dxr nr, 2 dxr nx + 2 drr nr]
    sx = 2.0 * dxx * nx + 2.0 * dxr * nr
    sr = 2.0 * dxr * nx + 2.0 * drr * nr
    return -mu * (tx * sx + tr * sr)  # stress of the fluid on the wall


def sign_changes(x: Array, f: Array, lateral: NDArray[np.bool_]) -> tuple[list[float], list[float]]:
    """(separation x, reattachment x): + to - and - to + zero crossings of the WSS
    along the lateral wall, linearly interpolated, m."""
    xs, fs = x[lateral], f[lateral]
    sep: list[float] = []
    rea: list[float] = []
    for i in range(xs.size - 1):
        a, b = fs[i], fs[i + 1]
        if a > 0.0 >= b or a >= 0.0 > b:
            if a == b:
                continue
            sep.append(float(xs[i] + (xs[i + 1] - xs[i]) * a / (a - b)))
        elif a < 0.0 <= b or a <= 0.0 < b:
            if a == b:
                continue
            rea.append(float(xs[i] + (xs[i + 1] - xs[i]) * a / (a - b)))
    return sep, rea


def trim_outlet_zone(
    x: Array, f: Array, lateral: NDArray[np.bool_], rea: list[float], x_end: float, r_out: float
) -> tuple[list[float], bool]:
    """Drop reattachment points within 2 outlet diameters of the outlet (an outlet
    artefact when the recirculation reaches it); report whether the near-wall flow
    is reversed there (then the true reattachment lies beyond the domain)."""
    zone = x_end - 4.0 * r_out
    kept = [v for v in rea if v < zone]
    xs, fs = x[lateral], f[lateral]
    reversed_at_outlet = bool(np.any(fs[xs >= zone] < 0.0)) or len(kept) < len(rea)
    return kept, reversed_at_outlet


def vertex_fields(prob: Problem, U: Array, model: ViscosityModel) -> tuple[Array, Array]:
    """Shear rate and viscosity at the vertices (element-averaged), 1/s and Pa s."""
    mesh, d = prob.mesh, prob.disc
    n2 = d.n2
    tri = mesh.tri
    ux, ur = U[:n2][tri], U[n2 : 2 * n2][tri]
    _, dref = p2(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    dphi = np.einsum("vak,ekd->evad", dref, d.invJ)  # (nel, 3, 6, 2)
    gx = np.einsum("ea,evad->evd", ux, dphi)
    gr = np.einsum("ea,evad->evd", ur, dphi)
    rv = mesh.nodes[tri[:, :3], 1]
    urv = ur[:, :3]
    dtt = np.where(rv > 0.0, urv / np.where(rv > 0.0, rv, 1.0), gr[..., 1])
    dxr = 0.5 * (gx[..., 1] + gr[..., 0])
    gam = np.sqrt(2.0 * (gx[..., 0] ** 2 + gr[..., 1] ** 2 + dtt**2 + 2.0 * dxr**2))
    cnt = np.bincount(tri[:, :3].ravel(), minlength=d.n1)
    gv = np.bincount(tri[:, :3].ravel(), weights=gam.ravel(), minlength=d.n1) / cnt
    return gv, model.viscosity(gv)


def peak_velocity(prob: Problem, U: Array) -> float:
    """Largest velocity magnitude at the P2 nodes, m/s."""
    n2 = prob.disc.n2
    return float(np.max(np.hypot(U[:n2], U[n2 : 2 * n2])))
