"""CLI commands of the 2D axisymmetric solver (``coroflow axisym ...``).

``coroflow axisym steady``    steady solve for one flow rate; prints JSON.
``coroflow axisym transient`` one or more cardiac cycles; prints JSON.

The lumen is a stenosis profile (``--diameter-mm``, ``--severity``, ...) or a CSV
wall profile (``--profile-csv``: columns x, r in m, or x_mm, r_mm).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

import click

from cli.axisym_grid import grid_study_command
from solver.units import M_TO_MM, ML_TO_M3, MM_TO_M, MMHG_TO_PA
from solver.vocabulary import RHEOLOGY_NAMES

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

    from solver.axisym import AxisymGeometry, AxisymSettings

F = TypeVar("F", bound=Callable[..., Any])


def _geometry(opts: dict[str, Any]) -> AxisymGeometry:
    from solver.axisym.geometry import AxisymGeometry
    from solver.geometry import StenosisProfile

    if opts["profile_csv"]:
        return AxisymGeometry.from_csv(opts["profile_csv"])
    sev = opts["severity"]
    if sev > 1.0:
        sev /= 100.0
    if not 0.0 <= sev < 1.0:
        raise click.BadParameter(
            "must be in [0, 1) (or a percentage below 100)", param_hint="--severity"
        )
    f0 = sev if opts["severity_basis"] == "diameter" else 1.0 - math.sqrt(1.0 - sev)
    r0 = 0.5 * opts["diameter_mm"] * MM_TO_M
    lesion = opts["lesion_length_mm"] * MM_TO_M
    seg = max(opts["segment_length_mm"] * MM_TO_M if opts["segment_length_mm"] else lesion, lesion)
    prof = StenosisProfile(
        segment_length_m=seg,
        r_prox_m=r0,
        r_dist_m=r0 * opts["taper_ratio"],
        diameter_reduction=f0,
        lesion_length_m=lesion,
        lesion_center_m=0.5 * seg,
        shape=opts["shape"],
    )
    d = 2 * r0
    inlet = opts["inlet_length_mm"] * MM_TO_M if opts["inlet_length_mm"] is not None else 5 * d
    outlet = opts["outlet_length_mm"] * MM_TO_M if opts["outlet_length_mm"] is not None else 15 * d
    return AxisymGeometry.from_stenosis(prof, inlet, outlet)


def _geometry_options(f: F) -> F:
    opts = [
        click.option(
            "--profile-csv",
            type=click.Path(exists=True, dir_okay=False),
            default=None,
            help="Wall profile CSV (x, r in m; or x_mm, r_mm). Overrides the stenosis options.",
        ),
        click.option(
            "--diameter-mm",
            type=click.FloatRange(min=0.5, max=40.0),
            default=3.0,
            show_default=True,
            help="Reference (proximal) lumen diameter.",
        ),
        click.option(
            "--severity",
            type=float,
            default=0.7,
            show_default=True,
            help="Stenosis severity, fraction or percent.",
        ),
        click.option(
            "--severity-basis",
            type=click.Choice(["diameter", "area"]),
            default="diameter",
            show_default=True,
        ),
        click.option(
            "--lesion-length-mm",
            type=click.FloatRange(min=0.5, max=100.0),
            default=10.0,
            show_default=True,
        ),
        click.option(
            "--segment-length-mm",
            type=click.FloatRange(min=0.5, max=200.0),
            default=None,
            help="Segment holding the lesion (default: the lesion length).",
        ),
        click.option(
            "--taper-ratio",
            type=click.FloatRange(min=0.3, max=1.5),
            default=1.0,
            show_default=True,
            help="Distal / proximal reference radius.",
        ),
        click.option(
            "--shape",
            type=click.Choice(["cosine", "gaussian"]),
            default="cosine",
            show_default=True,
        ),
        click.option(
            "--inlet-length-mm",
            type=click.FloatRange(min=0.0),
            default=None,
            help="Straight inlet extension (default 5 diameters).",
        ),
        click.option(
            "--outlet-length-mm",
            type=click.FloatRange(min=0.0),
            default=None,
            help="Straight outlet extension (default 15 diameters).",
        ),
        click.option(
            "--rheology",
            type=click.Choice(RHEOLOGY_NAMES),
            default="newtonian",
            show_default=True,
        ),
        click.option(
            "--mesh-level",
            type=click.IntRange(0, 4),
            default=None,
            help="Mesh level 0 (coarse) .. 4 (default: the validated default).",
        ),
        click.option(
            "--json-out",
            type=click.Path(dir_okay=False, writable=True),
            default=None,
            help="Also write the JSON summary to this file.",
        ),
    ]
    for o in reversed(opts):
        f = o(f)
    return f


def _emit(summary: dict[str, Any], json_out: str | None) -> None:
    text = json.dumps(summary, indent=2, default=float)
    click.echo(text)
    if json_out:
        with open(json_out, "w") as fh:
            fh.write(text + "\n")


def _settings(mesh_level: int | None, **kw: Any) -> AxisymSettings:
    from solver.axisym.settings import DEFAULT_MESH_LEVEL, AxisymSettings

    return AxisymSettings(mesh_level=DEFAULT_MESH_LEVEL if mesh_level is None else mesh_level, **kw)


@click.group()
def axisym_cli() -> None:
    """2D axisymmetric lesion model: steady and transient solves, grid studies."""


@axisym_cli.command("steady")
@_geometry_options
@click.option(
    "--flow-ml-s",
    type=click.FloatRange(min=0.0, max=100.0),
    default=1.5,
    show_default=True,
    help="Inlet flow rate, ml/s.",
)
@click.option("--outlet-pressure-mmhg", type=float, default=0.0, show_default=True)
def steady_cmd(flow_ml_s: float, outlet_pressure_mmhg: float, **opts: Any) -> None:
    """Steady solve for one flow rate; prints a JSON summary."""
    from solver.axisym import SolverDivergedError, solve_steady
    from solver.rheology import default_model

    try:
        geom = _geometry(opts)
        settings = _settings(
            opts["mesh_level"], outlet_pressure_pa=outlet_pressure_mmhg * MMHG_TO_PA
        )
        res = solve_steady(geom, flow_ml_s * ML_TO_M3, default_model(opts["rheology"]), settings)
    except SolverDivergedError as exc:
        raise click.ClickException(f"solver diverged: {exc.reason}") from exc
    except ValueError as exc:
        raise click.ClickException(str(exc)) from exc
    s = res.to_summary()
    rl = s["reattachment_length_m"]
    s["reattachment_length_mm"] = None if rl is None else rl * M_TO_MM
    _emit(s, opts["json_out"])


def _read_waveform(
    path: str,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
    """CSV with header: t_s, q_ml_s (or q_m3_s), optional p_mmhg (or p_pa)."""
    import numpy as np

    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    if len(rows) < 4:
        raise click.BadParameter("needs a header and at least 3 rows", param_hint="--waveform-csv")
    head = [h.strip().lower() for h in rows[0]]
    data = np.array([[float(c) for c in r] for r in rows[1:]], float)
    col = {h: i for i, h in enumerate(head)}
    if "t_s" not in col:
        raise click.BadParameter("missing column t_s", param_hint="--waveform-csv")
    if "q_ml_s" in col:
        q = data[:, col["q_ml_s"]] * ML_TO_M3
    elif "q_m3_s" in col:
        q = data[:, col["q_m3_s"]]
    else:
        raise click.BadParameter("missing column q_ml_s or q_m3_s", param_hint="--waveform-csv")
    p = None
    if "p_mmhg" in col:
        p = data[:, col["p_mmhg"]] * MMHG_TO_PA
    elif "p_pa" in col:
        p = data[:, col["p_pa"]]
    return data[:, col["t_s"]], q, p


@axisym_cli.command("transient")
@_geometry_options
@click.option(
    "--waveform-csv",
    type=click.Path(exists=True, dir_okay=False),
    default=None,
    help="One period: t_s, q_ml_s|q_m3_s[, p_mmhg|p_pa].",
)
@click.option(
    "--mean-flow-ml-s",
    type=click.FloatRange(min=0.0, max=100.0),
    default=1.5,
    show_default=True,
    help="Without --waveform-csv: Q = Qm (1 + a cos(2 pi t / T)).",
)
@click.option(
    "--pulsatility", type=click.FloatRange(min=0.0, max=0.95), default=0.45, show_default=True
)
@click.option(
    "--heart-rate-bpm", type=click.FloatRange(min=30.0, max=200.0), default=70.0, show_default=True
)
@click.option(
    "--outlet-pressure-mmhg",
    type=float,
    default=80.0,
    show_default=True,
    help="Constant outlet pressure when the waveform has none.",
)
@click.option("--steps-per-cycle", type=click.IntRange(min=8, max=5000), default=None)
@click.option("--cycles", type=click.IntRange(min=1, max=10), default=1, show_default=True)
def transient_cmd(
    waveform_csv: str | None,
    mean_flow_ml_s: float,
    pulsatility: float,
    heart_rate_bpm: float,
    outlet_pressure_mmhg: float,
    steps_per_cycle: int | None,
    cycles: int,
    **opts: Any,
) -> None:
    """Transient solve over cardiac cycles; prints a JSON summary of the last one."""
    import numpy as np

    from solver.axisym import SolverDivergedError, solve_transient
    from solver.rheology import default_model

    if waveform_csv:
        t, q, p = _read_waveform(waveform_csv)
    else:
        period = 60.0 / heart_rate_bpm
        t = np.linspace(0.0, period, 201)
        q = mean_flow_ml_s * ML_TO_M3 * (1.0 + pulsatility * np.cos(2 * np.pi * t / period))
        p = None
    if p is None:
        p = np.full_like(t, outlet_pressure_mmhg * MMHG_TO_PA)
    kw = {} if steps_per_cycle is None else {"time_steps_per_cycle": steps_per_cycle}
    try:
        geom = _geometry(opts)
        res = solve_transient(
            geom,
            t,
            q,
            p,
            default_model(opts["rheology"]),
            _settings(opts["mesh_level"], **kw),
            cycles=cycles,
        )
    except SolverDivergedError as exc:
        raise click.ClickException(f"solver diverged: {exc.reason}") from exc
    except ValueError as exc:
        raise click.ClickException(str(exc)) from exc
    _emit(res.to_summary(), opts["json_out"])


axisym_cli.add_command(grid_study_command)
