"""Structured mapped triangle mesh of an axisymmetric lumen, with P2 (Taylor-Hood) nodes.

The lumen is cut at steps into blocks; each block is a mapped grid
x_i (graded along the axis) x eta_j (graded to the wall), r = eta_j R(x), and each
quad is split into two triangles. Across a step the smaller block's radial nodes
are a subset of the larger block's, so the mesh is conforming and the step face is
wall. Axial sizes follow a size function: fine where the lumen is narrow, a jet
zone that coarsens slowly downstream of each throat, coarse elsewhere.

Mesh levels 0..4 refine every length by sqrt(2) per level (2x per two levels).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from solver.axisym.geometry import AxisymGeometry

LEVEL_RATIO = float(np.sqrt(2.0))


@dataclass(frozen=True)
class MeshParameters:
    """Size controls (dimensionless), scaled by the mesh level.

    Attributes:
        radial_cells: radial cells across the widest block at level 0.
        wall_grading: tanh stretching delta (0 = uniform; 1.0 gives wall cells
            ~0.42 of the axis cells).
        aspect_narrow: axial size / (R(x)/radial_cells) in narrow sections.
        aspect_max: axial size / (R_max/radial_cells) far from the lesion.
        jet_growth: axial size growth per unit length downstream of a throat.
        upstream_growth: growth per unit length upstream of a throat.
    """

    radial_cells: int = 8
    wall_grading: float = 1.0
    aspect_narrow: float = 2.0
    aspect_max: float = 4.0
    jet_growth: float = 0.04
    upstream_growth: float = 0.15


@dataclass
class Mesh:
    """P2 triangle mesh in (x, r), m.

    Attributes:
        nodes: (n2, 2) P2 node coordinates (vertices first, then edge midpoints).
        n_vertices: number of vertices (= P1 pressure nodes, the first n_vertices).
        tri: (nel, 6) P2 connectivity: 3 vertices, then midpoints of edges
            (0,1), (1,2), (2,0).
        inlet_nodes, outlet_nodes, wall_nodes, axis_nodes: P2 node indices.
        outlet_edges: (m, 3) element index, local edge (0..2), and unused 0.
        wall_edges: (k, 2) element index and local edge of wall boundary edges,
            ordered along the wall from inlet to outlet.
        level: mesh level it was made at.
    """

    nodes: NDArray[np.float64]
    n_vertices: int
    tri: NDArray[np.int64]
    inlet_nodes: NDArray[np.int64]
    outlet_nodes: NDArray[np.int64]
    wall_nodes: NDArray[np.int64]
    axis_nodes: NDArray[np.int64]
    outlet_edges: NDArray[np.int64]
    wall_edges: NDArray[np.int64]
    level: int
    x_lines: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    block_walls: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = field(default_factory=list)

    def wall_radius(self, x_m: NDArray[np.float64]) -> NDArray[np.float64]:
        """Radius of the discrete (piecewise linear) wall at x; at a step, the
        smaller of the two sides, m."""
        x = np.asarray(x_m, float)
        out = np.full(x.shape, np.inf)
        for xb, rb in self.block_walls:
            inside = (x >= xb[0]) & (x <= xb[-1])
            out = np.where(inside, np.minimum(out, np.interp(x, xb, rb)), out)
        return out

    @property
    def n_elements(self) -> int:
        return int(self.tri.shape[0])

    @property
    def n_nodes(self) -> int:
        return int(self.nodes.shape[0])

    @property
    def vertex_triangles(self) -> NDArray[np.int64]:
        """(nel, 3) vertex connectivity (for plotting)."""
        return self.tri[:, :3]

    def quality(self) -> dict[str, float]:
        """Minimum angle (deg), maximum aspect ratio (longest edge / shortest
        altitude ratio), and minimum area (m^2) of the vertex triangles."""
        p = self.nodes[self.tri[:, :3]]
        e = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 1], p[:, 0] - p[:, 2]], axis=1)
        lens = np.linalg.norm(e, axis=2)
        area = 0.5 * (e[:, 0, 0] * (-e[:, 2, 1]) - e[:, 0, 1] * (-e[:, 2, 0]))
        angs = []
        for a, b in ((0, 2), (1, 0), (2, 1)):
            u, v = e[:, a], -e[:, b]
            c = np.sum(u * v, axis=1) / (lens[:, a] * lens[:, b])
            angs.append(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))
        min_ang = np.min(np.stack(angs, axis=1))
        aspect = lens.max(axis=1) ** 2 / (2.0 * np.abs(area))
        return {
            "min_angle_deg": float(min_ang),
            "max_aspect_ratio": float(aspect.max()),
            "min_area_m2": float(area.min()),
        }


def _radial_distribution(n: int, grading: float) -> NDArray[np.float64]:
    s = np.linspace(0.0, 1.0, n + 1)
    if grading <= 0.0:
        return s
    return np.tanh(grading * s) / np.tanh(grading)


def _fill_outer(eta_inner_top: float, n: int, grading: float) -> NDArray[np.float64]:
    """n cells from eta_inner_top to 1, graded to the wall (excluding the first point)."""
    s = _radial_distribution(n, grading)
    return eta_inner_top + (1.0 - eta_inner_top) * s[1:]


def _size_function(
    geom: AxisymGeometry, xs: NDArray[np.float64], ny: int, par: MeshParameters
) -> NDArray[np.float64]:
    """Target axial cell size h(x), m."""
    r_max = float(np.max(geom.r_m))
    r_here = np.minimum(geom.radius(xs, "left"), geom.radius(xs, "right"))
    h = np.minimum(par.aspect_narrow * r_here / ny, par.aspect_max * r_max / ny)
    # local minima of the wall radius (throats, steps): jet zone downstream
    x, r = geom.x_m, geom.r_m
    mins = []
    for i in range(x.size):
        lo = r[i - 1] if i > 0 else np.inf
        hi = r[i + 1] if i < x.size - 1 else np.inf
        if r[i] <= lo and r[i] <= hi and r[i] < 0.98 * r_max:
            mins.append((x[i], r[i]))
    for xt, rt in mins:
        h_t = par.aspect_narrow * rt / ny
        down = h_t + par.jet_growth * np.maximum(xs - xt, 0.0)
        up = h_t + par.upstream_growth * np.maximum(xt - xs, 0.0)
        h = np.minimum(h, np.where(xs >= xt, down, up))
    return h


def _axial_nodes(
    a: float, b: float, geom: AxisymGeometry, ny: int, par: MeshParameters
) -> NDArray[np.float64]:
    """Nodes in [a, b] distributed by the size function (integrate dx/h)."""
    xs = np.linspace(a, b, 4001)
    h = _size_function(geom, xs, ny, par)
    inv = 1.0 / h
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(xs))])
    n = max(1, int(np.ceil(cum[-1])))
    targets = np.linspace(0.0, cum[-1], n + 1)
    nodes = np.interp(targets, cum, xs)
    nodes[0], nodes[-1] = a, b
    return nodes


def build_mesh(geom: AxisymGeometry, level: int = 2, par: MeshParameters | None = None) -> Mesh:
    """Mesh the lumen at mesh level 0..4 (see module docstring)."""
    if not 0 <= level <= 6:
        raise ValueError("mesh_level must be in 0..6")
    par = par or MeshParameters()
    scale = LEVEL_RATIO**level
    ny_base = max(2, int(round(par.radial_cells * scale)))
    x, r = geom.x_m, geom.r_m
    steps = geom.step_indices()
    # blocks: index ranges of wall points between steps
    bounds = [0] + [s + 1 for s in steps] + [x.size]
    blocks = [(bounds[k], bounds[k + 1]) for k in range(len(bounds) - 1)]
    nb = len(blocks)
    r_start = [r[i0] for i0, _ in blocks]
    r_end = [r[i1 - 1] for _, i1 in blocks]
    # radial distributions: roots are blocks whose step neighbours are all larger
    etas: list[NDArray[np.float64] | None] = [None] * nb
    r_max = float(np.max(r))

    def n_for(frac: float) -> int:
        return max(2, int(round(ny_base * frac)))

    def derive(src_eta: NDArray[np.float64], r_src: float, r_here: float) -> NDArray[np.float64]:
        inner = src_eta * (r_src / r_here)
        n_out = n_for(1.0 - r_src / r_here)
        return np.concatenate([inner, _fill_outer(inner[-1], n_out, par.wall_grading)])

    for _ in range(nb):
        for k in range(nb):
            if etas[k] is not None:
                continue
            smaller = []
            if k > 0 and r_end[k - 1] < r_start[k]:
                smaller.append(("left", k - 1, r_end[k - 1], r_start[k]))
            if k < nb - 1 and r_start[k + 1] < r_end[k]:
                smaller.append(("right", k + 1, r_start[k + 1], r_end[k]))
            if len(smaller) == 2:
                raise ValueError(
                    "geometry: a wider section between a step up and a step down is not "
                    "supported by the mapped mesh; replace one step by a steep ramp"
                )
            if not smaller:
                rb = max(float(np.max(r[blocks[k][0] : blocks[k][1]])), 1e-300)
                etas[k] = _radial_distribution(n_for(rb / r_max), par.wall_grading)
            else:
                _, src, r_src, r_here = smaller[0]
                src_eta = etas[src]
                if src_eta is not None:
                    etas[k] = derive(src_eta, r_src, r_here)
        if all(e is not None for e in etas):
            break
    # axial nodes per block, with kinks as breakpoints
    kinks = geom.kinks() if not geom.smooth else np.zeros(0)
    extra = np.array(list(geom.markers_m.values()), float)
    all_x: list[NDArray[np.float64]] = []
    tris: list[NDArray[np.float64]] = []  # (m, 3, 2) vertex coordinates
    prev_col: NDArray[np.float64] | None = None
    walls: list[tuple[NDArray[np.float64], NDArray[np.float64]]] = []
    for k, (i0, i1) in enumerate(blocks):
        a, b = x[i0], x[i1 - 1]
        bps = np.concatenate([[a, b], kinks, extra, x[i0:i1] if not geom.smooth else []])
        bps = np.unique(bps[(bps >= a) & (bps <= b)])
        h_min = 0.25 * float(np.min(_size_function(geom, np.linspace(a, b, 200), ny_base, par)))
        keep = [bps[0]]
        for v in bps[1:]:
            if v - keep[-1] > h_min:
                keep.append(v)
        keep[-1] = b
        xn = np.concatenate(
            [
                _axial_nodes(keep[m], keep[m + 1], geom, ny_base, par)[:-1]
                for m in range(len(keep) - 1)
            ]
            + [[b]]
        )
        all_x.append(xn)
        eta = etas[k]
        assert eta is not None  # nb passes above reach every block of the chain
        xs_blk = x[i0:i1]
        rs_blk = r[i0:i1]
        R = np.interp(xn, xs_blk, rs_blk)
        walls.append((xn, R))
        X = np.repeat(xn[:, None], eta.size, axis=1)
        Rg = R[:, None] * eta[None, :]
        if prev_col is not None and k > 0:
            # exact coincidence with the previous block's step line
            pc = prev_col
            if pc.size <= eta.size:
                Rg[0, : pc.size] = pc
            else:
                Rg_prevfix = Rg[0]
                # previous block larger: its inner nodes must equal ours
                tris_last = tris[-1]
                sel = np.isclose(tris_last[..., 0], xn[0])
                vals = tris_last[..., 1][sel]
                for j in range(Rg_prevfix.size):
                    m = np.argmin(np.abs(vals - Rg_prevfix[j]))
                    Rg_prevfix[j] = vals[m]
        prev_col = Rg[-1].copy()
        nxk, nyk = xn.size - 1, eta.size - 1
        gi, gj = np.meshgrid(np.arange(nxk), np.arange(nyk), indexing="ij")
        ii, jj = gi.ravel(), gj.ravel()
        p00 = np.stack([X[ii, jj], Rg[ii, jj]], -1)
        p10 = np.stack([X[ii + 1, jj], Rg[ii + 1, jj]], -1)
        p11 = np.stack([X[ii + 1, jj + 1], Rg[ii + 1, jj + 1]], -1)
        p01 = np.stack([X[ii, jj + 1], Rg[ii, jj + 1]], -1)
        # default diagonal p00-p11; flip at the inlet-wall corner quads so that no
        # triangle has two edges on Dirichlet boundaries (Taylor-Hood requirement)
        flip = (nyk - 1 == jj) & ((ii == 0) | (nxk - 1 == ii)) & ~((nxk - 1 == ii) & (k == nb - 1))
        t1 = np.where(
            flip[:, None, None], np.stack([p00, p10, p01], 1), np.stack([p00, p10, p11], 1)
        )
        t2 = np.where(
            flip[:, None, None], np.stack([p10, p11, p01], 1), np.stack([p00, p11, p01], 1)
        )
        tris.append(np.concatenate([t1, t2], axis=0))
    if prev_col is None:  # pragma: no cover
        raise ValueError("geometry: empty")
    T = np.concatenate(tris, axis=0)
    mesh = _finalise(T, geom, level, np.unique(np.concatenate(all_x)))
    mesh.block_walls = walls
    return mesh


def _finalise(
    T: NDArray[np.float64], geom: AxisymGeometry, level: int, x_lines: NDArray[np.float64]
) -> Mesh:
    """Number vertices, add P2 midpoints, find boundaries."""
    L = float(geom.x_end_m - geom.x_start_m)
    q = 1e-10 * max(L, float(np.max(geom.r_m)))
    pts = T.reshape(-1, 2)
    key = np.round(pts / q).astype(np.int64)
    uniq, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    # representative coordinates
    verts = np.zeros((uniq.shape[0], 2))
    verts[inv] = pts
    # order vertices along x then r (good locality)
    order = np.lexsort((verts[:, 1], verts[:, 0]))
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    verts = verts[order]
    tv = rank[inv].reshape(-1, 3)
    # orient counter-clockwise
    p = verts[tv]
    area2 = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 2, 0] - p[:, 0, 0]) * (
        p[:, 1, 1] - p[:, 0, 1]
    )
    neg = area2 < 0
    tv[neg] = tv[neg][:, [0, 2, 1]]
    if np.any(np.abs(area2) <= 0):
        raise ValueError("mesh: degenerate triangle (check the wall profile)")
    nv = verts.shape[0]
    # edges
    e_local = np.array([[0, 1], [1, 2], [2, 0]])
    edges = tv[:, e_local]  # (nel, 3, 2)
    es = np.sort(edges, axis=2).reshape(-1, 2)
    ekey = es[:, 0] * nv + es[:, 1]
    ue, einv, ecount = np.unique(ekey, return_inverse=True, return_counts=True)
    einv = einv.ravel()
    ea, eb = ue // nv, ue % nv
    mids = 0.5 * (verts[ea] + verts[eb])
    nodes = np.concatenate([verts, mids], axis=0)
    tri = np.concatenate([tv, nv + einv.reshape(-1, 3)], axis=1).astype(np.int64)
    # boundary edges
    bmask = ecount[einv] == 1  # per (element, local edge)
    belem, bloc = np.nonzero(bmask.reshape(-1, 3))
    ga = tv[belem, e_local[bloc, 0]]
    gb = tv[belem, e_local[bloc, 1]]
    gm = nv + einv.reshape(-1, 3)[belem, bloc]
    xa, xb = verts[ga, 0], verts[gb, 0]
    ra, rb = verts[ga, 1], verts[gb, 1]
    tol = 1e-9 * max(L, 1e-300)
    rtol = 1e-9 * float(np.max(geom.r_m))
    is_in = (np.abs(xa - geom.x_start_m) < tol) & (np.abs(xb - geom.x_start_m) < tol)
    is_out = (np.abs(xa - geom.x_end_m) < tol) & (np.abs(xb - geom.x_end_m) < tol)
    is_axis = (ra < rtol) & (rb < rtol)
    is_wall = ~(is_in | is_out | is_axis)

    def nodes_of(mask: NDArray[np.bool_]) -> NDArray[np.int64]:
        return np.unique(np.concatenate([ga[mask], gb[mask], gm[mask]])).astype(np.int64)

    wall_e = np.stack([belem[is_wall], bloc[is_wall]], 1)
    # order wall edges along the wall: by midpoint x, then by r (step faces)
    wm = nodes[gm[is_wall]]
    up = np.where(wm[:, 1] > 0, 1.0, 1.0)
    wall_e = wall_e[np.lexsort((wm[:, 1] * up, wm[:, 0]))]
    out_e = np.stack([belem[is_out], bloc[is_out], np.zeros(int(is_out.sum()), int)], 1)
    return Mesh(
        nodes=nodes,
        n_vertices=nv,
        tri=tri,
        inlet_nodes=nodes_of(is_in),
        outlet_nodes=nodes_of(is_out),
        wall_nodes=nodes_of(is_wall),
        axis_nodes=nodes_of(is_axis),
        outlet_edges=out_e.astype(np.int64),
        wall_edges=wall_e.astype(np.int64),
        level=level,
        x_lines=x_lines,
    )
