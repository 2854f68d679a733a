"""Case checks that need the network: CaseInputError names the field (no solver run)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from cli.main import main
from solver.pipeline import CaseInputError, check_case
from solver.pipeline.network_setup import base_network
from solver.spec import CaseSpec


def _case(**lesion) -> CaseSpec:
    return CaseSpec.model_validate({"lesion": {"severity_percent": 50.0, **lesion}})


def test_lesion_longer_than_segment() -> None:
    seg_mm = base_network().segment("lad_proximal").length_m * 1e3
    too_long = min(60.0, seg_mm + 5.0)  # the schema caps lesions at 60 mm
    # a fact of the default network, not a precondition to skip on (issue 15)
    assert too_long > seg_mm, "the proximal LAD of the network is longer than any valid lesion"
    with pytest.raises(CaseInputError) as err:
        check_case(_case(length_mm=too_long))
    assert err.value.field == "lesion.length_mm"
    assert "lad_proximal" in err.value.message


def test_fitting_lesion_passes() -> None:
    check_case(_case(length_mm=10.0))


def test_every_schema_segment_is_in_the_network() -> None:
    from solver.spec import CORONARY_SEGMENTS

    for name in CORONARY_SEGMENTS:
        check_case(_case(vessel=name, length_mm=2.0))


def test_cardiac_output_with_pressure_inlet_rejected() -> None:
    case = CaseSpec.model_validate(
        {"lesion": {"severity_percent": 50.0}, "patient": {"cardiac_output_l_min": 5.0}}
    )
    with pytest.raises(CaseInputError) as err:
        check_case(case)
    assert err.value.field == "patient.cardiac_output_l_min"


def test_cli_reports_network_check_in_one_line(tmp_path: Path) -> None:
    p = tmp_path / "case.json"
    p.write_text(json.dumps({"lesion": {"severity_percent": 50.0, "length_mm": 60.0}}))
    res = CliRunner().invoke(main, ["estimate", str(p)])
    assert res.exit_code == 2
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: lesion.length_mm:")


def test_lesion_hanging_out_of_its_segment_is_rejected() -> None:
    with pytest.raises(CaseInputError) as err:
        check_case(_case(length_mm=10.0, position_fraction=0.0))
    assert err.value.field == "lesion.position_fraction"
    assert "lad_proximal" in err.value.message


def test_lesion_touching_the_segment_end_passes() -> None:
    seg_mm = base_network().segment("lad_proximal").length_m * 1e3
    check_case(_case(length_mm=10.0, position_fraction=1.0 - 5.0 / seg_mm))
