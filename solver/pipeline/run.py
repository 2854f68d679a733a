"""All stages of one case in one process (the CLI's path; the worker fans out instead)."""

from __future__ import annotations

from solver.pipeline.assemble import assemble_result
from solver.pipeline.axisym_stage import run_axisym_stage
from solver.pipeline.check import check_case
from solver.pipeline.oned_stage import run_oned_stage
from solver.pipeline.stages import AxisymStage, OneDStage, Progress, no_progress
from solver.results import CaseResult
from solver.spec import CaseSpec


def run_stages(
    case: CaseSpec, progress: Progress | None = None
) -> tuple[OneDStage, list[AxisymStage]]:
    """The case checked against the network, the 1D stage, then (fidelity ``1d+2d``)
    the 2D line of each rheology (:func:`~solver.pipeline.axisym_stage.run_axisym_stage`).

    Raises:
        CaseInputError: the case does not fit the network.
        CaseFailed: a stage failed (its reason is passed on).
    """
    progress = progress or no_progress
    check_case(case)
    oned = run_oned_stage(case, progress)
    axs = []
    if case.fidelity == "1d+2d":
        axs = [run_axisym_stage(case, oned, name, progress) for name in case.rheology_names]
    return oned, axs


def run_case(case: CaseSpec, progress: Progress | None = None) -> CaseResult:
    """Run a case end to end and return its result."""
    oned, axs = run_stages(case, progress)
    return assemble_result(case, oned, axs)
