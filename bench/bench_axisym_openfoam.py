"""Peer comparison: the same steady axisymmetric stenosis case in OpenFOAM (simpleFoam).

Builds a 5-degree wedge mesh with blockMesh (one block, axis collapsed, the wall
a polyLine through the lumen profile), a developed (Poiseuille) inlet profile,
zero outlet pressure, laminar Newtonian or generalized-Newtonian viscosity
(OpenFOAM's ``singlePhaseTransportModel``), runs simpleFoam to a steady state,
and extracts: section-averaged pressures, the pressure drop, the peak velocity,
and the separation and reattachment points (sign changes of the axial wall shear
stress downstream of the throat).

Needs OpenFOAM v1912 from Debian (``apt-get install openfoam``; the binaries
work with ``WM_PROJECT_DIR=/usr/share/openfoam``, see reference/LITERATURE.md).

Usage (prints a table and writes JSON)::

    .venv/bin/python bench/bench_axisym_openfoam.py varghese --json out.json
    .venv/bin/python bench/bench_axisym_openfoam.py stenosis --flow-ml-s 1.5

Units SI; the Varghese case is run with D0 = 4 mm and the fluid's mu, rho such
that Re = 500.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

WEDGE_HALF_ANGLE_DEG = 2.5


@dataclass
class FoamCase:
    x_wall: np.ndarray
    r_wall: np.ndarray
    flow_m3_s: float
    nu_m2_s: float
    density: float
    sections: list[tuple[float, float, int, float]]  # (x_start, x_end, cells, grading)
    radial_cells: int
    radial_grading: float  # last/first cell size (wall cells smaller when < 1)
    transport: str = "Newtonian"
    transport_coeffs: dict[str, float] | None = None
    block_mesh_text: str | None = None  # a ready blockMeshDict (multi-block cases)


@dataclass
class FoamResult:
    n_cells: int
    iterations: int
    wall_time_s: float
    converged: bool
    pressure_sections: dict[str, float]
    pressure_drop_pa: float
    peak_velocity_m_s: float
    separation_x_m: float | None
    reattachment_x_m: float | None
    wall_shear_inlet_pa: float = float("nan")


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def _point(x: float, r: float, side: int) -> str:
    a = math.radians(WEDGE_HALF_ANGLE_DEG)
    return f"({_fmt(x)} {_fmt(r * math.cos(a))} {_fmt(side * r * math.sin(a))})"


def write_block_mesh(case: FoamCase, d: Path) -> None:
    if case.block_mesh_text is not None:
        (d / "system").mkdir(parents=True, exist_ok=True)
        (d / "system" / "blockMeshDict").write_text(case.block_mesh_text)
        return
    x0, x1 = float(case.x_wall[0]), float(case.x_wall[-1])
    r0, r1 = float(case.r_wall[0]), float(case.r_wall[-1])
    verts = [
        _point(x0, 0.0, -1),
        _point(x1, 0.0, -1),
        _point(x1, r1, -1),
        _point(x0, r0, -1),
        _point(x0, 0.0, 1),
        _point(x1, 0.0, 1),
        _point(x1, r1, 1),
        _point(x0, r0, 1),
    ]
    n_x = sum(s[2] for s in case.sections)
    total = x1 - x0
    xgrad = " ".join(
        f"({(s[1] - s[0]) / total:.10g} {s[2] / n_x:.10g} {s[3]:.10g})" for s in case.sections
    )
    inner = [(x, r) for x, r in zip(case.x_wall[1:-1], case.r_wall[1:-1], strict=True)]
    back = " ".join(_point(x, r, -1) for x, r in inner)
    front = " ".join(_point(x, r, 1) for x, r in inner)
    text = f"""FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}
convertToMeters 1;
vertices ( {" ".join(verts)} );
blocks ( hex (0 1 2 3 4 5 6 7) ({n_x} {case.radial_cells} 1)
  simpleGrading (({xgrad}) {case.radial_grading} 1) );
