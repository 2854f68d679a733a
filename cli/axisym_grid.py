"""``coroflow axisym grid-study``: mesh-level study of a steady stenosis solve.

Registered on the ``axisym_cli`` group by :mod:`cli.axisym`:
``axisym_cli.add_command(grid_study_command)``. The study itself is research tooling
(:mod:`research.axisym_grid_study`, :mod:`research.axisym_validation_cases`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import click

from solver.units import ML_TO_M3
from solver.vocabulary import RHEOLOGY_NAMES

if TYPE_CHECKING:
    from solver.axisym import AxisymGeometry


def _levels(text: str) -> list[int]:
    try:
        levels = sorted({int(v) for v in text.split(",") if v.strip()})
    except ValueError:
        raise click.BadParameter("levels: comma-separated integers, e.g. 0,1,2,3") from None
    if len(levels) < 3:
        raise click.BadParameter("levels: give at least three mesh levels")
    return levels


@click.command("grid-study")
@click.option(
    "--case",
    type=click.Choice(["stenosis", "varghese", "fda"]),
    default="stenosis",
    show_default=True,
    help="stenosis: cosine lesion (options below); varghese: Varghese et al. 2007 at Re 500; "
    "fda: FDA nozzle at throat Re 500.",
)
@click.option(
    "--severity",
    type=click.FloatRange(1, 95),
    default=70.0,
    show_default=True,
    help="Diameter reduction, percent.",
)
@click.option("--lesion-length-mm", type=click.FloatRange(2, 60), default=10.0, show_default=True)
@click.option(
    "--diameter-mm",
    type=click.FloatRange(1, 6),
    default=3.0,
    show_default=True,
    help="Reference vessel diameter, mm.",
)
@click.option(
    "--flow-ml-s",
    type=click.FloatRange(0, min_open=True),
    default=1.5,
    show_default=True,
    help="Steady flow rate, ml/s (stenosis case).",
)
@click.option(
    "--rheology",
    type=click.Choice(RHEOLOGY_NAMES),
    default="newtonian",
    show_default=True,
)
@click.option(
    "--levels",
    "levels_text",
    default="0,1,2,3",
    show_default=True,
    help="Mesh levels to run (at least three).",
)
@click.option(
    "--tolerance",
    type=click.FloatRange(0, 1, min_open=True),
    default=0.01,
    show_default=True,
    help="Relative pressure-drop change that counts as converged.",
)
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write a Figure-6-style PNG here.",
)
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write the study as JSON here.",
)
def grid_study_command(
    case: str,
    severity: float,
    lesion_length_mm: float,
    diameter_mm: float,
    flow_ml_s: float,
    rheology: str,
    levels_text: str,
    tolerance: float,
    plot_path: str | None,
    json_path: str | None,
) -> None:
    """Run steady solves on several mesh levels; report pressure drop, peak velocity,
    their errors against the finest level, observed order, GCI (Celik et al. 2008)
    and the recommended default level."""
    from research import axisym_grid_study as gs
    from research import axisym_validation_cases as vc
    from solver.rheology import default_model

    levels = _levels(levels_text)
    model = default_model(rheology)
    sections = None
    settings_factory = None
    if case == "stenosis":
        geom, flow, sections, desc = _stenosis_case(
            severity, lesion_length_mm, diameter_mm, flow_ml_s
        )
    elif case == "varghese":
        from solver.rheology import Newtonian

        d0 = 0.004
        mu = 0.0035
        geom = vc.varghese_geometry(d0)
        flow = vc.varghese_flow(d0, 500.0, 1060.0, mu)
        model = Newtonian(mu)
        sections = (-2.0 * d0, 10.0 * d0)
        desc = "Varghese et al. 2007 stenosis, Re 500"
        settings_factory = None
    else:
        from solver.axisym import AxisymSettings
        from solver.rheology import Newtonian

        geom = vc.fda_nozzle_geometry()
        flow = vc.fda_flow_for_throat_reynolds(500.0)
        model = Newtonian(vc.FDA_VISCOSITY_PA_S)
        sections = (-0.088, 0.032)
        desc = "FDA nozzle (sudden expansion), throat Re 500"
        settings_factory = lambda lv: AxisymSettings(  # noqa: E731
            mesh_level=lv, density_kg_m3=vc.FDA_DENSITY_KG_M3
        )

    def report(level: int, lr: gs.LevelResult) -> None:
        click.echo(
            f"level {level}: {lr.n_elements} elements, dp = {lr.pressure_drop_pa:.3f} Pa, "
            f"v_peak = {lr.peak_velocity_m_s:.4f} m/s, {lr.wall_time_s:.2f} s",
            err=True,
        )

    try:
        study = gs.run_grid_study(
            geom,
            flow,
            model,
            levels,
            tolerance=tolerance,
            settings_factory=settings_factory,
            pressure_sections_m=sections,
            progress=report,
        )
    except Exception as exc:  # solver failure: report, no traceback
        reason = getattr(exc, "reason", None) or str(exc)
        click.echo(f"grid study failed: {reason}", err=True)
        sys.exit(1)
    study.description = f"{desc}; {rheology}"
    click.echo(study.table())
    if plot_path:
        gs.plot_grid_study(study, plot_path)
        click.echo(f"figure: {plot_path}")
    if json_path:
        Path(json_path).write_text(json.dumps(study.to_dict(), indent=2))
        click.echo(f"json: {json_path}")


def _stenosis_case(
    severity: float, lesion_length_mm: float, diameter_mm: float, flow_ml_s: float
) -> tuple[AxisymGeometry, float, tuple[float, float], str]:
    from research.axisym_validation_cases import stenosis_case

    case = stenosis_case(severity, lesion_length_mm, diameter_mm)
    sections = (case.upstream_section_m, case.downstream_section_m)
    return (
        case.geometry,
        flow_ml_s * ML_TO_M3,
        sections,
        f"{case.description}, Q = {flow_ml_s:g} ml/s",
    )
