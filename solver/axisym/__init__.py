"""2D axisymmetric Navier-Stokes model of a stenosed segment (Taylor-Hood P2-P1).

Public API::

    from solver.axisym import (AxisymGeometry, AxisymSettings, solve_steady,
                               solve_transient, SolverDivergedError)
    geom = AxisymGeometry.from_stenosis(profile, inlet_length_m, outlet_length_m)
    res = solve_steady(geom, flow_m3_s, model, AxisymSettings(mesh_level=2))
    tr = solve_transient(geom, t_s, q_m3_s, p_out_pa, model, settings, cycles=1)

Method (why these choices): the lumen r <= R(x) is a tube, so a structured mapped
mesh (x-lines graded along the axis, refined in the throat and jet; radial lines
graded to the wall) split into triangles is cheap to make, of guaranteed quality
and conforming across steps. Taylor-Hood P2-P1 is inf-sup stable without
pressure stabilisation, third order for velocity and second order for pressure
(L2), and reproduces Poiseuille flow exactly. Assembly is fully vectorised
(numpy batched products over elements and quadrature points) into a fixed CSR
pattern. Steady: full Newton (convection and viscosity derivative) with flow-rate
continuation. Transient: BDF2 with a semi-implicit (extrapolated) linearisation,
or Picard iterations per step. See docs/axisym.md.
"""

from typing import TYPE_CHECKING, Any

from solver.axisym.errors import SolverDivergedError
from solver.axisym.geometry import AxisymGeometry
from solver.axisym.results import FieldSnapshot, SteadyResult, TransientResult
from solver.axisym.settings import AxisymSettings
from solver.axisym.steady import solve_steady

if TYPE_CHECKING:  # imported lazily at run time (module __getattr__ below)
    from solver.axisym.transient import solve_transient

__all__ = [
    "AxisymGeometry",
    "AxisymSettings",
    "FieldSnapshot",
    "SolverDivergedError",
    "SteadyResult",
    "TransientResult",
    "solve_steady",
    "solve_transient",
]


def __getattr__(name: str) -> Any:
    if name == "solve_transient":
        from solver.axisym.transient import solve_transient

        return solve_transient
    raise AttributeError(name)