edges ( polyLine 3 2 ( {back} ) polyLine 7 6 ( {front} ) );
boundary (
  inlet {{ type patch; faces ((0 4 7 3)); }}
  outlet {{ type patch; faces ((1 2 6 5)); }}
  wall {{ type wall; faces ((3 7 6 2)); }}
  axis {{ type empty; faces ((0 1 5 4)); }}
  back {{ type wedge; faces ((0 3 2 1)); }}
  front {{ type wedge; faces ((4 5 6 7)); }}
);
"""
    (d / "system").mkdir(parents=True, exist_ok=True)
    (d / "system" / "blockMeshDict").write_text(text)


def write_dicts(case: FoamCase, d: Path, iterations: int) -> None:
    sysd, const = d / "system", d / "constant"
    sysd.mkdir(exist_ok=True)
    const.mkdir(exist_ok=True)
    (sysd / "controlDict").write_text(
        f"""FoamFile {{ version 2.0; format ascii; class dictionary; object controlDict; }}
application simpleFoam; startFrom startTime; startTime 0; stopAt endTime; endTime {iterations};
deltaT 1; writeControl timeStep; writeInterval {iterations}; purgeWrite 1; writeFormat ascii;
writePrecision 10; runTimeModifiable true;
"""
    )
    (sysd / "fvSchemes").write_text(
        """FoamFile { version 2.0; format ascii; class dictionary; object fvSchemes; }
ddtSchemes { default steadyState; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) bounded Gauss linearUpwind grad(U);
  div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
wallDist { method meshWave; }
"""
    )
    (sysd / "fvSolution").write_text(
        """FoamFile { version 2.0; format ascii; class dictionary; object fvSolution; }
solvers {
  p { solver GAMG; smoother GaussSeidel; tolerance 1e-10; relTol 0.05; }
  U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-10; relTol 0.05; }
}
SIMPLE { nNonOrthogonalCorrectors 0; consistent yes;
  residualControl { p 1e-7; U 1e-8; } }
relaxationFactors { equations { U 0.9; } fields { p 1.0; } }
"""
    )
    coeffs = ""
    if case.transport != "Newtonian":
        body = " ".join(f"{k} {v:.10g};" for k, v in (case.transport_coeffs or {}).items())
        coeffs = f"{case.transport}Coeffs {{ {body} }}"
    (const / "transportProperties").write_text(
        f"""FoamFile {{ version 2.0; format ascii; class dictionary; object transportProperties; }}
transportModel {case.transport};
nu {case.nu_m2_s:.10g};
{coeffs}
"""
    )
    (const / "turbulenceProperties").write_text(
        """FoamFile { version 2.0; format ascii; class dictionary; object turbulenceProperties; }
simulationType laminar;
"""
    )


def _run(cmd: list[str], d: Path, log: str) -> None:
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    with open(d / log, "w") as fh:
        res = subprocess.run(cmd + ["-case", str(d)], stdout=fh, stderr=subprocess.STDOUT, env=env)
    if res.returncode != 0:
        tail = (d / log).read_text()[-2000:]
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{tail}")


_RES = re.compile(r"Solving for (Ux|Uy|p), Initial residual = ([0-9.eE+-]+)")


def _run_to_convergence(
    d: Path, tol_u: float = 1e-9, tol_p: float = 1e-7, window: int = 20
) -> bool:
    """Run simpleFoam; when Ux, Uy and p initial residuals stay below the tolerances
    for ``window`` iterations, ask it to write and stop (the wedge component Uz has
    a meaningless relative residual, so residualControl cannot be used)."""
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    log_path = d / "log.simpleFoam"
    with open(log_path, "w") as fh:
        proc = subprocess.Popen(
            ["simpleFoam", "-case", str(d)], stdout=fh, stderr=subprocess.STDOUT, env=env
        )
        converged = False
        while proc.poll() is None:
            time.sleep(2.0)
            text = log_path.read_text()
            blocks = text.split("\nTime = ")[-window - 1 : -1]
            if len(blocks) < window:
                continue
            ok = True
            for b in blocks:
                res = {k: float(v) for k, v in _RES.findall(b)}
                if (
                    not res
                    or res.get("Ux", 1) > tol_u
                    or res.get("Uy", 1) > tol_u
                    or res.get("p", 1) > tol_p
                ):
                    ok = False
                    break
            if ok and not converged:
                converged = True
                cd = d / "system" / "controlDict"
                cd.write_text(cd.read_text().replace("stopAt endTime;", "stopAt writeNow;"))
        if proc.returncode != 0:
            raise RuntimeError(f"simpleFoam failed:\n{log_path.read_text()[-2000:]}")
    return converged


def _read_field(path: Path, patch: str | None = None) -> np.ndarray:
    """internalField (patch None) or a patch's value of an ASCII OpenFOAM field file."""
    text = path.read_text()
    if patch is not None:
        m = re.search(rf"\n\s*{patch}\s*\{{(.*?)\n\s*\}}", text, re.S)
        if m is None:
            raise KeyError(f"{path}: no patch {patch}")
        text = m.group(1)
        m = re.search(r"value\s+nonuniform\s+List<(\w+)>\s*(\d+)\s*\((.*?)\)\s*;", text, re.S)
    else:
        m = re.search(
            r"internalField\s+nonuniform\s+List<(\w+)>\s*(\d+)\s*\((.*?)\)\s*;", text, re.S
        )
    if m is None:
        raise ValueError(f"{path}: no nonuniform list for {patch or 'internalField'}")
    kind, n, body = m.group(1), int(m.group(2)), m.group(3)
    if kind == "vector":
        vals = re.findall(r"\(([^()]*)\)", body)
        arr = np.array([[float(t) for t in v.split()] for v in vals])
    else:
        arr = np.array([float(t) for t in body.split()])
    if arr.shape[0] != n:
        raise ValueError(f"{path}: expected {n} values, got {arr.shape[0]}")
    return arr


