"""Regenerate ``solver/data/default_network.yaml`` from its sources and derivation rules.

    python -m solver.data.make_default_network            # rewrite the YAML
    python -m solver.data.make_default_network --check    # exit 1 if the YAML is stale

Every number of the default network comes from here: the systemic tree from the
55-artery table (``sherwin55_arterial_network.csv``), its connectivity, the coronary
geometry table below (each value with its source), and the derived outlet
parameters (systemic three-element Windkessels; coronary outlets by
:mod:`solver.oned.coronary_params`). The derivations are documented in
``docs/default-network.md``.
"""

from __future__ import annotations

import argparse
import csv
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from solver.oned.coronary_params import (
    CORONARY_FRACTION_OF_CARDIAC_OUTPUT,
    CoronaryTerminal,
    coronary_outlets,
    flow_split,
)
from solver.oned.network import (
    POISSON_RATIO,
    Blood,
    CoronaryOutlet,
    Network,
    Outlet,
    Segment,
    SigmoidPressureInlet,
    WindkesselOutlet,
)
from solver.oned.network_file import DEFAULT_NETWORK_PATH, dump_network
from solver.oned.openbf import characteristic_impedance, openbf_wall_thickness
from solver.units import ML_TO_M3, MMHG_TO_PA

HERE = Path(__file__).resolve().parent
SYSTEMIC_CSV = HERE / "sherwin55_arterial_network.csv"

# ---------------------------------------------------------------- sources (cited in the YAML)
SHERWIN = "Sherwin, Franke, Peiro, Parker 2003, J Eng Math 47:217 (55-artery network)"
NEKTAR = (
    "Nektar++ PulseWaveSolver test Tests/55_Artery_Network.xml (connectivity of the 55-artery tree)"
)
DODGE = "Dodge et al. 1992, Circulation 86:232 (abstract: LM 4.5, proximal LAD 3.7, distal LAD 1.9, proximal LCx 3.4, proximal RCA 3.9 mm, right-dominant)"
VIEWEG = (
    "Vieweg, Alpert, Hagan 1976, Cathet Cardiovasc Diagn 2:269 (mid RCA 3.4 mm, right-dominant)"
)
JAVIER = "Javier et al. 2002, Can J Cardiol 18:973 (normal tapering of the proximal LAD, T1 = 18 %: flow leaving through branches)"
MURRAY = "Murray 1926 (cube law at a bifurcation: D_parent^3 = D_1^3 + D_2^3)"
OLUFSEN = "svOneDSolver example material MAT1 (OLUFSEN: Eh/r0 = k1 exp(k2 r0) + k3, k1 1.48e7 g/(s^2 cm), k2 -22.5267 1/cm, k3 8.65e5 g/(s^2 cm))"
AVOLIO = "wall thickness h = r (0.2802 exp(-505.3 r) + 0.1324 exp(-11.14 r)), r in m (openBF default, after Avolio 1980)"
KIM = "Kim et al. 2010, Ann Biomed Eng 38:3195 (coronary outlet model); SimVascular parameter recipe (LITERATURE.md)"
ZANDVOORT = "within one SD of the IVUS mean left-main length 7.4 +/- 4.2 mm (van Zandvoort et al. 2018, Catheter Cardiovasc Interv, doi:10.1002/ccd.27826)"
GUYTON = "Guyton & Hall, Textbook of Medical Physiology: resting cardiac output ~5.6 L/min (young adult men)"

# ---------------------------------------------------------------- haemodynamic targets
SYSTOLIC_PA = 120.0 * MMHG_TO_PA
DIASTOLIC_PA = 80.0 * MMHG_TO_PA
HEART_RATE_BPM = 70.0
MEAN_PRESSURE_PA = DIASTOLIC_PA + (SYSTOLIC_PA - DIASTOLIC_PA) / 3.0
"""Mean aortic pressure estimate DBP + PP/3 (93.3 mmHg for 120/80)."""
CARDIAC_OUTPUT_M3_S = 5.6e-3 / 60.0
TOTAL_ARTERIAL_COMPLIANCE_M3_PA = 1.5 * ML_TO_M3 / MMHG_TO_PA
"""Assumed total arterial compliance 1.5 ml/mmHg (reported 1-2 ml/mmHg in adults);
the peripheral part is this minus the compliance of the 1D segments."""
VENOUS_PRESSURE_PA = 0.0
R1_MAX_FRACTION = 0.5
"""R1 (matched characteristic impedance) is capped at this fraction of the outlet's total
resistance: the strongly tapered ends of the carotids and posterior tibials (Sherwin's
table) have rho c0 / A0 above the whole bed's resistance."""
BLOOD = Blood(density_kg_m3=1060.0, viscosity_pa_s=0.0035, profile_gamma=2.0)
"""rho and mu as LITERATURE.md / the method paper; gamma = 2 (Poiseuille friction, as the
method paper): in the coronaries (Womersley number ~2) the mean-flow friction is
Poiseuille's, and gamma = 9 would triple the viscous loss along healthy vessels."""

