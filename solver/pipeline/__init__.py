"""The clinical pipeline, a straight line of stages (:mod:`~solver.pipeline.stages`):
case -> 1D network (rest, hyperaemia) -> per rheology: the lesion's steady 2D curves ->
the two-way 1D re-run -> the 2D model over the cycle -> indices and waveforms.

Modules, one idea each:

- :mod:`~solver.pipeline.errors`        CaseInputError, CaseFailed
- :mod:`~solver.pipeline.check`         case checks that need the network
- :mod:`~solver.pipeline.network_setup` patient inlet, lesion profile on its segment
- :mod:`~solver.pipeline.coupling`      measuring points, 2D window, boundary values
- :mod:`~solver.pipeline.traces`        one-cycle sampled signals between stages
- :mod:`~solver.pipeline.stages`        the stage outputs (JSON-safe) and the line
- :mod:`~solver.pipeline.oned_stage`    1. run_oned_stage
- :mod:`~solver.pipeline.lesion_domain` the 2D domain shared by the 2D stages
- :mod:`~solver.pipeline.lesion_stage`  2a. run_lesion_stage (steady dp(Q) curves)
- :mod:`~solver.pipeline.quasi_steady`  the steady solves and the cycle rebuilt from them
- :mod:`~solver.pipeline.lesion_loss`   the lumped lesion-loss law of the coupling
- :mod:`~solver.pipeline.two_way`       2b. run_two_way_stage (1D re-run, two way)
- :mod:`~solver.pipeline.axisym_stage`  2c. run_cycle_stage; run_axisym_stage (2a-2c)
- :mod:`~solver.pipeline.assemble`      assemble_result (indices, warnings)
- :mod:`~solver.pipeline.run`           run_case
- :mod:`~solver.pipeline.figures`       case_figures (PNG)

The command line is :mod:`cli.estimate`; the parameter studies are in :mod:`research`.
"""

from solver.pipeline.assemble import assemble_result
from solver.pipeline.axisym_stage import run_axisym_stage, run_cycle_stage, run_from_stages
from solver.pipeline.check import check_case
from solver.pipeline.errors import CaseFailed, CaseInputError
from solver.pipeline.lesion_stage import needs_lesion_stage, run_lesion_stage
from solver.pipeline.oned_stage import run_oned_stage
from solver.pipeline.run import run_case
from solver.pipeline.stages import AxisymStage, LesionStage, OneDStage, TwoWayStage
from solver.pipeline.two_way import run_two_way_stage

__all__ = [
    "AxisymStage",
    "CaseFailed",
    "CaseInputError",
    "LesionStage",
    "OneDStage",
    "TwoWayStage",
    "assemble_result",
    "check_case",
    "needs_lesion_stage",
    "run_axisym_stage",
    "run_case",
    "run_cycle_stage",
    "run_from_stages",
    "run_lesion_stage",
    "run_oned_stage",
    "run_two_way_stage",
]
