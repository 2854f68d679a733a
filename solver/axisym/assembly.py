"""Vectorised assembly of the axisymmetric Taylor-Hood (P2-P1) Navier-Stokes operators.

Unknowns U = [u_x (P2 nodes), u_r (P2 nodes), p (P1 = vertices)]. Weak form in
(x, r) with weight r (the common factor 2 pi is dropped everywhere):

  rho (du/dt + u.grad u, v) + (2 mu(gamma) D(u), D(v)) - (p, div v) - (q, div u)
      - <mu (grad u)^T n, v>_out = -p_out <v.n>_out

with D:D' = u_x,x v_x,x + u_r,r v_r,r + (u_r/r)(v_r/r) + 2 D_xr D'_xr (hoop term
u_r/r), div u = u_x,x + u_r,r + u_r/r and gamma = sqrt(2 D:D). The outlet
term turns the natural condition of the stress form into the gradient-form
"do-nothing" condition mu du/dn - p n = -p_out n, which developed
(Poiseuille/Womersley) flow satisfies exactly.

Element matrices are built for all elements at once by batched products over the
7 quadrature points; the global CSR matrix has a fixed pattern computed once per
mesh and is filled by one ``np.bincount`` per assembly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from solver.axisym.mesh import Mesh
from solver.axisym.reference import (
    EDGE_VERTICES,
    GAUSS3_W,
    REF_VERTICES,
    TRI_POINTS,
    TRI_WEIGHTS,
    edge_points,
    p1,
    p2,
)

Array = NDArray[np.float64]
BACKFLOW_BETA = 1.0
"""Outlet backflow stabilisation coefficient (Bazilevs et al. 2009; Moghadam et
al. 2011): the term -beta rho min(u.n, 0) (u, v)_out removes the energy that
re-entering flow would bring in through the do-nothing outlet; it vanishes where
the flow leaves the domain."""
GAMMA_FLOOR = 1e-6
"""Shear rate floor (1/s) in mu'(gamma)/gamma of the Newton term."""


def _add_block(K: Array, elems: NDArray[np.int64], rows: slice, cols: slice, values: Array) -> None:
    """K[elems, rows, cols] += values, unbuffered (repeated elements accumulate)."""
    # numpy's stubs type ufunc.at's index as integer arrays only; numpy itself takes
    # this tuple of an index array and two slices
    np.add.at(K, (elems, rows, cols), values)  # type: ignore[arg-type]


def _bil(wt: Array, f: Array, g: Array) -> Array:
    """sum_q wt[e,q] f[e,q,a] g[e,q,b] -> (nel, na, nb)."""
    return np.matmul((f * wt[:, :, None]).transpose(0, 2, 1), g)


@dataclass
class FlowState:
    """Velocity quantities at the quadrature points of every element."""

    u: Array  # (nel, nq, 2)
    grad: Array  # (nel, nq, 2, 2): grad[..., i, d] = d u_i / d x_d
    ur_over_r: Array  # (nel, nq)

    def strain(self) -> tuple[Array, Array, Array, Array]:
        """D_xx, D_rr, D_tt, D_xr at the quadrature points, 1/s."""
        g = self.grad
        return g[..., 0, 0], g[..., 1, 1], self.ur_over_r, 0.5 * (g[..., 0, 1] + g[..., 1, 0])

    def shear_rate(self) -> Array:
        """gamma = sqrt(2 D:D), 1/s."""
        dxx, drr, dtt, dxr = self.strain()
        return np.sqrt(2.0 * (dxx**2 + drr**2 + dtt**2 + 2.0 * dxr**2))


