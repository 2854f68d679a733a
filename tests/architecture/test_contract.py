"""The result contract is defined once (solver.results, solver.vocabulary): the database
columns, the API schemas, the CSV layout, the spec's Literals and the stage outputs
follow it, and a change on one side alone fails here."""

from __future__ import annotations

import csv
import io
import json
import typing
from enum import StrEnum

import numpy as np
import pytest
from sqlalchemy import create_engine, inspect, select, text

from app.db import session_scope
from app.main import create_app
from app.migrate import downgrade, upgrade
from app.models import Base, Case, CaseResultRow, Tenant, WaveformRow
from app.result_store import read_indices, read_waveforms, write_result
from app.schemas import CaseResultPublic, CaseStatus, WaveformList
from solver import spec, vocabulary
from solver.pipeline.stages import AxisymStage, LesionStage, OneDStage, TwoWayStage
from solver.results import (
    INDEX_KEYS,
    WAVEFORM_CSV_COLUMNS,
    WAVEFORM_KEYS,
    WAVEFORM_SAMPLES,
    IndexSet,
    Waveform,
    waveforms_csv,
)
from tests.api.helpers import synthetic_result
from tests.pipeline.synthetic_stages import axisym_stage, oned_stage


def columns(model: type[Base]) -> set[str]:
    return {c.name for c in model.__table__.columns}


def test_index_rows_store_the_keys_as_columns_and_every_other_field_as_json() -> None:
    assert columns(CaseResultRow) == {"id", "case_id", "indices", *INDEX_KEYS}
    assert set(INDEX_KEYS) <= set(IndexSet.model_fields)


def test_waveform_columns_are_the_waveform_keys_plus_the_packed_samples() -> None:
    assert set(WAVEFORM_KEYS) | set(WAVEFORM_SAMPLES) == set(Waveform.model_fields)
    assert columns(WaveformRow) == {
        "id",
        "case_id",
        "n_samples",
        "t_s",
        "samples",
        *WAVEFORM_KEYS,
    }


def test_a_result_round_trips_through_the_database_unchanged(tmp_path) -> None:
    url = f"sqlite:///{tmp_path}/c.sqlite"
    upgrade(url)
    result = synthetic_result()
    with session_scope(url) as s:
        case_id = new_tenant_case(s)
        write_result(s, case_id, result)
    with session_scope(url) as s:
        indices = read_indices(s, case_id)
        waves = read_waveforms(s, case_id, {"quantity": "flow"})
    key = IndexSet.key
    assert sorted(indices, key=key) == sorted(result.indices, key=key)
    flows = [w for w in result.waveforms if w.quantity == "flow"]
    assert len(waves) == len(flows) > 0
    for got, want in zip(sorted(waves, key=str), sorted(flows, key=str), strict=True):
        assert got.model_dump(exclude={"t_s", "values"}) == want.model_dump(
            exclude={"t_s", "values"}
        )
        # float32 storage: 7 significant digits
        np.testing.assert_allclose(got.values, want.values, rtol=1e-6)


def new_tenant_case(session) -> str:
    tenant = Tenant(name="contract")
    session.add(tenant)
    session.flush()
    case = Case(
        tenant_id=tenant.id,
        inputs={},
        request_hash="0" * 64,
        solver_version=vocabulary.SOLVER_VERSION,
        task_ids={},
    )
    session.add(case)
    session.flush()
    return case.id


def test_the_api_serves_the_solver_models_themselves() -> None:
    """The response schemas embed the result models: no second definition to drift."""
    fields = CaseResultPublic.model_fields
    assert typing.get_args(fields["indices"].annotation) == (IndexSet,)
    assert typing.get_args(WaveformList.model_fields["waveforms"].annotation) == (Waveform,)
    assert CaseStatus.model_fields["status"].annotation is vocabulary.CaseState
    openapi = create_app().openapi()["components"]["schemas"]
    assert set(openapi["IndexSet"]["properties"]) == set(IndexSet.model_fields)
    assert set(openapi["CaseState"]["enum"]) == {s.value for s in vocabulary.CaseState}


def test_the_one_csv_layout_has_a_row_per_sample_and_the_waveform_keys() -> None:
    result = synthetic_result()
    rows = list(csv.DictReader(io.StringIO(waveforms_csv(result.waveforms))))
    assert tuple(rows[0]) == WAVEFORM_CSV_COLUMNS == (*WAVEFORM_KEYS, "t_s", "value")
    assert len(rows) == sum(len(w.t_s) for w in result.waveforms)
    first = result.waveforms[0]
    assert {k: rows[0][k] for k in WAVEFORM_KEYS} == first.model_dump(
        mode="json", include=set(WAVEFORM_KEYS)
    )
    assert float(rows[0]["value"]) == pytest.approx(first.values[0], rel=1e-6)


@pytest.mark.parametrize(
    ("literal", "enum"),
    [(spec.Fidelity, vocabulary.Fidelity), (spec.RheologyName, vocabulary.Rheology)],
)
def test_the_strict_spec_spells_exactly_the_vocabulary(literal, enum: type[StrEnum]) -> None:
    assert set(typing.get_args(literal)) == {m.value for m in enum}


def test_every_rheology_choice_of_the_spec_is_a_vocabulary_rheology() -> None:
    choices = typing.get_args(typing.get_args(spec.RheologyChoice)[0])
    models = {typing.get_args(c.model_fields["model"].annotation)[0] for c in choices}
    assert models == set(vocabulary.RHEOLOGY_NAMES)


def test_stage_names_derive_from_the_vocabulary() -> None:
    assert vocabulary.axisym_stage("casson") == "axisym:casson"
    assert vocabulary.axisym_stage_rheology("axisym:casson") == "casson"
    assert vocabulary.axisym_stage_rheology("lesion:casson") is None
    assert vocabulary.axisym_stage_rheology("oned") is None
    with pytest.raises(ValueError):
        vocabulary.axisym_stage("blood")


