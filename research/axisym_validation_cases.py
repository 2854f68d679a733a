"""Geometry builders and reference-data readers for the 2D validation cases.

- Varghese, Frankel & Fischer 2007 (J Fluid Mech 582:253-280) cosine stenosis:
  R(x) = R0 [1 - (f0/2)(1 + cos(2 pi x / L))] for |x| <= L/2, L = 2 D0, f0 = 0.5
  (50 % diameter, 75 % area reduction), x = 0 at the throat; Re on D0 and the
  mean inlet velocity.
- FDA benchmark nozzle (Hariharan et al. 2011, J Biomech Eng 133:041002; Stewart
  et al. 2012, Cardiovasc Eng Technol 3:139), sudden-expansion flow direction: a
  12 mm pipe, a conical contraction of 10 degree half-angle (length 22.685 mm) to a
  4 mm throat 40 mm long, and a sudden expansion back to 12 mm at z = 0.
  Interlaboratory PIV data (public domain, doi:10.17917/C78G69) are read by
  :func:`read_piv_file` from ``reference/fda-nozzle/`` (CRLF text, keyed blocks).

Lengths in m. The geometry sources are ``reference/LITERATURE.md``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from solver.axisym.geometry import AxisymGeometry
from solver.geometry import StenosisProfile

# --------------------------------------------------------------------------- Varghese


def varghese_geometry(
    diameter_m: float,
    upstream_diameters: float = 3.0,
    downstream_diameters: float = 25.0,
) -> AxisymGeometry:
    """Varghese et al. 2007 stenosis of vessel diameter D0, throat at x = 0.

    The straight inlet (``upstream_diameters`` D0 before the lesion start) and
    outlet (``downstream_diameters`` D0 after the throat) extensions carry the
    developed inlet profile and the free outflow.
    """
    d0 = float(diameter_m)
    length = 2.0 * d0
    upstream = upstream_diameters * d0
    profile = StenosisProfile(
        segment_length_m=length,
        r_prox_m=0.5 * d0,
        r_dist_m=0.5 * d0,
        diameter_reduction=0.5,
        lesion_length_m=length,
        lesion_center_m=0.5 * length,
        shape="cosine",
    )
    outlet = downstream_diameters * d0 - 0.5 * length
    geom = AxisymGeometry.from_stenosis(profile, upstream, outlet)
    # shift so that the throat is at x = 0 (the paper's origin)
    shift = -profile.lesion_center_m
    markers = {k: v + shift for k, v in geom.markers_m.items()}
    return AxisymGeometry(geom.x_m + shift, geom.r_m, markers, smooth=True)


def varghese_flow(diameter_m: float, reynolds: float, density: float, viscosity: float) -> float:
    """Flow rate for Re = rho U D0 / mu (U the mean inlet velocity), m^3/s."""
    u = reynolds * viscosity / (density * diameter_m)
    return u * math.pi * diameter_m**2 / 4.0


# --------------------------------------------------------------------------- FDA nozzle

FDA_PIPE_DIAMETER_M = 0.012
FDA_THROAT_DIAMETER_M = 0.004
FDA_THROAT_LENGTH_M = 0.040
FDA_CONE_HALF_ANGLE_DEG = 10.0
FDA_DENSITY_KG_M3 = 1056.0
FDA_VISCOSITY_PA_S = 0.0035


def fda_cone_length_m() -> float:
    """Axial length of the 10-degree conical contraction, m (22.685 mm)."""
    dr = 0.5 * (FDA_PIPE_DIAMETER_M - FDA_THROAT_DIAMETER_M)
    return dr / math.tan(math.radians(FDA_CONE_HALF_ANGLE_DEG))


def fda_nozzle_geometry(z_inlet_m: float = -0.12, z_outlet_m: float = 0.20) -> AxisymGeometry:
    """FDA nozzle, sudden-expansion orientation, z = 0 at the expansion (flow +z)."""
    r_pipe, r_throat = 0.5 * FDA_PIPE_DIAMETER_M, 0.5 * FDA_THROAT_DIAMETER_M
    z_throat_start = -FDA_THROAT_LENGTH_M
    z_cone_start = z_throat_start - fda_cone_length_m()
    if not z_inlet_m < z_cone_start or z_outlet_m <= 0.0:
        raise ValueError(
            "z_inlet_m must lie upstream of the cone and z_outlet_m downstream of z = 0"
        )
    x = [z_inlet_m, z_cone_start, z_throat_start, 0.0, 0.0, z_outlet_m]
    r = [r_pipe, r_pipe, r_throat, r_throat, r_pipe, r_pipe]
    markers = {"cone_start": z_cone_start, "throat_start": z_throat_start, "expansion": 0.0}
    return AxisymGeometry.from_polyline(x, r, markers)


def fda_flow_for_throat_reynolds(
    reynolds: float, density: float = FDA_DENSITY_KG_M3, viscosity: float = FDA_VISCOSITY_PA_S
) -> float:
    """Q for throat Re = rho U_t d / mu, m^3/s (Re 500 -> 5.21e-6 m^3/s)."""
    u = reynolds * viscosity / (density * FDA_THROAT_DIAMETER_M)
    return u * math.pi * FDA_THROAT_DIAMETER_M**2 / 4.0


# --------------------------------------------------------------------------- PIV files


@dataclass(frozen=True)
class PIVBlock:
    """One data block: ``name`` (e.g. ``plot-z-distribution-axial-velocity``), its
    arguments (e.g. the z of a radial profile), whether the data provider marked it
    ``deleted-`` (excluded from the benchmark), and an (n, 2) array."""

    name: str
    args: tuple[float, ...]
    deleted: bool
    data: NDArray[np.float64]


@dataclass(frozen=True)
class PIVDataset:
    """One laboratory's PIV file: header fields and data blocks (SI)."""

    code: str
    header: dict[str, str]
    blocks: list[PIVBlock] = field(default_factory=list)

    @property
    def flow_m3_s(self) -> float:
        return float(self.header["fluid-volumetric-flow-rate"])

    @property
    def density(self) -> float:
        return float(self.header["fluid-density"])

    @property
    def viscosity(self) -> float:
        return float(self.header["fluid-viscosity"])

    def block(self, name: str, *args: float, include_deleted: bool = False) -> PIVBlock | None:
        """The first block called ``name`` (with matching args, if given)."""
        for b in self.blocks:
            if b.name != name or (b.deleted and not include_deleted):
                continue
            if args and (len(b.args) < len(args) or not np.allclose(b.args[: len(args)], args)):
                continue
            return b
        return None

    def centreline_velocity(self) -> NDArray[np.float64] | None:
        """(n, 2) z [m], axial centreline velocity [m/s]."""
        b = self.block("plot-z-distribution-axial-velocity")
        return None if b is None else b.data

    def wall_pressure(self) -> NDArray[np.float64] | None:
        """(n, 2) z [m], wall pressure [Pa] relative to the lab's reference tap."""
        b = self.block("plot-wall-distribution-pressure")
        return None if b is None else b.data