# ---------------------------------------------------------------- systemic connectivity
CHILDREN: dict[int, tuple[int, int]] = {
    1: (2, 3),
    2: (14, 15),
    3: (4, 5),
    4: (6, 7),
    5: (12, 13),
    7: (8, 9),
    9: (10, 11),
    14: (18, 19),
    15: (16, 17),
    18: (26, 27),
    19: (20, 21),
    21: (22, 23),
    23: (24, 25),
    27: (28, 29),
    28: (34, 35),
    29: (30, 31),
    30: (32, 33),
    35: (36, 37),
    37: (38, 39),
    39: (40, 41),
    41: (42, 43),
    42: (50, 51),
    43: (44, 45),
    44: (46, 47),
    46: (48, 49),
    50: (52, 53),
    52: (54, 55),
}
"""Parent -> daughters of the 55-artery tree, numbered as the CSV (Sherwin et al. 2003).
Topology read from the Nektar++ file's elements; there the daughters of 28 (34/35)
and of 41 (42/43) are numbered the other way round, which contradicts the segment
names (superior mesenteric is a branch, abdominal aorta II continues the aorta;
the right common iliac feeds the right external/internal iliac 50/51). We follow
the names."""

ROOT = "aortic_root"

# ---------------------------------------------------------------- coronary geometry table
# (name, parent or ROOT, side, length mm, D_prox mm, D_dist mm, source of each)
# Lengths: lesion-eligible segments are 40-45 mm so that the method paper's 30 mm
# lesion fits with margin (the proximal LAD is longer than its usual anatomic
# definition, ~20-30 mm; documented in docs/default-network.md).


@dataclass(frozen=True)
class CoronaryRow:
    name: str
    parent: str
    side: str
    length_mm: float
    d_prox_mm: float
    d_dist_mm: float
    source: str


def _murray(d_parent: float, d_other: float) -> float:
    return (d_parent**3 - d_other**3) ** (1.0 / 3.0)


# Calibre. In 1D the flow is constant along a segment (side branches are not modelled
# inside it), so each segment is kept nearly untapered and the calibre steps at the
# junctions, by Murray's law, where the flow of a branch leaves. (The measured taper of
# the proximal LAD, ~18 % (Javier et al. 2002), is that flow leaving through septal and
# diagonal branches.) Dodge's measured points anchor the tree.
LAD_PROX_END = 3.5
DIAG_PROX = 2.3
LAD_MID_START = _murray(LAD_PROX_END, DIAG_PROX)
LAD_MID_END = 2.9
LAD_DISTAL_START = 2.4
SEPTAL = _murray(LAD_MID_END, LAD_DISTAL_START)
LCX_END = 3.2
OM_PROX = 2.3
LCX_DISTAL_START = _murray(LCX_END, OM_PROX)

