"""FDA benchmark nozzle, sudden-expansion direction, throat Re 500 (steady, Newtonian).

Reference: the interlaboratory PIV data of Hariharan et al. 2011 (J Biomech Eng
133:041002; data doi:10.17917/C78G69) in ``shared/reference/fda-nozzle/``: five
labs' centreline axial velocity and four labs' wall pressure (lab 297's pressure
block is marked deleted by the data provider). Geometry and fluid: LITERATURE.md.
Peer: an OpenFOAM simpleFoam run of the same laminar case (data/openfoam_fda_re500.json).

Mesh level 0: its centreline velocity and wall pressure differ from level 1 by
< 0.1 % (checked with ``coroflow axisym grid-study --case fda``), so level 0 tests
the claim at the smallest cost (~20-40 s on the 2-core machine).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from research import axisym_validation_cases as vc
from solver.axisym import AxisymSettings, solve_steady
from solver.rheology import Newtonian

U_THROAT = vc.fda_flow_for_throat_reynolds(500.0) / (math.pi * (vc.FDA_THROAT_DIAMETER_M / 2) ** 2)


@pytest.fixture(scope="module")
def fda_solution():
    geom = vc.fda_nozzle_geometry(z_inlet_m=-0.12, z_outlet_m=0.20)
    settings = AxisymSettings(mesh_level=0, density_kg_m3=vc.FDA_DENSITY_KG_M3)
    res = solve_steady(
        geom, vc.fda_flow_for_throat_reynolds(500.0), Newtonian(vc.FDA_VISCOSITY_PA_S), settings
    )
    s = res.snapshot
    axis = s.r_m < 1e-12
    order = np.argsort(s.x_m[axis])
    radius = np.minimum(geom.radius(s.x_m, "left"), geom.radius(s.x_m, "right"))
    wall = np.abs(s.r_m - radius) < 1e-9
    wo = np.argsort(s.x_m[wall])
    return {
        "res": res,
        "z_axis": s.x_m[axis][order],
        "u_axis": s.ux_m_s[axis][order],
        "z_wall": s.x_m[wall][wo],
        "p_wall": s.pressure_pa[wall][wo],
    }


def test_centreline_velocity_within_lab_spread(fda_datasets, fda_solution) -> None:
    # Tolerance: the min-max spread of the labs at each station (>= 3 labs), widened
    # by 5 % of the throat mean velocity (0.021 m/s) for the PIV measurement
    # uncertainty of each lab (a judgement: the labs themselves differ by up to 0.07 m/s).
    z, lo, hi, n = vc.lab_spread(fda_datasets, "centreline", min_labs=3)
    u = np.interp(z, fda_solution["z_axis"], fda_solution["u_axis"])
    margin = 0.05 * U_THROAT
    outside = [
        (zi, ui, a, b)
        for zi, ui, a, b in zip(z, u, lo, hi, strict=True)
        if not a - margin <= ui <= b + margin
    ]
    assert not outside, (
        f"centreline velocity outside the lab spread (z, sim, lab min, lab max): {outside}"
    )
    assert z.size >= 12  # upstream pipe, cone, throat and 80 mm of jet are all compared


def test_jet_peak_velocity_in_throat(fda_datasets, fda_solution) -> None:
    # Developing flow in the 40 mm throat (L/(d Re) = 0.02): the centreline velocity at
    # the expansion lies between the flat-profile value U_t and Poiseuille's 2 U_t.
    u0 = float(np.interp(0.0, fda_solution["z_axis"], fda_solution["u_axis"]))
    assert U_THROAT < u0 < 2 * U_THROAT
    z, lo, hi, _ = vc.lab_spread(fda_datasets, "centreline")
    i = int(np.argmin(np.abs(z)))
    assert lo[i] <= u0 <= hi[i]  # strictly inside the labs' range at z = 0


def test_wall_pressure_within_lab_spread_outside_throat(fda_datasets, fda_solution) -> None:
    # Pressures relative to the last tap (z = 32 mm), as the labs report them.
    # Outside the throat: the labs' min-max spread widened by one quantisation step of
    # their pressure data (27.5 Pa, the smallest non-zero difference in the files).
    # That band is what the data support, and it is wide upstream (149-413 Pa at
    # z <= -45.7 mm: lab 999 reports ~60 % of the others' overall drop), so the absolute
    # upstream level is checked tightly against the OpenFOAM peer below (2 % of the drop);
    # downstream of the expansion the band is 27-150 Pa wide. Measured: every tap inside
    # the unwidened spread, the closest 1.3 Pa from its edge (z = 24 mm), 3.0 Pa
    # (z = -2 mm) and 29 Pa (z = -51.5 mm).
    # In the throat (taps z = -40 ... -10 mm) the laminar model lies above every lab
    # (docs/axisym-validation.md: three labs report a throat drop ~40 % larger than
    # laminar developing flow allows, which Shah's correlation and the OpenFOAM peer
    # confirm below): the claim checked there is that excess, 0 < p - lab max <= 50 Pa
    # (measured 14-46 Pa, the largest at the tap 0.01 mm past the cone-throat corner).
    z, lo, hi, _ = vc.lab_spread(fda_datasets, "wall_pressure", min_labs=3)
    p = np.interp(z, fda_solution["z_wall"], fda_solution["p_wall"])
    p -= np.interp(0.032, fda_solution["z_wall"], fda_solution["p_wall"])
    step = 27.5
    in_throat = (z > -vc.FDA_THROAT_LENGTH_M - 1e-4) & (z < -0.005)
    bad = [
        (zi, pi, a, b)
        for zi, pi, a, b, t in zip(z, p, lo, hi, in_throat, strict=True)
        if not t and not a - step <= pi <= b + step
    ]
    assert not bad, f"wall pressure outside the lab spread (z, sim, min, max): {bad}"
    assert in_throat.sum() == 4  # the taps at -40, -30, -20, -10 mm
    excess = p[in_throat] - hi[in_throat]
    assert np.all((excess > 0.0) & (excess <= 50.0)), list(zip(z[in_throat], excess, strict=True))


def test_throat_pressure_drop_matches_developing_flow_theory(fda_solution) -> None:
    # In the throat (taps at z = -40 ... -10 mm) the simulated wall pressure is
    # 14-46 Pa above the highest of the four labs (three labs report a throat drop
    # ~40 % larger than any laminar developing flow gives; the fourth a smaller one).
    # The independent check used instead: Shah's (1978) apparent-friction correlation
    # for laminar developing pipe flow from a uniform inlet (Shah & London, *Laminar
    # Flow Forced Convection in Ducts*, 1978; stated accuracy +-2.4 %):
    #   K(x+) = 4 x+ f_app Re,  f_app Re = 3.44/sqrt(x+) + (1.25/(4x+) + 16 - 3.44/sqrt(x+))
    #                                      / (1 + 0.00021 / x+^2),  x+ = x / (d Re).
    # Tolerance 10 %: the cone delivers a nearly, not exactly, uniform profile.
    d, re = vc.FDA_THROAT_DIAMETER_M, 500.0

    def k(x: float) -> float:
        xp = x / (d * re)
        fre = 3.44 / math.sqrt(xp) + (1.25 / (4 * xp) + 16 - 3.44 / math.sqrt(xp)) / (
            1 + 0.00021 / xp**2
        )
        return 4 * fre * xp

    z_a, z_b = -0.030, -0.002  # taps well inside the throat (which starts at -40 mm)
    dyn = 0.5 * vc.FDA_DENSITY_KG_M3 * U_THROAT**2
    expected = (k(z_b + 0.040) - k(z_a + 0.040)) * dyn
    zw, pw = fda_solution["z_wall"], fda_solution["p_wall"]
    sim = float(np.interp(z_a, zw, pw) - np.interp(z_b, zw, pw))
    assert sim == pytest.approx(expected, rel=0.10)


def test_mass_conservation_and_separation_at_the_step(fda_solution) -> None:
    res = fda_solution["res"]
    assert res.flow_check < 0.01  # section flow within 1 % of the inflow
    # the flow separates at the sudden expansion (z = 0), within a millimetre of it
    assert res.separation_x_m and 0.0 <= res.separation_x_m[0] < 0.001


def test_section_pressure_matches_openfoam_peer(fda_solution) -> None:
    # Peer: OpenFOAM simpleFoam on the same laminar case (data/openfoam_fda_re500.json,
    # bench/bench_axisym_openfoam.py fda). It confirms the laminar throat pressure that
    # three labs do not show. Pressures relative to the tap at z = 32 mm.
    # Tolerance 6 Pa (2 % of the 309 Pa overall drop) at every tap but the one
    # 0.01 mm past the cone-throat corner (z = -40.01 mm), where the pressure varies
    # steeply and a cell-column average differs from an exact section: 10 % there.
    import json
    from pathlib import Path

    import numpy as np

    peer = json.loads((Path(__file__).parent / "data" / "openfoam_fda_re500.json").read_text())
    z = np.array(peer["tap_z_m"])
    p_peer = np.array(peer["pressure_pa"]) - peer["pressure_pa"][-1]
    res = fda_solution["res"]
    p_ours = np.array([float(res.pressure_at(zi)) for zi in z]) - float(res.pressure_at(z[-1]))
    total = p_peer[0]
    corner = np.abs(z + vc.FDA_THROAT_LENGTH_M) < 1e-3
    np.testing.assert_allclose(p_ours[~corner], p_peer[~corner], atol=0.02 * total, rtol=0)
    np.testing.assert_allclose(p_ours[corner], p_peer[corner], atol=0.10 * total, rtol=0)
    assert res.peak_velocity_m_s == pytest.approx(peer["peak_velocity_m_s"], rel=0.01)
