"""A coarse, JSON-safe snapshot of the 2D velocity field, for figures.

The P2 nodal velocity of the 2D solution is interpolated (linearly, on the vertex
triangulation) onto a regular (x, r) grid of modest size; points outside the lumen
are NaN. Also carries the wall line and the recirculation extent along the wall.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

GRID_NX: int = 240
GRID_NR: int = 24


def snapshot_from_mesh(
    nodes: ArrayLike,
    tri: ArrayLike,
    n_vertices: int,
    ux: ArrayLike,
    ur: ArrayLike,
    wall_x_m: ArrayLike,
    wall_r_m: ArrayLike,
    t_s: float | None = None,
    nx: int = GRID_NX,
    nr: int = GRID_NR,
) -> dict[str, Any]:
    """Regular-grid (r, x) arrays of axial and radial velocity, m/s (NaN outside)."""
    from matplotlib.tri import LinearTriInterpolator, Triangulation

    nodes = np.asarray(nodes, dtype=float)
    tri = np.asarray(tri)[:, :3]
    nv = int(n_vertices)
    ux = np.asarray(ux, dtype=float)[:nv]
    ur = np.asarray(ur, dtype=float)[:nv]
    tr = Triangulation(nodes[:nv, 0], nodes[:nv, 1], tri)
    wx = np.asarray(wall_x_m, dtype=float)
    wr = np.asarray(wall_r_m, dtype=float)
    x = np.linspace(wx[0], wx[-1], nx)
    r = np.linspace(0.0, float(np.max(wr)), nr)
    xg, rg = np.meshgrid(x, r)
    U = np.asarray(LinearTriInterpolator(tr, ux)(xg, rg).filled(np.nan))
    V = np.asarray(LinearTriInterpolator(tr, ur)(xg, rg).filled(np.nan))
    rw = np.interp(x, wx, wr)
    outside = rg > rw[None, :]
    U[outside] = np.nan
    V[outside] = np.nan

    def clean(a: NDArray[np.float64]) -> list[list[float | None]]:
        return [[None if not np.isfinite(v) else round(float(v), 5) for v in row] for row in a]

    return {
        "x_m": x.tolist(),
        "r_m": r.tolist(),
        "u_m_s": clean(U),
        "v_m_s": clean(V),
        "wall_x_m": wx.tolist(),
        "wall_r_m": wr.tolist(),
        "t_s": None if t_s is None else float(t_s),
    }


def as_arrays(field: dict[str, Any]) -> dict[str, Any]:
    """The snapshot with None turned back into NaN arrays."""
    out = dict(field)
    for k in ("u_m_s", "v_m_s"):
        if k in out:
            out[k] = np.array(
                [[np.nan if v is None else v for v in row] for row in out[k]], dtype=float
            )
    return out
