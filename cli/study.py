"""``coroflow study ...``: parameter studies of the pipeline (the seed paper's study,
:mod:`research.seed_study`)."""

from __future__ import annotations

from pathlib import Path

import click

from solver.vocabulary import Fidelity


@click.group()
def study_cli() -> None:
    """Parameter studies (``study seed``: the method paper's severity x length x rheology)."""


@study_cli.command("seed")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    required=True,
    help="Output directory (re-running it resumes: finished cases are kept).",
)
@click.option(
    "--basis",
    type=click.Choice(["diameter", "area"]),
    default="diameter",
    show_default=True,
    help="Severity basis of 40/50/70 %.",
)
@click.option(
    "--fidelity",
    type=click.Choice([f.value for f in Fidelity]),
    default=Fidelity.ONED_AXISYM.value,
    show_default=True,
)
@click.option(
    "--jobs", type=int, default=None, help="Parallel processes (default: the available cores)."
)
@click.option("--mesh-level", type=int, default=None, help="2D mesh level (default: solver's).")
@click.option(
    "--vessel", default="lad_proximal", show_default=True, help="Segment carrying the lesion."
)
@click.option(
    "--oned-points", type=int, default=None, help="1D points per segment (default: solver's)."
)
@click.option(
    "--periodic-tolerance",
    type=float,
    default=None,
    help="1D periodicity tolerance, mmHg (default: solver's).",
)
@click.option("--no-grid", is_flag=True, help="Skip the grid studies (Figures 3 and 6).")
def seed_cmd(
    out_dir: Path,
    basis: str,
    fidelity: str,
    jobs: int | None,
    mesh_level: int | None,
    vessel: str,
    oned_points: int | None,
    periodic_tolerance: float | None,
    no_grid: bool,
) -> None:
    """Severity {40, 50, 70} % x length {10, 30} mm x the four rheology models."""
    from research.seed_study import SeedStudy, run_study

    study = SeedStudy(
        basis=basis,
        fidelity=fidelity,
        mesh_level=mesh_level,
        oned_points=oned_points,
        periodic_tolerance_mmhg=periodic_tolerance,
        vessel=vessel,
    )
    run_study(study, out_dir, jobs=jobs, echo=click.echo, grid=not no_grid)