def write_initial_fields(case: FoamCase, d: Path) -> None:
    zero = d / "0"
    zero.mkdir(exist_ok=True)
    _run(["postProcess", "-func", "writeCellCentres", "-time", "0"], d, "log.centres0")
    cf = _read_field(zero / "C", "inlet")
    r = np.hypot(cf[:, 1], cf[:, 2])
    r_in = float(case.r_wall[0])
    u_mean = case.flow_m3_s / (math.pi * r_in**2)
    ux = 2.0 * u_mean * (1.0 - (r / r_in) ** 2)
    vals = "\n".join(f"({v:.10g} 0 0)" for v in ux)
    (zero / "U").write_text(
        f"""FoamFile {{ version 2.0; format ascii; class volVectorField; object U; }}
dimensions [0 1 -1 0 0 0 0];
internalField uniform ({u_mean:.10g} 0 0);
boundaryField {{
  inlet {{ type fixedValue; value nonuniform List<vector> {len(ux)} (
{vals}
); }}
  outlet {{ type zeroGradient; }}
  wall {{ type noSlip; }}
  axis {{ type empty; }}
  front {{ type wedge; }}
  back {{ type wedge; }}
}}
"""
    )
    (zero / "p").write_text(
        """FoamFile { version 2.0; format ascii; class volScalarField; object p; }
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField {
  inlet { type zeroGradient; }
  outlet { type fixedValue; value uniform 0; }
  wall { type zeroGradient; }
  axis { type empty; }
  front { type wedge; }
  back { type wedge; }
}
"""
    )
    for f in ("C", "Cx", "Cy", "Cz"):
        (zero / f).unlink(missing_ok=True)


def _sign_changes(
    x: np.ndarray, tau: np.ndarray, x_after: float
) -> tuple[float | None, float | None]:
    order = np.argsort(x)
    x, tau = x[order], tau[order]
    sel = x > x_after
    x, tau = x[sel], tau[sel]
    neg = tau < 0.0
    if not np.any(neg):
        return None, None
    i = int(np.argmax(neg))  # first negative
    xs = x[i - 1] + (x[i] - x[i - 1]) * tau[i - 1] / (tau[i - 1] - tau[i]) if i > 0 else x[i]
    rest = np.nonzero(~neg[i:])[0]
    if rest.size == 0:
        return float(xs), None
    j = i + int(rest[0])
    xr = x[j - 1] + (x[j] - x[j - 1]) * tau[j - 1] / (tau[j - 1] - tau[j])
    return float(xs), float(xr)


