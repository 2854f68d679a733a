"""The FDA PIV parser reads all five labs' files (CRLF, tab- or space-separated)."""

from __future__ import annotations

import numpy as np
import pytest

from research import axisym_validation_cases as vc


def test_reads_five_labs_with_header_and_blocks(fda_datasets) -> None:
    assert len(fda_datasets) == 5
    for d in fda_datasets:
        # every lab reports the same benchmark flow (throat Re 500) and fluid
        assert d.header["dataset-reynolds"] == "0500"
        assert d.flow_m3_s == pytest.approx(vc.fda_flow_for_throat_reynolds(500), rel=1e-3)
        assert d.density == vc.FDA_DENSITY_KG_M3 and d.viscosity == vc.FDA_VISCOSITY_PA_S
        cl = d.centreline_velocity()
        assert cl is not None and cl.shape[1] == 2 and cl.shape[0] >= 12
        assert np.all(np.diff(cl[:, 0]) > 0)  # z increasing
        for b in d.blocks:  # every block holds the row count it announced, no text rows
            assert np.all(np.isfinite(b.data))
        prof = d.block("plot-profile-axial-velocity-at-z", 0.0)
        assert prof is not None and prof.args[0] == 0.0 and prof.data.shape[0] >= 30


def test_deleted_blocks_are_excluded_by_default(fda_datasets) -> None:
    lab297 = next(d for d in fda_datasets if d.code == "297")
    assert lab297.wall_pressure() is None  # marked deleted- by the data provider
    deleted = lab297.block("plot-wall-distribution-pressure", include_deleted=True)
    assert deleted is not None and deleted.deleted and deleted.data.shape == (16, 2)


def test_lab_spread_brackets_each_lab(fda_datasets) -> None:
    z, lo, hi, n = vc.lab_spread(fda_datasets, "centreline")
    assert np.all(n >= 3) and np.all(lo <= hi)
    # the developed upstream pipe flow: centreline = 2 x mean velocity (Poiseuille);
    # labs agree with it within their spread +- 10 %
    u_mean_pipe = fda_datasets[0].flow_m3_s / (np.pi * (vc.FDA_PIPE_DIAMETER_M / 2) ** 2)
    i = int(np.argmin(np.abs(z + 0.088)))
    assert lo[i] * 0.9 <= 2 * u_mean_pipe <= hi[i] * 1.1


def test_parser_handles_lf_and_crlf_alike(tmp_path) -> None:
    body = (
        "dataset-code 42\nfluid-volumetric-flow-rate 1E-6\nfluid-density 1000\n"
        "fluid-viscosity 0.001\nplot-z-distribution-axial-velocity\n2\n"
        "-1.0E-002  1.0\n2.0E-002\t 2.0\ndeleted-plot-wall-distribution-pressure\n1\n0.0 5.0\n"
    )
    for eol in ("\n", "\r\n"):
        p = tmp_path / f"PIV_x_{len(eol)}.txt"
        p.write_bytes(body.replace("\n", eol).encode())
        d = vc.read_piv_file(p)
        assert d.code == "42"
        np.testing.assert_array_equal(d.centreline_velocity(), [[-0.01, 1.0], [0.02, 2.0]])
        assert d.wall_pressure() is None


def test_fda_geometry_dimensions() -> None:
    g = vc.fda_nozzle_geometry()
    assert vc.fda_cone_length_m() == pytest.approx(22.685e-3, abs=1e-6)  # LITERATURE.md
    assert g.step_indices() == [3]  # the sudden expansion at z = 0
    assert float(g.radius(-0.02)) == pytest.approx(0.002)
    assert float(g.radius(0.0, side="right")) == pytest.approx(0.006)
    assert vc.fda_flow_for_throat_reynolds(500) == pytest.approx(5.21e-6, rel=1e-3)


def test_varghese_geometry() -> None:
    d0 = 0.004
    g = vc.varghese_geometry(d0)
    x_min, r_min = g.min_radius()
    assert x_min == pytest.approx(0.0, abs=1e-12)
    assert (r_min / (d0 / 2)) ** 2 == pytest.approx(0.25, rel=1e-9)  # 75 % area reduction
    assert g.markers_m["lesion_start"] == pytest.approx(-d0)
    assert g.markers_m["lesion_end"] == pytest.approx(d0)
    assert g.x_end_m == pytest.approx(25 * d0)
