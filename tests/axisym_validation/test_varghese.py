"""Varghese, Frankel & Fischer 2007 stenosis (J Fluid Mech 582:253), steady, Re 500.

Cosine stenosis, 75 % area reduction, length 2 D0; Re = rho U D0 / mu on the mean
inlet velocity; Poiseuille inflow. Varghese et al. report a steady laminar
axisymmetric flow at Re 500 with a post-stenotic recirculation zone.

Reference values. The published separation/reattachment positions of the paper
could not be retrieved for this project (its full text is not accessible here), so
no number from it is used. The reference is instead an independent peer solver on
the identical case: OpenFOAM v1912 simpleFoam on two wedge meshes (finite volume,
second order), produced by ``bench/bench_axisym_openfoam.py`` and stored with its
provenance in ``data/openfoam_varghese_re500.json``. (The ~10.8 D0 in
LITERATURE.md is an unpublished P2-P1 figure; both solvers here give ~11.3 D0.)

Mesh level 0 (~3900 elements, ~20 s): reattachment within 0.4 % and pressure drop
within 1 % of level 2 (measured with ``coroflow axisym grid-study --case varghese``).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from research import axisym_validation_cases as vc
from solver.axisym import AxisymSettings, solve_steady
from solver.rheology import Newtonian

D0 = 0.004
MU = 0.0035
RHO = 1060.0
PEER = json.loads((Path(__file__).parent / "data" / "openfoam_varghese_re500.json").read_text())
FINE = max(PEER["runs"], key=lambda r: r["n_cells"])
COARSE = min(PEER["runs"], key=lambda r: r["n_cells"])


@pytest.fixture(scope="module")
def varghese():
    geom = vc.varghese_geometry(D0, upstream_diameters=3.0, downstream_diameters=25.0)
    q = vc.varghese_flow(D0, 500.0, RHO, MU)
    return solve_steady(geom, q, Newtonian(MU), AxisymSettings(mesh_level=0, density_kg_m3=RHO))


def test_single_recirculation_zone_downstream_of_throat(varghese) -> None:
    # one separated region, starting in the diverging half of the lesion (0 < x < L/2 = D0)
    assert len(varghese.separation_x_m) == 1 and len(varghese.reattachment_x_m) == 1
    assert 0.0 < varghese.separation_x_m[0] < D0


def test_separation_point_matches_peer(varghese) -> None:
    # Tolerance 0.01 D0 (5 % of x_s ~ 0.21 D0): the two OpenFOAM meshes agree to
    # 1e-4 D0; the wall is resolved by ~0.02 D0 long edges at level 0.
    assert varghese.separation_x_m[0] / D0 == pytest.approx(FINE["separation_x_over_d0"], abs=0.01)


def test_reattachment_point_matches_peer(varghese) -> None:
    # Tolerance 2 %: the peer's own mesh change is 0.25 % and ours (level 0 -> 2)
    # 0.3 %; 2 % still fails a solver off by the 0.5 D0 that separates 10.8 from 11.3.
    x_r = varghese.reattachment_x_m[0] / D0
    assert x_r == pytest.approx(FINE["reattachment_x_over_d0"], rel=0.02)
    assert abs(FINE["reattachment_x_over_d0"] - COARSE["reattachment_x_over_d0"]) < 0.05


def test_pressure_drop_and_peak_velocity_match_peer(varghese) -> None:
    # Section-averaged p(-2 D0) - p(10 D0). Tolerance 3 %: level 0 is 0.8 % below our
    # level 2, the peer's meshes differ by 0.3 % and its section average is a cell
    # column (one cell width off the exact section).
    dp = float(varghese.pressure_at(-2 * D0)) - float(varghese.pressure_at(10 * D0))
    assert dp == pytest.approx(FINE["pressure_drop_pa"], rel=0.03)
    # peak (centreline) velocity of the jet: P2 nodal vs cell-centre maxima, 2 %
    assert varghese.peak_velocity_m_s == pytest.approx(FINE["peak_velocity_m_s"], rel=0.02)


def test_upstream_wall_shear_is_poiseuille(varghese) -> None:
    # Analytic check independent of any peer: developed inflow, tau_w = 4 mu U / R.
    import numpy as np

    u = vc.varghese_flow(D0, 500.0, RHO, MU) / (np.pi * D0**2 / 4)
    tau = 4 * MU * u / (D0 / 2)
    sel = (varghese.wall_x_m > -3.5 * D0) & (varghese.wall_x_m < -2.0 * D0)
    # 2 %: P2 velocity gradient at the wall edge midpoints on the coarsest mesh
    np.testing.assert_allclose(varghese.wall_shear_stress_pa[sel], tau, rtol=0.02)
