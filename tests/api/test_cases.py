"""Contract tests of /v1/cases over HTTP (httpx via TestClient) against the ASGI app."""

from __future__ import annotations

import csv
import io
from datetime import UTC, datetime, timedelta

from sqlalchemy import select

from app.cases import requeue_stale
from app.db import session_scope
from app.models import Case, WaveformRow, WorkerRow
from tests.api.helpers import complete_case, example_case


def submit(client, auth, body=None, **headers):
    return client.post("/v1/cases", json=body or example_case(), headers={**auth, **headers})


def test_submit_answers_202_with_location_and_the_case_is_stored_before_it_is_queued(
    client, auth, enqueuer, settings
):
    seen_in_db: list[bool] = []
    original = enqueuer.enqueue

    def enqueue_and_look(case_id, plan):
        with session_scope(settings.database_url) as s:
            seen_in_db.append(s.get(Case, case_id) is not None)
        original(case_id, plan)

    enqueuer.enqueue = enqueue_and_look
    r = submit(client, auth)
    assert r.status_code == 202
    body = r.json()
    assert r.headers["location"] == f"/v1/cases/{body['id']}"
    assert body["status"] == "queued" and body["progress_percent"] == 0.0
    assert body["rheology"] == ["newtonian"] and body["fidelity"] == "1d+2d"
    # the dispatcher sends it after the commit, outside the request
    case_id, plan = enqueuer.wait_sent(1)[0]
    assert seen_in_db == [True]
    # only the case id (and the planned task ids) cross to the broker
    assert case_id == body["id"]
    assert set(plan) == {"oned", "axisym:newtonian", "finalize"}
    got = client.get(r.headers["location"], headers=auth)
    assert got.status_code == 200 and got.json()["id"] == body["id"]


def test_fan_out_plan_has_one_2d_task_per_rheology_and_none_for_1d(client, auth, enqueuer):
    rheo = [{"model": "newtonian"}, {"model": "casson"}, {"model": "carreau_yasuda"}]
    submit(client, auth, example_case(rheology=rheo))
    submit(client, auth, example_case(fidelity="1d"))
    enqueuer.wait_sent(2)
    plan_2d, plan_1d = enqueuer.sent[0][1], enqueuer.sent[1][1]
    assert sorted(k for k in plan_2d if k.startswith("axisym:")) == [
        "axisym:carreau_yasuda",
        "axisym:casson",
        "axisym:newtonian",
    ]
    assert set(plan_1d) == {"oned", "finalize"}


def test_enqueue_failure_keeps_the_case_queued_and_the_sweep_sends_it(
    client, auth, enqueuer, settings
):
    enqueuer.fail = True
    r = submit(client, auth)
    assert r.status_code == 202
    case_id = r.json()["id"]
    with session_scope(settings.database_url) as s:
        case = s.get(Case, case_id)
        assert case.status == "queued" and case.enqueued_at is None
        old_plan = dict(case.task_ids)
    enqueuer.fail = False
    with session_scope(settings.database_url) as s:
        n = requeue_stale(s, enqueuer, older_than_s=3600, grace_s=0)
    assert n >= 1
    sent = dict(enqueuer.sent)
    assert case_id in sent
    assert set(sent[case_id].values()).isdisjoint(old_plan.values())  # fresh task ids
    with session_scope(settings.database_url) as s:
        case = s.get(Case, case_id)
        assert case.enqueued_at is not None and case.task_ids == sent[case_id]


def test_idempotency_key_same_body_same_case_other_body_422(client, auth, other_key):
    first = submit(client, auth, **{"Idempotency-Key": "req-1"})
    again = submit(client, auth, **{"Idempotency-Key": "req-1"})
    assert first.status_code == again.status_code == 202
    assert again.json()["id"] == first.json()["id"]
    assert again.headers.get("idempotent-replayed") == "true"
    changed = example_case()
    changed["lesion"]["severity_percent"] = 50.0
    clash = submit(client, auth, changed, **{"Idempotency-Key": "req-1"})
    assert clash.status_code == 422
    assert clash.headers["content-type"].startswith("application/problem+json")
    assert clash.json()["errors"][0]["field"] == "Idempotency-Key"
    # keys are per tenant
    other = submit(client, {"X-API-Key": other_key}, **{"Idempotency-Key": "req-1"})
    assert other.status_code == 202 and other.json()["id"] != first.json()["id"]


