"""Stage 2a: the lesion's steady 2D pressure-drop curves for one rheology.

Steady 2D solves at a few flows up to ``headroom`` x the largest 1D lesion inflow
(capped at throat Re :data:`~solver.pipeline.quasi_steady.THROAT_RE_MAX`) give
dp_ab(Q) (Pa to Pd) and dp_bo(Q) (Pd to the far-field-equivalent pressure at the 1D
outlet point): what the quasi-steady 2D model rebuilds the cycle from, and what the
two-way coupling feeds back to the 1D network (:mod:`solver.pipeline.two_way`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from solver.pipeline import quasi_steady as qs
from solver.pipeline.errors import CaseFailed
from solver.pipeline.flow_field import snapshot_from_mesh
from solver.pipeline.lesion_domain import LesionDomain, lesion_domain
from solver.pipeline.stages import CONDITIONS, LesionStage, OneDStage, Progress, no_progress
from solver.spec import CaseSpec
from solver.stop import StopFlag, resolve_stop
from solver.units import PA_TO_MMHG
from solver.vocabulary import Rheology, Stage, per_rheology

if TYPE_CHECKING:
    from solver.axisym import SteadyResult

TWO_WAY_FLOW_HEADROOM: float = 1.3
"""Two way, steady solves reach this factor times the one-way peak flow: the flow rises
when the 2D loss is below the 1D one (the 70 %/10 mm default case: +3 % in the mean)."""


def peak_inflow(oned: OneDStage) -> float:
    """Largest |Q| of the 1D lesion inflow over both conditions, m^3/s."""
    return float(np.max(np.abs(np.concatenate([oned.traces[c].q_inflow_m3_s for c in CONDITIONS]))))


def _outlet_recovery_mmhg(res: SteadyResult) -> float:
    """The momentum recovery still to come at the 2D outlet, mmHg (4 decimals). Every
    result of :func:`~solver.pipeline.quasi_steady.characterise` carries the recovery
    (its recovered outlet pressure was read there)."""
    recovery = res.axis_recovery_pa
    if recovery is None:
        raise ValueError("this result carries no momentum-recovery data")
    return round(float(recovery[-1]) * PA_TO_MMHG, 4)


def characterise(
    domain: LesionDomain,
    oned: OneDStage,
    headroom: float = 1.0,
    stop: StopFlag | None = None,
) -> LesionStage:
    """Steady 2D solves of ``domain`` up to ``headroom`` x the largest 1D lesion inflow
    (``stop``: checked at every Newton iteration)."""
    q_max = peak_inflow(oned)
    if q_max <= 0.0:
        raise CaseFailed("the 1D lesion inflow is zero over the whole cycle")
    geom, model, settings = domain.geom, domain.model, domain.settings
    mu_hi = float(np.asarray(model.viscosity(np.array([1e4])))[0])
    r_t = geom.min_radius()[1]
    q_re = qs.THROAT_RE_MAX * np.pi * 2.0 * r_t * mu_hi / (4.0 * settings.density_kg_m3)
    q_cap = min(headroom * q_max, q_re)  # the largest flow solved steadily
    flows = q_cap * np.asarray(qs.FLOW_FRACTIONS)
    solved, dab, dbo, results, wall, reason = qs.characterise(
        geom,
        model,
        settings,
        flows,
        domain.x_pa_m,
        domain.x_pd_m,
        outlet_resistance=domain.r_ext_pa_s_m3,
        stop=stop,
    )
    last = results[-1]
    summary = {
        "steady_solves": len(results),
        "n_elements": last.n_elements,
        "n_unknowns": last.n_unknowns,
        "mesh_level": last.mesh.level,
        "outlet_recovery_mmhg": [_outlet_recovery_mmhg(r) for r in results],
        "peak_velocity_m_s": float(last.peak_velocity_m_s),
    }
    s = last.snapshot
    nodes = np.column_stack([s.x_m, s.r_m])
    flow_field = snapshot_from_mesh(
        nodes, s.triangles, nodes.shape[0], s.ux_m_s, s.ur_m_s, geom.x_m, geom.r_m
    )
    flow_field["flow_ml_s"] = float(solved[-1]) * 1e6
    flow_field["separation_x_m"] = [float(v) for v in last.separation_x_m]
    flow_field["reattachment_x_m"] = [float(v) for v in last.reattachment_x_m]
    return LesionStage(
        rheology=Rheology(model.name),
        solved_m3_s=solved,
        dp_ab_pa=dab,
        dp_bo_pa=dbo,
        wall_s=wall,
        failure=reason,
        summary=summary,
        flow_field=flow_field,
    )


def needs_lesion_stage(case: CaseSpec) -> bool:
    """Whether the case's 2D chain uses the steady curves (quasi-steady or two way)."""
    return case.numerics.resolved_axisym_mode == "quasi_steady" or (
        case.numerics.resolved_coupling == "two_way"
    )


def run_lesion_stage(
    case: CaseSpec,
    oned: OneDStage,
    rheology: Rheology,
    progress: Progress | None = None,
    *,
    stop: StopFlag | None = None,
) -> LesionStage:
    """The lesion's steady 2D curves for one rheology (headroom for the two-way flow).
    ``stop``: checked at every Newton iteration (None: the flag of an enclosing
    :func:`solver.stop.stopping` block, if any).

    Raises:
        CaseInputError: the rheology is not one of the case's.
        CaseFailed: fewer than two steady solves converged.
        Stopped: ``stop`` was set.
    """
    progress = progress or no_progress
    stop = resolve_stop(stop)
    stage = per_rheology(Stage.LESION, rheology)
    progress(stage, 0.0)
    two_way = case.numerics.resolved_coupling == "two_way"
    headroom = TWO_WAY_FLOW_HEADROOM if two_way else 1.0
    out = characterise(lesion_domain(case, oned, rheology), oned, headroom, stop)
    progress(stage, 100.0)
    return out
