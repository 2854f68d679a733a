"""Lumen geometry, mesh generation and a sudden expansion (step) case."""

import json

import numpy as np
import pytest

from solver.axisym import AxisymGeometry, AxisymSettings, solve_steady
from solver.axisym.mesh import build_mesh
from solver.geometry import StenosisProfile
from tests.axisym.conftest import ConstantViscosity


def _stenosis_geom():
    prof = StenosisProfile(0.02, 1.5e-3, 1.2e-3, 0.7, 0.01, 0.01)
    return prof, AxisymGeometry.from_stenosis(prof, 0.01, 0.03)


def test_from_stenosis_markers_and_extensions():
    prof, geom = _stenosis_geom()
    assert geom.x_start_m == pytest.approx(-0.01)
    assert geom.x_end_m == pytest.approx(0.05)
    assert geom.markers_m["segment_start"] == 0.0
    assert geom.markers_m["segment_end"] == pytest.approx(0.02)
    assert geom.inlet_radius_m == pytest.approx(1.5e-3)
    assert geom.outlet_radius_m == pytest.approx(1.2e-3)  # tapered
    _, r_min = geom.min_radius()
    # with taper the narrowest point sits slightly off the lesion centre
    assert r_min <= prof.throat_radius()
    assert r_min == pytest.approx(prof.throat_radius(), rel=5e-3)


def test_mesh_levels_quality_and_counts():
    _, geom = _stenosis_geom()
    counts = []
    for level in (0, 1, 2):
        m = build_mesh(geom, level)
        q = m.quality()
        assert q["min_area_m2"] > 0.0
        assert q["min_angle_deg"] > 10.0  # mapped mesh, aspect ratio bounded by the size function
        counts.append(m.n_elements)
        # conformity: every vertex-edge is shared by two triangles except the boundary
        e = np.sort(m.tri[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
        _, c = np.unique(e, axis=0, return_counts=True)
        assert set(c.tolist()) <= {1, 2}
        # the wall vertices lie on the lumen profile (edges are its chords)
        wv = m.nodes[m.wall_nodes[m.wall_nodes < m.n_vertices]]
        np.testing.assert_allclose(wv[:, 1], geom.radius(wv[:, 0]), rtol=1e-9)
    # each level refines all lengths by sqrt(2): about twice the elements
    assert 1.6 < counts[1] / counts[0] < 2.5
    assert 1.6 < counts[2] / counts[1] < 2.5


def test_invalid_geometry_names_the_field():
    with pytest.raises(ValueError, match="r_m"):
        AxisymGeometry.from_polyline([0.0, 1e-2], [1e-3, 0.0])
    with pytest.raises(ValueError, match="x_m"):
        AxisymGeometry.from_polyline([0.0, 1e-2, 5e-3], [1e-3, 1e-3, 1e-3])
    with pytest.raises(ValueError, match="mesh_level"):
        AxisymSettings(mesh_level=7)


def test_csv_profile_in_millimetres(tmp_path):
    path = tmp_path / "wall.csv"
    path.write_text("x_mm,r_mm\n0,1.5\n5,1.5\n10,0.9\n15,1.5\n30,1.5\n")
    geom = AxisymGeometry.from_csv(path)
    np.testing.assert_allclose(geom.x_m, [0, 5e-3, 10e-3, 15e-3, 30e-3])
    np.testing.assert_allclose(geom.r_m, [1.5e-3, 1.5e-3, 0.9e-3, 1.5e-3, 1.5e-3])


@pytest.fixture(scope="module")
def expansion():
    # sudden expansion 1 mm -> 2 mm radius (area ratio 4) at x = 10 mm
    geom = AxisymGeometry.from_polyline([0.0, 0.01, 0.01, 0.05], [1e-3, 1e-3, 2e-3, 2e-3])
    mu, rho = 0.0035, 1060.0
    Re = 100.0  # on the small diameter
    Q = Re * mu / (rho * 2e-3) * np.pi * (1e-3) ** 2
    return geom, solve_steady(geom, Q, ConstantViscosity(mu), AxisymSettings(mesh_level=1)), Q


def test_sudden_expansion_mesh_and_flow(expansion):
    geom, res, Q = expansion
    assert res.flow_check < 0.01  # Taylor-Hood mass conservation is weak: 1 %
    # a corner eddy behind the step: reverse wall shear just downstream, reattachment later
    assert res.reattachment_x_m, "no reattachment found behind the step"
    xr = res.reattachment_x_m[-1]
    # Where: laminar axisymmetric sudden expansions reattach at a distance from the step
    # that grows linearly with Re ("Entrance and diameter effects on the laminar flow in
    # sudden expansions", 1980, ADS 1980mhtp.proc...21P; Macagno & Hung 1967). So at
    # Re 100 it must be the mean of those at Re 50 and 150 within 2 %, and it must grow
    # by more than 2.5x from Re 50 to 150 (linear, small intercept). Measured: 8.84 mm
    # (L/d 4.42) against the mean 8.86 mm (0.2 %), growth 3.01x (L/d 2.21 -> 6.65).
    lengths = {1.0: xr - 0.01}
    for k in (0.5, 1.5):
        r = solve_steady(geom, k * Q, ConstantViscosity(0.0035), AxisymSettings(mesh_level=1))
        lengths[k] = r.reattachment_x_m[-1] - 0.01
    assert lengths[1.0] == pytest.approx(0.5 * (lengths[0.5] + lengths[1.5]), rel=0.02)
    assert lengths[1.5] > 2.5 * lengths[0.5] > 0.0
    wss = res.wall_shear_stress_pa
    just_after = (res.wall_x_m > 0.0102) & (res.wall_x_m < 0.0105)
    assert np.all(wss[just_after] < 0.0)
    json.dumps(res.to_summary())