ASSUMED = "assumed typical value (not from a verified primary source)"
TAPER = "mild taper within the segment, assumed (calibre steps at junctions, Murray)"
CORONARY_ROWS: tuple[CoronaryRow, ...] = (
    CoronaryRow("left_main", ROOT, "left", 10.0, 4.5, 4.5,
                f"D: {DODGE}; untapered; L 10 mm: {ZANDVOORT}, rounded up so that the method paper's 10 mm lesion fits"),
    CoronaryRow("lad_proximal", "left_main", "left", 45.0, 3.7, LAD_PROX_END,
                f"D_prox: {DODGE}; D_dist 3.5 mm: {TAPER}; L 45 mm chosen to hold a 30 mm lesion"),
    CoronaryRow("diagonal", "lad_proximal", "left", 40.0, DIAG_PROX, 2.0,
                f"D 2.3 -> 2.0 mm and L 40 mm: {ASSUMED}"),
    CoronaryRow("lad_mid", "lad_proximal", "left", 40.0, LAD_MID_START, LAD_MID_END,
                f"D_prox from the proximal LAD end and the diagonal by {MURRAY}; D_dist 2.9 mm: {TAPER}; L 40 mm: {ASSUMED}"),
    CoronaryRow("lad_septal", "lad_mid", "left", 20.0, SEPTAL, SEPTAL,
                f"lumped septal perforators (not a lesion site): equivalent diameter by {MURRAY} at the mid/distal LAD junction; L 20 mm: {ASSUMED}"),
    CoronaryRow("lad_distal", "lad_mid", "left", 40.0, LAD_DISTAL_START, 1.9,
                f"D_dist: {DODGE}; D_prox 2.4 mm: {ASSUMED}; L 40 mm: {ASSUMED}"),
    CoronaryRow("lcx", "left_main", "left", 40.0, 3.4, LCX_END,
                f"D_prox: {DODGE}; D_dist 3.2 mm: {TAPER}; L 40 mm: {ASSUMED}"),
    CoronaryRow("obtuse_marginal", "lcx", "left", 40.0, OM_PROX, 2.0,
                f"D 2.3 -> 2.0 mm and L 40 mm: {ASSUMED}"),
    CoronaryRow("lcx_distal", "lcx", "left", 40.0, LCX_DISTAL_START, 2.2,
                f"D_prox from the LCx end and the obtuse marginal by {MURRAY}; D_dist 2.2 mm and L 40 mm: {ASSUMED}"),
    CoronaryRow("rca_proximal", ROOT, "right", 40.0, 3.9, 3.7,
                f"D_prox: {DODGE}; D_dist 3.7 mm: {TAPER}; L 40 mm: {ASSUMED}"),
    CoronaryRow("rca_mid", "rca_proximal", "right", 40.0, 3.4, 3.2,
                f"D_prox: {VIEWEG} (the step from 3.7 mm stands for the right-ventricular and acute marginal branches, not modelled); D_dist 3.2 mm: {TAPER}; L 40 mm: {ASSUMED}"),
    CoronaryRow("rca_distal", "rca_mid", "right", 40.0, 3.2, 2.6,
                f"D 3.2 -> 2.6 mm (towards the crux and posterior descending artery) and L 40 mm: {ASSUMED}"),
)  # fmt: skip

# Olufsen wall law of the svOneDSolver coronary example, in SI (1 g/(s^2 cm) = 0.1 Pa).
OLUFSEN_K1_PA = 1.48e7 * 0.1
OLUFSEN_K2_1_M = -22.5267 * 100.0
OLUFSEN_K3_PA = 8.65e5 * 0.1


def coronary_wall(r_mean_m: float) -> tuple[float, float]:
    """(Young's modulus Pa, wall thickness m) of a coronary segment of mean radius r."""
    eh_over_r = OLUFSEN_K1_PA * math.exp(OLUFSEN_K2_1_M * r_mean_m) + OLUFSEN_K3_PA
    h = openbf_wall_thickness(r_mean_m)
    return eh_over_r * r_mean_m / h, h


# ---------------------------------------------------------------- building blocks


def _cm(text: str) -> float:
    """cm (as tabulated) -> m, without binary noise in the file."""
    return round(float(text) * 1e-2, 12)


def _snake(name: str) -> str:
    s = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
    return {"vertebral": "l_vertebral"}.get(s, s)


def segment_compliance(seg: Segment) -> float:
    """Area compliance integrated along a segment, dV/dp (m^3/Pa), of the linear-taper tube law."""
    assert seg.young_modulus_pa is not None and seg.wall_thickness_m is not None
    n = 64
    total = 0.0
    for k in range(n):
        r = seg.r_prox_m + (seg.r_dist_m - seg.r_prox_m) * (k + 0.5) / n
        total += 2 * (1 - POISSON_RATIO**2) * math.pi * r**3
    return total / n * seg.length_m / (seg.young_modulus_pa * seg.wall_thickness_m)


def systemic_segments() -> tuple[list[Segment], list[str]]:
    """The 55 systemic segments (SI) and the names of the terminal ones."""
    with SYSTEMIC_CSV.open(encoding="utf-8") as fh:
        rows = {int(r["id"]): r for r in csv.DictReader(fh)}
    parent = {c: p for p, cs in CHILDREN.items() for c in cs}
    names = {i: _snake(r["name"]) for i, r in rows.items()}
    segments: list[Segment] = []
    for i, r in sorted(rows.items()):
        segments.append(
            Segment(
                name=names[i],
                proximal_node=ROOT if i == 1 else f"n_{names[parent[i]]}",
                distal_node=f"n_{names[i]}",
                length_m=_cm(r["length_cm"]),
                r_prox_m=_cm(r["radius_proximal_cm"]),
                r_dist_m=_cm(r["radius_distal_cm"]),
                young_modulus_pa=round(float(r["young_modulus_MPa"]) * 1e6, 3),
                wall_thickness_m=_cm(r["wall_thickness_cm"]),
                tags=("systemic",),
                source=f"{SHERWIN}, segment {i} '{r['name']}' (length, radii, wall, E); "
                f"connectivity: {NEKTAR}",
            )
        )
    terminals = [names[i] for i in sorted(rows) if i not in CHILDREN]
    return segments, terminals