def run_case(
    case: FoamCase,
    workdir: Path,
    sections: dict[str, float],
    x_throat: float,
    iterations: int = 6000,
) -> FoamResult:
    if shutil.which("simpleFoam") is None:
        raise RuntimeError("OpenFOAM not found: apt-get install openfoam")
    write_block_mesh(case, workdir)
    write_dicts(case, workdir, iterations)
    _run(["blockMesh"], workdir, "log.blockMesh")
    write_initial_fields(case, workdir)
    t0 = time.perf_counter()
    converged = _run_to_convergence(workdir)
    wall = time.perf_counter() - t0
    times = sorted(
        (
            p
            for p in workdir.iterdir()
            if p.is_dir() and re.fullmatch(r"\d+", p.name) and p.name != "0"
        ),
        key=lambda p: int(p.name),
    )
    last = times[-1]
    _run(
        ["simpleFoam", "-postProcess", "-func", "wallShearStress", "-latestTime"],
        workdir,
        "log.wss",
    )
    _run(["postProcess", "-func", "writeCellCentres", "-latestTime"], workdir, "log.centres")
    _run(["postProcess", "-func", "writeCellVolumes", "-latestTime"], workdir, "log.volumes")
    c = _read_field(last / "C")
    vol = _read_field(last / "V")
    p = _read_field(last / "p") * case.density  # kinematic -> Pa
    u = _read_field(last / "U")
    wss = _read_field(last / "wallShearStress", "wall")
    cw = _read_field(last / "C", "wall")
    # OpenFOAM's wallShearStress (kinematic) is -nu (grad U + grad U^T) . n_wall: its x
    # component is negative under forward near-wall flow (checked against Poiseuille
    # upstream), so the axial wall shear of the fluid is its negative
    xs, xr = _sign_changes(cw[:, 0], -wss[:, 0], x_throat)
    tau_upstream = float(-wss[np.argmin(cw[:, 0]), 0]) * case.density
    # section averages: the column of cells whose centres are nearest each x
    x_cells = c[:, 0]
    sec = {}
    for name, xq in sections.items():
        xc = x_cells[np.argmin(np.abs(x_cells - xq))]
        col = np.isclose(x_cells, xc, rtol=0, atol=1e-12 + 1e-9 * abs(xc))
        sec[name] = float(np.sum(p[col] * vol[col]) / np.sum(vol[col]))
    names = list(sections)
    return FoamResult(
        n_cells=int(c.shape[0]),
        iterations=int(last.name),
        wall_time_s=wall,
        converged=converged,
        pressure_sections=sec,
        pressure_drop_pa=sec[names[0]] - sec[names[-1]],
        peak_velocity_m_s=float(np.max(u[:, 0])),
        separation_x_m=xs,
        reattachment_x_m=xr,
        wall_shear_inlet_pa=tau_upstream,
    )


def _sections_for(
    x0: float, x_l0: float, x_l1: float, x1: float, scale: int
) -> list[tuple[float, float, int, float]]:
    """Axial multi-grading: inlet run (refining toward the lesion), lesion (uniform),
    jet region of 12 lesion lengths (slowly coarsening), and the remainder."""
    lesion = x_l1 - x_l0
    x_jet = min(x1, x_l1 + 12 * lesion)
    out = [
        (x0, x_l0, 20 * scale, 0.25),
        (x_l0, x_l1, 60 * scale, 1.0),
        (x_l1, x_jet, 180 * scale, 4.0),
    ]
    if x1 > x_jet:
        out.append((x_jet, x1, 30 * scale, 3.0))
    return out


def varghese_case(
    scale: int = 1, reynolds: float = 500.0
) -> tuple[FoamCase, dict[str, float], float, float]:
    from research.axisym_validation_cases import varghese_flow, varghese_geometry

    d0, mu, rho = 0.004, 0.0035, 1060.0
    g = varghese_geometry(d0)
    q = varghese_flow(d0, reynolds, rho, mu)
    case = FoamCase(
        x_wall=g.x_m[::4] if g.x_m.size > 400 else g.x_m,
        r_wall=g.r_m[::4] if g.x_m.size > 400 else g.r_m,
        flow_m3_s=q,
        nu_m2_s=mu / rho,
        density=rho,
        sections=_sections_for(g.x_start_m, -d0, d0, g.x_end_m, scale),
        radial_cells=40 * scale,
        radial_grading=0.25,
    )
    # make sure the endpoints are kept after thinning
    case.x_wall = np.concatenate([[g.x_m[0]], case.x_wall[1:-1], [g.x_m[-1]]])
    case.r_wall = np.concatenate([[g.r_m[0]], case.r_wall[1:-1], [g.r_m[-1]]])
    return case, {"upstream": -2 * d0, "downstream": 10 * d0}, 0.0, d0