_NUM = re.compile(r"^[\s]*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


def _is_number_row(line: str) -> bool:
    return bool(_NUM.match(line))


def read_piv_file(path: str | Path) -> PIVDataset:
    """Parse one FDA PIV text file (CRLF or LF; tabs or spaces)."""
    text = Path(path).read_text(encoding="latin-1")
    lines = [ln.rstrip() for ln in text.replace("\r\n", "\n").replace("\r", "\n").split("\n")]
    header: dict[str, str] = {}
    blocks: list[PIVBlock] = []
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        key, _, rest = line.partition(" ")
        deleted = key.startswith("deleted-")
        name = key[len("deleted-") :] if deleted else key
        if name.startswith("plot-"):
            args = tuple(float(a) for a in rest.split() if _is_number_row(a))
            # the next non-empty line is the row count
            while i < len(lines) and not lines[i].strip():
                i += 1
            if i >= len(lines):
                break
            try:
                n = int(lines[i].strip())
            except ValueError as exc:
                raise ValueError(f"{path}: block {key} lacks a row count (line {i + 1})") from exc
            i += 1
            rows: list[list[float]] = []
            while i < len(lines) and len(rows) < n:
                row = lines[i].strip()
                i += 1
                if not row:
                    continue
                if not _is_number_row(row):
                    i -= 1
                    break
                rows.append([float(v) for v in row.split()[:2]])
            blocks.append(PIVBlock(name, args, deleted, np.array(rows, dtype=float).reshape(-1, 2)))
        else:
            header.setdefault(key, rest.strip().strip('"').strip())
    code = header.get("dataset-code", Path(path).stem)
    return PIVDataset(code=code, header=header, blocks=blocks)


def read_piv_directory(directory: str | Path) -> list[PIVDataset]:
    """All ``PIV_*.txt`` files of a directory, sorted by lab code."""
    files = sorted(Path(directory).glob("PIV_*.txt"))
    if not files:
        raise FileNotFoundError(f"no PIV_*.txt files in {directory}")
    return sorted((read_piv_file(f) for f in files), key=lambda d: d.code)


def lab_spread(
    datasets: list[PIVDataset], kind: str, min_labs: int = 3
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Per-z minimum and maximum over labs of ``kind`` ("centreline" or "wall_pressure").

    Returns (z, min, max, n_labs) at the z values reported by at least ``min_labs``
    labs (matched to 0.1 mm).
    """
    series = []
    for d in datasets:
        arr = d.centreline_velocity() if kind == "centreline" else d.wall_pressure()
        if arr is not None and arr.size:
            series.append(arr)
    keys: dict[float, list[float]] = {}
    for arr in series:
        for z, v in arr:
            keys.setdefault(round(float(z), 4), []).append(float(v))
    zs = sorted(k for k, v in keys.items() if len(v) >= min_labs)
    lo = np.array([min(keys[z]) for z in zs])
    hi = np.array([max(keys[z]) for z in zs])
    n = np.array([len(keys[z]) for z in zs], dtype=np.int64)
    return np.array(zs), lo, hi, n


# --------------------------------------------------------------------------- coronary bench case


@dataclass(frozen=True)
class StenosisCase:
    """A straight coronary segment with one cosine lesion, for grid studies and benches.

    Attributes:
        geometry: the lumen, x = 0 at the lesion start.
        upstream_section_m, downstream_section_m: where the pressure drop is read
            (2 D upstream of the lesion, 10 D downstream of it: past most of the
            pressure recovery of the jet).
        description: one line for tables and figures.
    """

    geometry: AxisymGeometry
    upstream_section_m: float
    downstream_section_m: float
    description: str


def stenosis_case(
    severity_percent: float = 70.0,
    lesion_length_mm: float = 10.0,
    diameter_mm: float = 3.0,
    inlet_diameters: float = 5.0,
    outlet_diameters: float = 15.0,
) -> StenosisCase:
    """Cosine lesion of ``severity_percent`` diameter reduction in a straight vessel."""
    d = diameter_mm * 1e-3
    length = lesion_length_mm * 1e-3
    profile = StenosisProfile(
        segment_length_m=length,
        r_prox_m=0.5 * d,
        r_dist_m=0.5 * d,
        diameter_reduction=severity_percent / 100.0,
        lesion_length_m=length,
        lesion_center_m=0.5 * length,
    )
    geom = AxisymGeometry.from_stenosis(profile, inlet_diameters * d, outlet_diameters * d)
    desc = (
        f"{severity_percent:g} % diameter stenosis, {lesion_length_mm:g} mm lesion, "
        f"D = {diameter_mm:g} mm"
    )
    return StenosisCase(geom, -2.0 * d, length + 10.0 * d, desc)