def coronary_segments() -> list[Segment]:
    segs = []
    for row in CORONARY_ROWS:
        r_p, r_d = row.d_prox_mm * 0.5e-3, row.d_dist_mm * 0.5e-3
        e, h = coronary_wall(0.5 * (r_p + r_d))
        segs.append(
            Segment(
                name=row.name,
                proximal_node=ROOT if row.parent == ROOT else f"n_{row.parent}",
                distal_node=f"n_{row.name}",
                length_m=row.length_mm * 1e-3,
                r_prox_m=r_p,
                r_dist_m=r_d,
                young_modulus_pa=e,
                wall_thickness_m=h,
                tags=("coronary", row.side),
                source=f"{row.source}. Wall: E h / r from {OLUFSEN}; h by {AVOLIO}; "
                "both at the mean radius",
            )
        )
    return segs


def build_default_network() -> tuple[Network, dict[str, str]]:
    """The default network and the source text of each outlet."""
    systemic, sys_terminals = systemic_segments()
    coronary = coronary_segments()
    segments = systemic + coronary
    by_name = {s.name: s for s in segments}
    starts = {s.proximal_node for s in segments}
    cor_terminals = [s.name for s in coronary if s.distal_node not in starts]

    q_coronary = CORONARY_FRACTION_OF_CARDIAC_OUTPUT * CARDIAC_OUTPUT_M3_S
    q_systemic = CARDIAC_OUTPUT_M3_S - q_coronary
    outlets: dict[str, Outlet] = {}
    sources: dict[str, str] = {}

    terms = [
        CoronaryTerminal(n, by_name[n].r_dist_m, "right" if "right" in by_name[n].tags else "left")
        for n in cor_terminals
    ]
    split = flow_split(terms)
    outlets.update(
        coronary_outlets(
            terms,
            mean_pressure_pa=MEAN_PRESSURE_PA,
            total_flow_m3_s=q_coronary,
            venous_pressure_pa=VENOUS_PRESSURE_PA,
        )
    )
    for n in cor_terminals:
        sources[n] = (
            f"derived ({KIM}): coronary flow 4 % of CO {CARDIAC_OUTPUT_M3_S * 6e4:.1f} L/min; "
            f"this outlet's share {100 * split[n]:.1f} % by Murray exponent 2.6 on its outlet "
            f"radius; R = (MAP {MEAN_PRESSURE_PA / MMHG_TO_PA:.1f} mmHg - Pv) / Q split "
            "0.32:0.52:0.16; C = tau / R (tau 2.507 s of the svOneDSolver example) split "
            "0.11:0.89; see solver/oned/coronary_params.py"
        )

    area = {n: math.pi * by_name[n].r_prox_m ** 2 for n in sys_terminals}
    area_total = sum(area.values())
    c_1d = sum(segment_compliance(s) for s in segments)
    c_peripheral = TOTAL_ARTERIAL_COMPLIANCE_M3_PA - c_1d
    if c_peripheral <= 0.1 * TOTAL_ARTERIAL_COMPLIANCE_M3_PA:
        raise RuntimeError("1D compliance leaves too little peripheral compliance")
    for n in sys_terminals:
        seg = by_name[n]
        share = area[n] / area_total
        q = q_systemic * share
        r_total = (MEAN_PRESSURE_PA - VENOUS_PRESSURE_PA) / q
        assert seg.young_modulus_pa is not None and seg.wall_thickness_m is not None
        z0 = characteristic_impedance(
            seg.r_dist_m, seg.young_modulus_pa, seg.wall_thickness_m, BLOOD.density_kg_m3
        )
        r1 = min(z0, R1_MAX_FRACTION * r_total)
        outlets[n] = WindkesselOutlet(
            r1_pa_s_m3=r1,
            compliance_m3_pa=c_peripheral * share,
            r2_pa_s_m3=r_total - r1,
            venous_pressure_pa=VENOUS_PRESSURE_PA,
        )
        sources[n] = (
            f"derived: systemic flow (96 % of CO {CARDIAC_OUTPUT_M3_S * 6e4:.1f} L/min, {GUYTON}) "
            f"split by proximal lumen area of the terminal segments (area law): share "
            f"{100 * share:.2f} %; R1 + R2 = MAP {MEAN_PRESSURE_PA / MMHG_TO_PA:.1f} mmHg / Q; "
            "R1 = rho c0 / A0 at the segment's distal end (matched characteristic impedance)"
            + (
                ""
                if r1 == z0
                else f", capped at {R1_MAX_FRACTION:g} (R1 + R2) as rho c0 / A0 exceeds it"
            )
            + "; "
            f"C = share x (total arterial compliance 1.5 ml/mmHg, assumed, - 1D compliance "
            f"{c_1d / (ML_TO_M3 / MMHG_TO_PA):.3f} ml/mmHg)"
        )

    net = Network(
        name="coroflow_default",
        segments=tuple(segments),
        inlet_node=ROOT,
        inlet=SigmoidPressureInlet(
            systolic_pa=SYSTOLIC_PA, diastolic_pa=DIASTOLIC_PA, heart_rate_bpm=HEART_RATE_BPM
        ),
        outlets=outlets,
        blood=BLOOD,
        sources=(
            SHERWIN,
            NEKTAR,
            DODGE,
            VIEWEG,
            JAVIER,
            ZANDVOORT,
            MURRAY,
            OLUFSEN,
            AVOLIO,
            KIM,
            GUYTON,
        ),
    )
    return net, sources