def test_list_is_paginated_and_filtered_by_status_and_creation_time(client, auth, settings):
    ids = [submit(client, auth).json()["id"] for _ in range(3)]
    page1 = client.get("/v1/cases", params={"limit": 2}, headers=auth).json()
    assert page1["total"] == 3 and len(page1["items"]) == 2 and page1["next"]
    page2 = client.get(page1["next"], headers=auth).json()
    assert len(page2["items"]) == 1 and page2["next"] is None
    assert {c["id"] for c in page1["items"] + page2["items"]} == set(ids)

    complete_case(settings.database_url, ids[0])
    done = client.get("/v1/cases", params={"status": "succeeded"}, headers=auth).json()
    assert [c["id"] for c in done["items"]] == [ids[0]]
    queued = client.get("/v1/cases", params={"status": "queued"}, headers=auth).json()
    assert queued["total"] == 2

    future = (datetime.now(UTC) + timedelta(hours=1)).isoformat()
    past = (datetime.now(UTC) - timedelta(hours=1)).isoformat()
    assert (
        client.get("/v1/cases", params={"created_after": future}, headers=auth).json()["total"] == 0
    )
    assert (
        client.get("/v1/cases", params={"created_after": past}, headers=auth).json()["total"] == 3
    )
    assert (
        client.get("/v1/cases", params={"created_before": past}, headers=auth).json()["total"] == 0
    )
    # a non-UTC offset is compared in UTC
    plus2 = (datetime.now(UTC) + timedelta(minutes=30)).astimezone(
        __import__("datetime").timezone(timedelta(hours=2))
    )
    assert (
        client.get("/v1/cases", params={"created_before": plus2.isoformat()}, headers=auth).json()[
            "total"
        ]
        == 3
    )


def test_another_tenants_case_is_a_404(client, auth, other_key):
    case_id = submit(client, auth).json()["id"]
    other = {"X-API-Key": other_key}
    for path in ("", "/result", "/waveforms"):
        r = client.get(f"/v1/cases/{case_id}{path}", headers=other)
        assert r.status_code == 404, path
        assert r.headers["content-type"].startswith("application/problem+json")
    assert client.post(f"/v1/cases/{case_id}/cancel", headers=other).status_code == 404
    assert client.get("/v1/cases", headers=other).json()["total"] == 0


def test_unknown_case_is_a_404_problem(client, auth):
    r = client.get("/v1/cases/00000000-0000-0000-0000-000000000000", headers=auth)
    assert r.status_code == 404
    assert r.json()["status"] == 404 and r.json()["title"] == "Not Found"


def test_cancel_marks_cancelled_revokes_tasks_and_a_second_cancel_is_409(client, auth, enqueuer):
    r = submit(client, auth)
    case_id = r.json()["id"]
    plan = enqueuer.wait_sent(1)[0][1]
    c = client.post(f"/v1/cases/{case_id}/cancel", headers=auth)
    assert c.status_code == 200 and c.json()["status"] == "cancelled"
    assert sorted(enqueuer.revoked[0]) == sorted(plan.values())
    again = client.post(f"/v1/cases/{case_id}/cancel", headers=auth)
    assert again.status_code == 409
    assert again.headers["content-type"].startswith("application/problem+json")


