"""Validation figures and agreement tables of the 2D solver (printed, never asserted).

- FDA nozzle, throat Re 500: centreline axial velocity and wall pressure against the
  five labs' PIV data (shared/reference/fda-nozzle/), for the given mesh levels.
- Varghese et al. 2007 stenosis, Re 500: separation, reattachment, pressure drop
  per mesh level against the OpenFOAM peer run
  (tests/axisym_validation/data/openfoam_varghese_re500.json).

Usage::

    .venv/bin/python bench/bench_axisym_validation.py --levels 0,1,2 --out docs/figures
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from research import axisym_validation_cases as vc  # noqa: E402
from solver.axisym import AxisymSettings, solve_steady  # noqa: E402
from solver.rheology import Newtonian  # noqa: E402

SHARED = REPO.parent / "shared"
FDA_DIR = SHARED / "reference" / "fda-nozzle" / "sudden-expansion-re500"
PEER = REPO / "tests" / "axisym_validation" / "data" / "openfoam_varghese_re500.json"


def fda(levels: list[int], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labs = vc.read_piv_directory(FDA_DIR)
    geom = vc.fda_nozzle_geometry()
    q = vc.fda_flow_for_throat_reynolds(500.0)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for d in labs:
        cl = d.centreline_velocity()
        a1.plot(cl[:, 0] * 1e3, cl[:, 1], "o", ms=4, alpha=0.6, label=f"lab {d.code}")
        wp = d.wall_pressure()
        if wp is not None:
            a2.plot(wp[:, 0] * 1e3, wp[:, 1], "o", ms=4, alpha=0.6, label=f"lab {d.code}")
    z, lo, hi, _ = vc.lab_spread(labs, "centreline")
    print("FDA nozzle Re 500: centreline u [m/s] vs lab min/max")
    for lv in levels:
        t0 = time.perf_counter()
        res = solve_steady(
            geom,
            q,
            Newtonian(vc.FDA_VISCOSITY_PA_S),
            AxisymSettings(mesh_level=lv, density_kg_m3=vc.FDA_DENSITY_KG_M3),
        )
        wall = time.perf_counter() - t0
        s = res.snapshot
        ax = s.r_m < 1e-12
        o = np.argsort(s.x_m[ax])
        za, ua = s.x_m[ax][o], s.ux_m_s[ax][o]
        radius = np.minimum(geom.radius(s.x_m, "left"), geom.radius(s.x_m, "right"))
        w = np.abs(s.r_m - radius) < 1e-9
        ow = np.argsort(s.x_m[w])
        zw, pw = s.x_m[w][ow], s.pressure_pa[w][ow]
        pw = pw - np.interp(0.032, zw, pw)
        sel = (za > -0.1) & (za < 0.09)
        a1.plot(za[sel] * 1e3, ua[sel], "-", lw=1.5, label=f"coroflow level {lv}")
        selw = (zw > -0.1) & (zw < 0.035)
        a2.plot(zw[selw] * 1e3, pw[selw], "-", lw=1.5, label=f"coroflow level {lv}")
        u = np.interp(z, za, ua)
        dev = np.maximum(lo - u, 0) + np.maximum(u - hi, 0)
        print(
            f"  level {lv}: {res.n_elements} el, {wall:.1f} s; max excess over lab spread "
            f"{dev.max():.4f} m/s at z = {z[np.argmax(dev)] * 1e3:.0f} mm; u(0) = {np.interp(0, za, ua):.4f}"
        )
    a1.set_ylabel("centreline axial velocity [m/s]")
    a2.set_ylabel("wall pressure - p(32 mm) [Pa]")
    a2.set_xlabel("z [mm] (sudden expansion at 0)")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    a1.set_title("FDA nozzle, sudden expansion, throat Re 500")
    fig.tight_layout()
    path = out / "axisym-fda-re500.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(f"  figure: {path}")


def varghese(levels: list[int]) -> None:
    peer = json.loads(PEER.read_text())
    fine = max(peer["runs"], key=lambda r: r["n_cells"])
    d0, mu, rho = 0.004, 0.0035, 1060.0
    geom = vc.varghese_geometry(d0)
    q = vc.varghese_flow(d0, 500.0, rho, mu)
    print("\nVarghese stenosis Re 500 (x from the throat, in D0)")
    print("| solver | cells/elements | x_s/D0 | x_r/D0 | dp(-2D0, 10D0) [Pa] | wall [s] |")
    print("|---|---|---|---|---|---|")
    for r in peer["runs"]:
        print(
            f"| OpenFOAM simpleFoam (scale {r['mesh_scale']}) | {r['n_cells']} | "
            f"{r['separation_x_over_d0']:.3f} | {r['reattachment_x_over_d0']:.3f} | "
            f"{r['pressure_drop_pa']:.1f} | - |"
        )
    for lv in levels:
        t0 = time.perf_counter()
        res = solve_steady(geom, q, Newtonian(mu), AxisymSettings(mesh_level=lv, density_kg_m3=rho))
        wall = time.perf_counter() - t0
        dp = float(res.pressure_at(-2 * d0)) - float(res.pressure_at(10 * d0))
        xs = res.separation_x_m[0] / d0 if res.separation_x_m else math.nan
        xr = res.reattachment_x_m[-1] / d0 if res.reattachment_x_m else math.nan
        print(
            f"| coroflow P2-P1 level {lv} | {res.n_elements} | {xs:.3f} | {xr:.3f} | {dp:.1f} | {wall:.1f} |"
        )
    print(f"(peer fine-mesh reattachment {fine['reattachment_x_over_d0']:.3f} D0)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--levels", default="0,1,2")
    ap.add_argument("--out", default=str(REPO / "docs" / "figures"))
    ap.add_argument("--only", choices=["fda", "varghese"], default=None)
    args = ap.parse_args()
    levels = [int(v) for v in args.levels.split(",")]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"load {os.getloadavg()}")
    if args.only in (None, "fda"):
        fda(levels, out)
    if args.only in (None, "varghese"):
        varghese(levels)
    print(f"load {os.getloadavg()}")


if __name__ == "__main__":
    main()
