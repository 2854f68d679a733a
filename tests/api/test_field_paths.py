"""A bad field is spelled the same way by the API (422 problem+json) and the CLI's case
reader: one formatter, solver.field_paths."""

from __future__ import annotations

import pytest

from solver.field_paths import field_path
from solver.pipeline.case_io import CaseFileError, parse_case
from solver.spec import EXAMPLE_CASE


@pytest.mark.parametrize(
    ("change", "path"),
    [
        (
            {"rheology": [{"model": "casson", "parameters": {"yield_stress_pa": -1.0}}]},
            "rheology[0].parameters.yield_stress_pa",
        ),
        (
            {"lesion": {**EXAMPLE_CASE["lesion"], "severity_percent": 120.0}},
            "lesion.severity_percent",
        ),
    ],
)
def test_api_and_cli_name_a_bad_field_alike(client, auth, change, path) -> None:
    body = {**EXAMPLE_CASE, **change}
    r = client.post("/v1/cases", json=body, headers=auth)
    assert r.status_code == 422
    assert [e["field"] for e in r.json()["errors"]] == [path]
    with pytest.raises(CaseFileError) as err:
        parse_case(body)
    assert str(err.value).startswith(f"{path}: ")


def test_field_path_drops_only_the_union_tag_after_a_list_position() -> None:
    assert field_path(("rheology", 1, "power_law", "parameters", "n")) == "rheology[1].parameters.n"
    assert field_path(("lesion", "casson")) == "lesion.casson"  # not after an index: kept
    assert field_path(()) == "case"
    assert field_path((), root="query") == "query"