def stenosis_bench_case(
    scale: int = 1, flow_ml_s: float = 1.5
) -> tuple[FoamCase, dict[str, float], float, float]:
    """The coronary bench case of bench_axisym.py (70 % diameter, 10 mm, 3 mm vessel), Newtonian."""
    from research.axisym_validation_cases import stenosis_case

    c = stenosis_case(70.0, 10.0, 3.0)
    g = c.geometry
    mu, rho = 0.0035, 1060.0
    keep = np.unique(np.concatenate([[0], np.arange(1, g.x_m.size - 1, 4), [g.x_m.size - 1]]))
    x_l0, x_l1 = g.markers_m["lesion_start"], g.markers_m["lesion_end"]
    case = FoamCase(
        x_wall=g.x_m[keep],
        r_wall=g.r_m[keep],
        flow_m3_s=flow_ml_s * 1e-6,
        nu_m2_s=mu / rho,
        density=rho,
        sections=_sections_for(g.x_start_m, x_l0, x_l1, g.x_end_m, scale),
        radial_cells=40 * scale,
        radial_grading=0.25,
    )
    d = 2 * g.r_m[0]
    return (
        case,
        {"upstream": c.upstream_section_m, "downstream": c.downstream_section_m},
        g.markers_m["throat"],
        d,
    )