class Discretisation:
    """Geometry factors, dof maps and the CSR pattern of one mesh."""

    def __init__(self, mesh: Mesh) -> None:
        self.mesh = mesh
        nodes, tri = mesh.nodes, mesh.tri
        self.n2 = mesh.n_nodes
        self.n1 = mesh.n_vertices
        self.n_dofs = 2 * self.n2 + self.n1
        nel = tri.shape[0]
        p = nodes[tri[:, :3]]
        J = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]], axis=2)  # (nel, 2, 2) columns
        self.det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
        self.invJ = np.linalg.inv(J)
        self.p0 = p[:, 0]
        self.J = J
        self.phi, dref = p2(TRI_POINTS)  # (nq, 6), (nq, 6, 2)
        self.dref = dref
        self.psi = p1(TRI_POINTS)  # (nq, 3)
        self.dphi = np.einsum("qak,ekd->eqad", dref, self.invJ)  # (nel, nq, 6, 2)
        xq = self.p0[:, None, :] + np.einsum("ekl,ql->eqk", J, TRI_POINTS)
        self.xq = xq[..., 0]
        self.rq = xq[..., 1]
        self.wq = np.abs(self.det)[:, None] * TRI_WEIGHTS[None, :] * self.rq  # (nel, nq)
        nq = TRI_POINTS.shape[0]
        self.phi_e = np.broadcast_to(self.phi, (nel, nq, 6))
        self.psi_e = np.broadcast_to(self.psi, (nel, nq, 3))
        self.phi_over_r = self.phi_e / self.rq[:, :, None]
        # constant element blocks
        self.mass = _bil(self.wq, self.phi_e, self.phi_e)  # (nel, 6, 6) weight r
        dx, dr = self.dphi[..., 0], self.dphi[..., 1]
        self.bx = -_bil(self.wq, self.psi_e, dx)  # (nel, 3, 6)
        self.br = -_bil(self.wq, self.psi_e, dr + self.phi_over_r)
        # dofs and CSR pattern
        self.dofs = np.concatenate([tri, tri + self.n2, tri[:, :3] + 2 * self.n2], axis=1)
        rows = np.repeat(self.dofs[:, :, None], 15, axis=2)
        cols = np.repeat(self.dofs[:, None, :], 15, axis=1)
        keys = rows.astype(np.int64).ravel() * self.n_dofs + cols.ravel()
        ukeys, self._inv = np.unique(keys, return_inverse=True)
        self._inv = self._inv.ravel()
        self.nnz = ukeys.size
        self._indices = (ukeys % self.n_dofs).astype(np.int32)
        prow = ukeys // self.n_dofs
        self._indptr = np.searchsorted(prow, np.arange(self.n_dofs + 1)).astype(np.int32)
        self._entry_row = prow
        self._outlet_setup()

    # ------------------------------------------------------------------ helpers
    def matrix(self, data: Array) -> sp.csr_matrix:
        """CSR matrix on the fixed pattern."""
        return sp.csr_matrix((data, self._indices, self._indptr), shape=(self.n_dofs, self.n_dofs))

    def scatter(self, K: Array) -> Array:
        """Sum element matrices (nel, 15, 15) into CSR data."""
        # float64 with float weights (numpy's stub gives the integer return of no weights)
        return cast(Array, np.bincount(self._inv, weights=K.ravel(), minlength=self.nnz))

    def state(self, U: Array) -> FlowState:
        """Velocity, gradient and u_r/r at the quadrature points."""
        tri = self.mesh.tri
        ux = U[: self.n2][tri]
        ur = U[self.n2 : 2 * self.n2][tri]
        u = np.stack([ux @ self.phi.T, ur @ self.phi.T], axis=-1)
        gx = np.einsum("ea,eqad->eqd", ux, self.dphi)
        gr = np.einsum("ea,eqad->eqd", ur, self.dphi)
        grad = np.stack([gx, gr], axis=2)
        return FlowState(u=u, grad=grad, ur_over_r=u[..., 1] / self.rq)

    def vector(self, fx: Array, fr: Array) -> Array:
        """Sum element vectors (nel, 6) for the two momentum rows."""
        out = np.zeros(self.n_dofs)
        tri = self.mesh.tri
        out[: self.n2] = np.bincount(tri.ravel(), weights=fx.ravel(), minlength=self.n2)
        out[self.n2 : 2 * self.n2] = np.bincount(tri.ravel(), weights=fr.ravel(), minlength=self.n2)
        return out

    # ------------------------------------------------------------------ outlet
    def _outlet_setup(self) -> None:
        oe = self.mesh.outlet_edges
        self.out_elem = oe[:, 0]
        if oe.shape[0] == 0:
            self.out_w = np.zeros((0, 3))
            return
        pts = edge_points(oe[:, 1])  # (m, 3, 2)
        m = oe.shape[0]
        val, dref = p2(pts.reshape(-1, 2))
        self.out_phi = val.reshape(m, 3, 6)
        invJ = self.invJ[self.out_elem]
        self.out_dphi = np.einsum("mgak,mkd->mgad", dref.reshape(m, 3, 6, 2), invJ)
        a = REF_VERTICES[EDGE_VERTICES[oe[:, 1], 0]]
        b = REF_VERTICES[EDGE_VERTICES[oe[:, 1], 1]]
        Je = self.J[self.out_elem]
        length = np.linalg.norm(np.einsum("mkl,ml->mk", Je, b - a), axis=1)
        xg = self.p0[self.out_elem][:, None, :] + np.einsum("mkl,mgl->mgk", Je, pts)
        self.out_r = xg[..., 1]
        self.out_w = GAUSS3_W[None, :] * length[:, None] * self.out_r  # (m, 3)
        fx = np.zeros((self.mesh.n_elements, 6))
        np.add.at(fx, self.out_elem, -np.einsum("mg,mga->ma", self.out_w, self.out_phi))
        self.outlet_load = self.vector(fx, np.zeros_like(fx))
        """Load vector per unit outlet pressure (p_out * this is the RHS)."""

    def _outlet_strain(self, U: Array) -> tuple[Array, Array, Array]:
        """(grad u_x, grad u_r, u_r/r) at the outlet Gauss points."""
        tri = self.mesh.tri[self.out_elem]
        ux = U[: self.n2][tri]
        ur = U[self.n2 : 2 * self.n2][tri]
        gx = np.einsum("ma,mgad->mgd", ux, self.out_dphi)
        gr = np.einsum("ma,mgad->mgd", ur, self.out_dphi)
        urv = np.einsum("ma,mga->mg", ur, self.out_phi) / np.maximum(self.out_r, 1e-300)
        return gx, gr, urv

    def _outlet_newton(self, K: Array, U: Array, dmu: Array, rho: float) -> None:
        """d/dU of -<mu(gamma) (grad u)^T n, v>_out through mu, and of the backflow
        term through min(u_x, 0) (added to K)."""
        tri = self.mesh.tri[self.out_elem]
        ux_g = np.einsum("ma,mga->mg", U[: self.n2][tri], self.out_phi)
        ur_g = np.einsum("ma,mga->mg", U[self.n2 : 2 * self.n2][tri], self.out_phi)
        back = -BACKFLOW_BETA * rho * (ux_g < 0.0) * self.out_w
        for row, comp in ((slice(0, 6), ux_g), (slice(6, 12), ur_g)):
            mb = np.einsum("mg,mga,mgb->mab", back * comp, self.out_phi, self.out_phi)
            _add_block(K, self.out_elem, row, slice(0, 6), mb)
        gx, gr, urv = self._outlet_strain(U)
        dxx, drr, dxr = gx[..., 0], gr[..., 1], 0.5 * (gx[..., 1] + gr[..., 0])
        gam = np.sqrt(2.0 * (dxx**2 + drr**2 + urv**2 + 2.0 * dxr**2))
        c = 2.0 * dmu / np.maximum(gam, GAMMA_FLOOR) * self.out_w  # dgamma = 2 D:D(du)/gamma
        dx, dr = self.out_dphi[..., 0], self.out_dphi[..., 1]
        phir = self.out_phi / np.maximum(self.out_r, 1e-300)[..., None]
        Gx = dxx[..., None] * dx + dxr[..., None] * dr
        Gr = drr[..., None] * dr + urv[..., None] * phir + dxr[..., None] * dx
        for row, comp in ((slice(0, 6), gx[..., 0]), (slice(6, 12), gx[..., 1])):
            left = (c * comp)[..., None] * self.out_phi  # (m, 3, 6)
            _add_block(K, self.out_elem, row, slice(0, 6), -np.einsum("mga,mgb->mab", left, Gx))
            _add_block(K, self.out_elem, row, slice(6, 12), -np.einsum("mga,mgb->mab", left, Gr))

    def outlet_ux(self, U: Array) -> Array:
        """u_x at the outlet edge Gauss points (m, 3), m/s."""
        return np.einsum("ma,mga->mg", U[: self.n2][self.mesh.tri[self.out_elem]], self.out_phi)

    def outlet_shear_rate(self, U: Array) -> Array:
        """gamma at the outlet edge Gauss points (m, 3)."""
        tri = self.mesh.tri[self.out_elem]
        ux = U[: self.n2][tri]
        ur = U[self.n2 : 2 * self.n2][tri]
        gx = np.einsum("ma,mgad->mgd", ux, self.out_dphi)
        gr = np.einsum("ma,mgad->mgd", ur, self.out_dphi)
        urv = np.einsum("ma,mga->mg", ur, self.out_phi) / np.maximum(self.out_r, 1e-300)
        dxr = 0.5 * (gx[..., 1] + gr[..., 0])
        return np.sqrt(2.0 * (gx[..., 0] ** 2 + gr[..., 1] ** 2 + urv**2 + 2.0 * dxr**2))

    # ------------------------------------------------------------------ operators
    def element_matrices(
        self,
        mu: Array,
        rho: float,
        conv: FlowState | None = None,
        newton: bool = False,
        dmu: Array | None = None,
        visc_state: FlowState | None = None,
        mass_coef: float = 0.0,
        mu_out: Array | None = None,
        base: bool = True,
        backflow: Array | None = None,
        skew: bool = False,
        out_newton: tuple[Array, Array] | None = None,
    ) -> Array:
        """Element matrices (nel, 15, 15).

        Args:
            mu: viscosity at the quadrature points (nel, nq), Pa s.
            rho: density, kg/m^3.
            conv: advecting velocity (Oseen/Picard term rho (w.grad) u); None = Stokes.
            newton: add the convection Newton term rho (u.grad) w.
            dmu: d mu / d gamma at the quadrature points for the viscous Newton term.
            visc_state: the state whose strain enters the viscous Newton term.
            mass_coef: coefficient of the rho-weighted mass matrix (e.g. 3/(2 dt)).
            mu_out: viscosity at outlet Gauss points (m, 3) for the outlet term.
            base: False leaves out everything but the Newton terms (Jacobian extra).
            backflow: advecting u_x at the outlet Gauss points (m, 3): adds the
                backflow stabilisation -BETA rho min(u.n, 0) (u, v) on the outlet.
            out_newton: (U, dmu at outlet points) adds the derivative of mu in the
                outlet term (Newton).
            skew: add rho/2 (div w) (u, v) (Temam's skew-symmetric convection, energy
                stable for an advecting field w that is only weakly divergence-free).
        """
        nel = mu.shape[0]
        dx, dr = self.dphi[..., 0], self.dphi[..., 1]
        if base:
            wmu = self.wq * mu
            Sxx = _bil(wmu, dx, dx)
            Srr = _bil(wmu, dr, dr)
            XR = _bil(wmu, dr, dx)
            XX = 2.0 * Sxx + Srr
            RR = 2.0 * Srr + Sxx + 2.0 * _bil(wmu, self.phi_over_r, self.phi_over_r)
            RX = XR.transpose(0, 2, 1).copy()
            if mass_coef != 0.0:
                m = (mass_coef * rho) * self.mass
                XX += m
                RR += m
            if conv is not None:
                adv = conv.u[..., 0:1] * dx + conv.u[..., 1:2] * dr
                C = _bil(rho * self.wq, self.phi_e, adv)
                if skew:
                    g = conv.grad
                    div = g[..., 0, 0] + g[..., 1, 1] + conv.ur_over_r
                    C += _bil(0.5 * rho * self.wq * div, self.phi_e, self.phi_e)
                XX += C
                RR += C
        else:
            XX = np.zeros((nel, 6, 6))
            RR, XR, RX = XX.copy(), XX.copy(), XX.copy()
        if conv is not None and newton:
            g = conv.grad
            XX += _bil(rho * self.wq * g[..., 0, 0], self.phi_e, self.phi_e)
            XR += _bil(rho * self.wq * g[..., 0, 1], self.phi_e, self.phi_e)
            RX += _bil(rho * self.wq * g[..., 1, 0], self.phi_e, self.phi_e)
            RR += _bil(rho * self.wq * g[..., 1, 1], self.phi_e, self.phi_e)
        if dmu is not None and visc_state is not None:
            dxx, drr, dtt, dxr = visc_state.strain()
            gam = np.maximum(visc_state.shear_rate(), GAMMA_FLOOR)
            c = 4.0 * self.wq * dmu / gam
            Gx = dxx[..., None] * dx + dxr[..., None] * dr
            Gr = drr[..., None] * dr + dtt[..., None] * self.phi_over_r + dxr[..., None] * dx
            XX += _bil(c, Gx, Gx)
            XR += _bil(c, Gx, Gr)
            RX += _bil(c, Gr, Gx)
            RR += _bil(c, Gr, Gr)
        K = np.zeros((nel, 15, 15))
        if out_newton is not None and self.out_elem.size:
            self._outlet_newton(K, *out_newton, rho=rho)
        K[:, :6, :6] += XX
        K[:, :6, 6:12] += XR
        K[:, 6:12, :6] += RX
        K[:, 6:12, 6:12] += RR
        if base:
            K[:, 12:, :6] = self.bx
            K[:, 12:, 6:12] = self.br
            K[:, :6, 12:] = self.bx.transpose(0, 2, 1)
            K[:, 6:12, 12:] = self.br.transpose(0, 2, 1)
        if base and mu_out is not None and self.out_elem.size:
            w = self.out_w * mu_out
            ox = -np.einsum("mg,mga,mgb->mab", w, self.out_phi, self.out_dphi[..., 0])
            orr = -np.einsum("mg,mga,mgb->mab", w, self.out_phi, self.out_dphi[..., 1])
            _add_block(K, self.out_elem, slice(0, 6), slice(0, 6), ox)
            _add_block(K, self.out_elem, slice(6, 12), slice(0, 6), orr)
        if base and backflow is not None and self.out_elem.size:
            c = -BACKFLOW_BETA * rho * np.minimum(backflow, 0.0) * self.out_w
            mb = np.einsum("mg,mga,mgb->mab", c, self.out_phi, self.out_phi)
            _add_block(K, self.out_elem, slice(0, 6), slice(0, 6), mb)
            _add_block(K, self.out_elem, slice(6, 12), slice(6, 12), mb)
        return K

    def mass_matrix_data(self, rho: float) -> Array:
        """CSR data of the velocity mass matrix rho (u, v)_r."""
        K = np.zeros((self.mesh.n_elements, 15, 15))
        K[:, :6, :6] = rho * self.mass
        K[:, 6:12, 6:12] = rho * self.mass
        return self.scatter(K)