def test_result_is_409_until_succeeded_then_lists_indices_per_rheology_and_fidelity(
    client, auth, settings
):
    case_id = submit(client, auth).json()["id"]
    early = client.get(f"/v1/cases/{case_id}/result", headers=auth)
    assert early.status_code == 409 and "queued" in early.json()["detail"]
    stored = complete_case(settings.database_url, case_id)
    status = client.get(f"/v1/cases/{case_id}", headers=auth).json()
    assert status["status"] == "succeeded" and status["progress_percent"] == 100.0
    res = client.get(f"/v1/cases/{case_id}/result", headers=auth)
    assert res.status_code == 200
    got = res.json()
    assert len(got["indices"]) == len(stored.indices)
    key = lambda ix: (ix["condition"], ix["rheology"], ix["fidelity"])  # noqa: E731
    want = {key(ix.model_dump()): ix.model_dump() for ix in stored.indices}
    for ix in got["indices"]:
        assert ix == want[key(ix)]
    assert got["warnings"] == stored.warnings and got["statistics"] == stored.statistics


def test_waveforms_are_stored_as_float32_and_served_as_json_and_csv(client, auth, settings):
    case_id = submit(client, auth).json()["id"]
    stored = complete_case(settings.database_url, case_id)
    with session_scope(settings.database_url) as s:
        row = s.scalars(select(WaveformRow).where(WaveformRow.case_id == case_id)).first()
        assert len(row.samples) == 4 * row.n_samples  # float32: 4 bytes a sample

    r = client.get(
        f"/v1/cases/{case_id}/waveforms",
        params={"quantity": "pressure", "condition": "hyperaemia", "location": "lesion_distal"},
        headers=auth,
    )
    assert r.status_code == 200
    waves = r.json()["waveforms"]
    assert {(w["fidelity"], w["location"], w["quantity"]) for w in waves} == {
        ("1d", "lesion_distal", "pressure"),
        ("1d+2d", "lesion_distal", "pressure"),
    }
    ref = next(
        w
        for w in stored.waveforms
        if (w.condition, w.fidelity, w.location, w.quantity)
        == ("hyperaemia", "1d", "lesion_distal", "pressure")
    )
    got = next(w for w in waves if w["fidelity"] == "1d")
    # float32 keeps ~7 significant digits: 1e-6 relative is the storage tolerance
    assert all(abs(a - b) <= 1e-6 * abs(b) for a, b in zip(got["values"], ref.values, strict=True))

    flows = client.get(f"/v1/cases/{case_id}/waveforms", params={"quantity": "flow"}, headers=auth)
    assert {w["unit"] for w in flows.json()["waveforms"]} == {"ml/s"}

    as_csv = client.get(
        f"/v1/cases/{case_id}/waveforms",
        params={"format": "csv", "rheology": "newtonian"},
        headers=auth,
    )
    assert as_csv.headers["content-type"].startswith("text/csv")
    rows = list(csv.DictReader(io.StringIO(as_csv.text)))
    assert len(rows) == sum(len(w.t_s) for w in stored.waveforms)
    via_accept = client.get(
        f"/v1/cases/{case_id}/waveforms", headers={**auth, "Accept": "text/csv"}
    )
    assert via_accept.headers["content-type"].startswith("text/csv")
    assert via_accept.text == as_csv.text


def test_healthz_and_readyz(client, enqueuer, settings):
    assert client.get("/healthz").json() == {"status": "ok", "checks": {}}
    with session_scope(settings.database_url) as s:  # a live worker (worker/registry.py)
        s.merge(WorkerRow(id="test:1", hostname="test", pid=1, queues=["coroflow"]))
    ready = client.get("/readyz")
    assert ready.status_code == 200
    assert ready.json()["checks"] == {"database": "ok", "broker": "ok", "worker": "ok"}
    enqueuer.down = True
    down = client.get("/readyz")
    assert down.status_code == 503
    assert down.headers["content-type"].startswith("application/problem+json")
    assert "broker" in down.json()["detail"]


def test_extreme_creation_time_filters_are_clamped_not_500(client, auth):
    submit(client, auth)
    early = {"created_after": "0001-01-01T00:00:00+05:00"}
    late = {"created_before": "9999-12-31T23:59:59-05:00"}
    assert client.get("/v1/cases", params=early, headers=auth).json()["total"] == 1
    assert client.get("/v1/cases", params=late, headers=auth).json()["total"] == 1