def fda_case(scale: int = 1) -> tuple[FoamCase, dict[str, float], float, float]:
    """FDA nozzle (sudden expansion, throat Re 500) as three blocks: inlet pipe + cone +
    throat (axis to wall), jet core (axis to r = 2 mm) and annulus (2 to 6 mm) after
    the step at z = 0. Sections at the 17 pressure taps of the PIV files."""
    from research import axisym_validation_cases as vc

    z_in, z_out = -0.12, 0.20
    rp, rt = vc.FDA_PIPE_DIAMETER_M / 2, vc.FDA_THROAT_DIAMETER_M / 2
    zc, zt = -vc.FDA_THROAT_LENGTH_M - vc.fda_cone_length_m(), -vc.FDA_THROAT_LENGTH_M
    nr_core, nr_ann = 30 * scale, 30 * scale
    na = [30 * scale, 40 * scale, 100 * scale]  # pipe, cone, throat
    nb = 260 * scale
    pts = []
    for x, r in (
        (z_in, 0.0),
        (0.0, 0.0),
        (0.0, rt),
        (z_in, rp),
        (z_out, 0.0),
        (z_out, rt),
        (z_out, rp),
        (0.0, rp),
    ):
        pts.append((x, r))
    verts = [_point(x, r, -1) for x, r in pts] + [_point(x, r, 1) for x, r in pts]
    f = len(pts)  # front offset
    la = 0.0 - z_in
    grad_a = (
        f"(({(zc - z_in) / la:.10g} {na[0] / sum(na):.10g} 0.3) "
        f"({(zt - zc) / la:.10g} {na[1] / sum(na):.10g} 1) "
        f"({(0.0 - zt) / la:.10g} {na[2] / sum(na):.10g} 1))"
    )
    grad_b = "((0.25 0.4 4) (0.75 0.6 6))"
    edge_back = f"{_point(zc, rp, -1)} {_point(zt, rt, -1)}"
    edge_front = f"{_point(zc, rp, 1)} {_point(zt, rt, 1)}"
    text = f"""FoamFile {{ version 2.0; format ascii; class dictionary; object blockMeshDict; }}
convertToMeters 1;
vertices ( {" ".join(verts)} );
blocks (
  hex (0 1 2 3 {f} {f + 1} {f + 2} {f + 3}) ({sum(na)} {nr_core} 1) simpleGrading ({grad_a} 0.3 1)
  hex (1 4 5 2 {f + 1} {f + 4} {f + 5} {f + 2}) ({nb} {nr_core} 1) simpleGrading ({grad_b} 0.3 1)
  hex (2 5 6 7 {f + 2} {f + 5} {f + 6} {f + 7}) ({nb} {nr_ann} 1) simpleGrading ({grad_b} 4 1)
);
edges ( polyLine 3 2 ( {edge_back} ) polyLine {f + 3} {f + 2} ( {edge_front} ) );
boundary (
  inlet {{ type patch; faces ((0 {f} {f + 3} 3)); }}
  outlet {{ type patch; faces ((4 5 {f + 5} {f + 4}) (5 6 {f + 6} {f + 5})); }}
  wall {{ type wall; faces ((3 {f + 3} {f + 2} 2) (7 6 {f + 6} {f + 7}) (2 {f + 2} {f + 7} 7)); }}
  axis {{ type empty; faces ((0 1 {f + 1} {f}) (1 4 {f + 4} {f + 1})); }}
  back {{ type wedge; faces ((0 3 2 1) (1 2 5 4) (2 7 6 5)); }}
  front {{ type wedge; faces (({f} {f + 1} {f + 2} {f + 3}) ({f + 1} {f + 4} {f + 5} {f + 2}) ({f + 2} {f + 5} {f + 6} {f + 7})); }}
);
mergePatchPairs ();
"""
    taps = [
        -0.09032,
        -0.07696,
        -0.06299,
        -0.05723,
        -0.05149,
        -0.04575,
        -0.04001,
        -0.03,
        -0.01999,
        -0.01001,
        -0.00203,
        0.0,
        0.00203,
        0.008,
        0.016,
        0.024,
        0.032,
    ]
    case = FoamCase(
        x_wall=np.array([z_in, zc, zt, 0.0, 0.0, z_out]),
        r_wall=np.array([rp, rp, rt, rt, rp, rp]),
        flow_m3_s=vc.fda_flow_for_throat_reynolds(500.0),
        nu_m2_s=vc.FDA_VISCOSITY_PA_S / vc.FDA_DENSITY_KG_M3,
        density=vc.FDA_DENSITY_KG_M3,
        sections=[],
        radial_cells=nr_core,
        radial_grading=0.3,
        block_mesh_text=text,
    )
    sections = {f"tap_{z * 1e3:+.2f}mm": z for z in taps}
    return case, sections, 0.0, vc.FDA_THROAT_DIAMETER_M


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("case", choices=["varghese", "stenosis", "fda"])
    ap.add_argument("--scale", type=int, default=1, help="mesh multiplier per direction")
    ap.add_argument(
        "--rheology",
        choices=["newtonian", "carreau_yasuda"],
        default="newtonian",
        help="carreau_yasuda: OpenFOAM BirdCarreau with solver.rheology's defaults (stenosis case)",
    )
    ap.add_argument("--iterations", type=int, default=6000)
    ap.add_argument("--keep", type=str, default=None, help="case directory to keep")
    ap.add_argument("--json", type=str, default=None)
    args = ap.parse_args()
    build = {"varghese": varghese_case, "stenosis": stenosis_bench_case, "fda": fda_case}[args.case]
    case, sections, x_throat, d0 = build(args.scale)
    if args.rheology == "carreau_yasuda":
        from solver.rheology import CarreauYasuda

        cy = CarreauYasuda()
        rho = case.density
        case.transport = "BirdCarreau"
        case.transport_coeffs = {
            "nu0": cy.viscosity_zero_pa_s / rho,
            "nuInf": cy.viscosity_inf_pa_s / rho,
            "k": cy.relaxation_time_s,
            "n": cy.flow_index,
            "a": cy.yasuda_exponent,
        }
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="coroflow_foam_"))
    if work.exists() and args.keep:
        shutil.rmtree(work)
    work.mkdir(parents=True, exist_ok=True)
    res = run_case(case, work, sections, x_throat, args.iterations)
    out = asdict(res)
    out["separation_x_over_d0"] = None if res.separation_x_m is None else res.separation_x_m / d0
    out["reattachment_x_over_d0"] = (
        None if res.reattachment_x_m is None else res.reattachment_x_m / d0
    )
    out["load"] = os.getloadavg()
    print(json.dumps(out, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