def test_every_waveform_quantity_has_its_unit() -> None:
    assert set(vocabulary.QUANTITY_UNITS) == set(vocabulary.WaveformQuantity)


@pytest.mark.parametrize("make", [oned_stage, lambda: axisym_stage("casson")])
def test_stage_outputs_round_trip_through_json(make) -> None:
    stage = make()
    back = type(stage).from_dict(json.loads(json.dumps(stage.to_dict())))
    assert back.to_dict() == stage.to_dict()


def test_the_2d_steps_round_trip_through_json() -> None:
    oned = oned_stage()
    lesion = LesionStage(
        rheology="newtonian",
        solved_m3_s=np.array([1e-6, 2e-6]),
        dp_ab_pa=np.array([100.0, 300.0]),
        dp_bo_pa=np.array([-10.0, -30.0]),
        wall_s=1.5,
        summary={"n_elements": 10},
    )
    two_way = TwoWayStage(rheology="newtonian", oned=oned, fit={"a": 1.0})
    for stage in (lesion, two_way):
        back = type(stage).from_dict(json.loads(json.dumps(stage.to_dict())))
        assert back.to_dict() == stage.to_dict()
    back = LesionStage.from_dict(json.loads(json.dumps(lesion.to_dict())))
    assert (
        isinstance(back.solved_m3_s, np.ndarray) and back.rheology is vocabulary.Rheology.NEWTONIAN
    )
    assert isinstance(TwoWayStage.from_dict(two_way.to_dict()).oned, OneDStage)
    assert isinstance(AxisymStage.from_dict(axisym_stage("casson").to_dict()), AxisymStage)


def test_migration_0002_moves_index_values_to_json_and_back(tmp_path) -> None:
    """Upgrade from 0001 with data keeps every value; downgrade restores the columns."""
    url = f"sqlite:///{tmp_path}/m.sqlite"
    upgrade(url, "0001")
    engine = create_engine(url)
    row = {
        "id": 1,
        "case_id": "c1",
        "condition": "hyperaemia",
        "rheology": "newtonian",
        "fidelity": "1d+2d",
        "ffr": 0.71,
        "ifr": None,
        "pd_pa": None,
        "dpr": None,
        "mean_pressure_drop_mmhg": 25.0,
        "peak_pressure_drop_mmhg": 60.0,
        "mean_pa_mmhg": 90.0,
        "mean_pd_mmhg": 65.0,
        "mean_flow_ml_s": 2.5,
        "classification": "significant",
    }
    with engine.begin() as conn:
        conn.exec_driver_sql(
            "INSERT INTO tenants (id, name, created_at) VALUES ('t1', 't', '2026-01-01')"
        )
        conn.exec_driver_sql(
            "INSERT INTO cases (id, tenant_id, status, stage, progress, inputs, request_hash,"
            " solver_version, task_ids, created_at, updated_at) VALUES ('c1', 't1',"
            " 'succeeded', 'done', 100, '{}', 'h', 'v', '{}', '2026-01-01', '2026-01-01')"
        )
        cols = ", ".join(row)
        marks = ", ".join(f":{k}" for k in row)
        conn.execute(
            text(f"INSERT INTO case_results ({cols}) VALUES ({marks})"),
            row,
        )
    upgrade(url)
    with session_scope(url) as s:
        (ix,) = read_indices(s, "c1")
        stored = s.scalar(select(CaseResultRow.indices))
    assert ix.model_dump(mode="json") == {
        k: v for k, v in row.items() if k not in ("id", "case_id")
    }
    assert set(stored) == set(IndexSet.model_fields) - set(INDEX_KEYS)
    downgrade(url, "0001")
    with engine.connect() as conn:
        back = dict(conn.exec_driver_sql("SELECT * FROM case_results").mappings().one())
        assert "indices" not in {c["name"] for c in inspect(conn).get_columns("case_results")}
    engine.dispose()
    assert back == row


def test_upgrading_through_a_batch_migration_keeps_the_child_rows(tmp_path) -> None:
    """SQLite alters `cases` by copying it to a new table; the children of the old
    table (stages, results) must not be cascade-deleted on the way (migrations/env.py
    turns the foreign keys off while migrating)."""
    url = f"sqlite:///{tmp_path}/b.sqlite"
    upgrade(url, "0002")
    engine = create_engine(url)
    with engine.begin() as conn:
        conn.exec_driver_sql(
            "INSERT INTO tenants (id, name, created_at) VALUES ('t1', 't', '2026-01-01')"
        )
        conn.exec_driver_sql(
            "INSERT INTO cases (id, tenant_id, status, stage, progress, inputs, request_hash,"
            " solver_version, task_ids, created_at, updated_at) VALUES ('c1', 't1',"
            " 'running', 'oned', 10, '{}', 'h', 'v', '{}', '2026-01-01', '2026-01-01')"
        )
        conn.exec_driver_sql(
            "INSERT INTO case_stages (case_id, name, progress, started_at)"
            " VALUES ('c1', 'oned', 10, '2026-01-01')"
        )
    upgrade(url)
    downgrade(url, "0002")
    upgrade(url)
    with engine.connect() as conn:
        assert conn.exec_driver_sql("SELECT count(*) FROM case_stages").scalar() == 1
        assert conn.exec_driver_sql("SELECT attempts FROM cases").scalar() == 0
        # and the foreign keys are enforced again on the service's connections
    with session_scope(url) as s:
        assert s.execute(text("PRAGMA foreign_keys")).scalar() == 1
    engine.dispose()