HEADER = """coroflow default arterial network: 55 systemic segments (Sherwin et al. 2003)
plus the main coronary segments, fed at the aortic root by a sigmoid pressure waveform
(120/80 mmHg, 70 bpm; the pipeline overrides these with the patient's values).
GENERATED by `python -m solver.data.make_default_network` -- do not edit by hand;
derivations in docs/default-network.md. SI units throughout."""


def render(path: Path) -> None:
    net, sources = build_default_network()
    dump_network(
        net,
        path,
        description="55-artery systemic tree + coronary tree (left main, LAD, diagonal, LCx, "
        "obtuse marginal, RCA); every segment and outlet carries its source.",
        outlet_sources=sources,
        header=HEADER,
    )


def markdown_table() -> str:
    """The segment table of docs/default-network.md (geometry, wall, outlet)."""
    net, _ = build_default_network()
    parent = {s.distal_node: s.name for s in net.segments}
    lines = [
        "| segment | from | L mm | D prox mm | D dist mm | E kPa | h mm | outlet | R total "
        "mmHg s/ml | C ml/mmHg |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    to_r = MMHG_TO_PA / ML_TO_M3
    to_c = ML_TO_M3 / MMHG_TO_PA
    for seg in net.segments:
        out = net.outlets.get(seg.name)
        r: float | None
        c: float | None
        if isinstance(out, WindkesselOutlet):
            kind = "WK3"
            r, c = out.r1_pa_s_m3 + out.r2_pa_s_m3, out.compliance_m3_pa
        elif isinstance(out, CoronaryOutlet):
            kind = f"coronary (Pim x{out.pim_scale:g})"
            r = out.ra_pa_s_m3 + out.ram_pa_s_m3 + out.rv_pa_s_m3
            c = out.ca_m3_pa + out.cim_m3_pa
        elif out is not None:
            raise TypeError(f"outlet {seg.name!r}: no table row for {type(out).__name__}")
        else:
            kind, r, c = "", None, None
        assert seg.young_modulus_pa is not None and seg.wall_thickness_m is not None
        lines.append(
            f"| {seg.name} | {parent.get(seg.proximal_node, 'root')} | {seg.length_m * 1e3:.1f} | "
            f"{seg.r_prox_m * 2e3:.2f} | {seg.r_dist_m * 2e3:.2f} | "
            f"{seg.young_modulus_pa / 1e3:.0f} | {seg.wall_thickness_m * 1e3:.3f} | {kind} | "
            + (f"{r / to_r:.3f} | {c / to_c:.4f} |" if r is not None and c is not None else " | |")
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, default=DEFAULT_NETWORK_PATH)
    parser.add_argument("--check", action="store_true", help="exit 1 if the file is stale")
    parser.add_argument("--table", action="store_true", help="print the markdown segment table")
    args = parser.parse_args(argv)
    if args.table:
        print(markdown_table())
        return 0
    if args.check:
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            fresh = Path(tmp) / "fresh.yaml"
            render(fresh)
            same = args.output.is_file() and fresh.read_text() == args.output.read_text()
        print(f"{args.output}: {'up to date' if same else 'STALE: regenerate it'}")
        return 0 if same else 1
    render(args.output)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
