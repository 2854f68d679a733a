"""Every error path answers RFC 9457 problem+json naming the field (never a 500)."""

from __future__ import annotations

import pytest

from app.db import session_scope
from app.keys import revoke_key
from tests.api.helpers import example_case

PROBLEM = "application/problem+json"


def assert_problem(r, status: int) -> dict:
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith(PROBLEM)
    body = r.json()
    assert body["status"] == status and body["title"] and body["instance"]
    return body


@pytest.mark.parametrize(
    ("method", "path"),
    [
        ("get", "/v1/cases"),
        ("post", "/v1/cases"),
        ("get", "/v1/cases/abc"),
        ("get", "/v1/cases/abc/result"),
        ("get", "/v1/cases/abc/waveforms"),
        ("post", "/v1/cases/abc/cancel"),
    ],
)
def test_missing_key_is_401_on_every_case_endpoint(client, method, path):
    kwargs = {"json": example_case()} if path == "/v1/cases" and method == "post" else {}
    r = getattr(client, method)(path, **kwargs)
    body = assert_problem(r, 401)
    assert "X-API-Key" in body["detail"]
    assert r.headers["www-authenticate"] == "X-API-Key"


@pytest.mark.parametrize("token", ["nonsense", "cf_0000_secret", "cf__", ""])
def test_unknown_key_is_401(client, token):
    assert_problem(client.get("/v1/cases", headers={"X-API-Key": token}), 401)


def test_wrong_secret_and_revoked_key_are_401(client, settings, tenant_key):
    _, key_id, secret = tenant_key.split("_", 2)
    wrong = f"cf_{key_id}_{'x' * len(secret)}"
    assert_problem(client.get("/v1/cases", headers={"X-API-Key": wrong}), 401)
    assert client.get("/v1/cases", headers={"X-API-Key": tenant_key}).status_code == 200
    with session_scope(settings.database_url) as s:
        assert revoke_key(s, key_id)
    assert_problem(client.get("/v1/cases", headers={"X-API-Key": tenant_key}), 401)


def test_malformed_json_is_400(client, auth):
    r = client.post(
        "/v1/cases", content=b'{"lesion": {', headers={**auth, "Content-Type": "application/json"}
    )
    assert "not valid JSON" in assert_problem(r, 400)["detail"]


def field_error(r, status=422) -> dict:
    body = assert_problem(r, status)
    assert body["errors"], body
    return body["errors"][0]


def test_out_of_range_field_names_the_field_and_its_bound(client, auth):
    body = example_case()
    body["lesion"]["severity_percent"] = 150.0
    err = field_error(client.post("/v1/cases", json=body, headers=auth))
    assert err["field"] == "lesion.severity_percent"
    assert err["location"] == "body"
    assert err["bound"] == {"lt": 100.0}
    assert "100" in err["message"]

    body = example_case()
    body["patient"]["heart_rate_bpm"] = 20.0
    err = field_error(client.post("/v1/cases", json=body, headers=auth))
    assert err["field"] == "patient.heart_rate_bpm" and err["bound"] == {"ge": 35.0}


def test_unknown_field_is_rejected(client, auth):
    body = example_case()
    body["lesion"]["colour"] = "red"
    err = field_error(client.post("/v1/cases", json=body, headers=auth))
    assert err["field"] == "lesion.colour" and err["type"] == "extra_forbidden"
    top = example_case(priority="high")
    assert field_error(client.post("/v1/cases", json=top, headers=auth))["field"] == "priority"


def test_wrong_type_is_rejected_not_coerced(client, auth):
    body = example_case()
    body["lesion"]["severity_percent"] = "70"
    err = field_error(client.post("/v1/cases", json=body, headers=auth))
    assert err["field"] == "lesion.severity_percent" and err["type"] == "float_type"
    body = example_case(rheology={"model": "newtonian"})
    assert field_error(client.post("/v1/cases", json=body, headers=auth))["field"] == "rheology"


def test_missing_required_field_and_bad_enum(client, auth):
    err = field_error(client.post("/v1/cases", json={"patient": {}}, headers=auth))
    assert err["field"] == "lesion" and err["type"] == "missing"
    body = example_case()
    body["lesion"]["vessel"] = "aorta"
    assert (
        field_error(client.post("/v1/cases", json=body, headers=auth))["field"] == "lesion.vessel"
    )


def test_non_object_body_is_422(client, auth):
    assert_problem(client.post("/v1/cases", json=[1, 2], headers=auth), 422)


def test_cross_field_rule_names_its_model(client, auth):
    body = example_case()
    body["patient"] = {"systolic_pressure_mmhg": 100.0, "diastolic_pressure_mmhg": 95.0}
    err = field_error(client.post("/v1/cases", json=body, headers=auth))
    assert err["field"] == "patient" and "diastolic" in err["message"]


def test_query_parameter_out_of_range_names_the_parameter(client, auth):
    err = field_error(client.get("/v1/cases", params={"limit": 0}, headers=auth))
    assert err == {
        "field": "limit",
        "location": "query",
        "message": err["message"],
        "type": "greater_than_equal",
        "bound": {"ge": 1},
    }
    err = field_error(client.get("/v1/cases", params={"status": "done"}, headers=auth))
    assert err["field"] == "status"
    err = field_error(client.get("/v1/cases", params={"created_after": "yesterday"}, headers=auth))
    assert err["field"] == "created_after"


def test_unknown_route_and_method_are_problems(client, auth):
    assert_problem(client.get("/v1/nothing", headers=auth), 404)
    assert_problem(client.delete("/v1/cases", headers=auth), 405)


def test_network_check_error_is_422_naming_the_field(settings, enqueuer, auth):
    """Checks that need the network come from solver.pipeline.check_case."""
    from fastapi.testclient import TestClient

    from app.main import create_app
    from solver.pipeline import CaseInputError

    def checker(spec):
        raise CaseInputError("lesion.length_mm", "40 mm is longer than segment lad_proximal")

    with TestClient(create_app(settings, enqueuer, case_checker=checker)) as c:
        err = field_error(c.post("/v1/cases", json=example_case(), headers=auth))
    assert err["field"] == "lesion.length_mm" and "longer" in err["message"]
    assert enqueuer.sent == []  # nothing stored or queued


def test_real_network_check_rejects_a_lesion_longer_than_its_segment(client, auth, enqueuer):
    """The default app runs solver.pipeline.check_case against the real network."""
    from solver.pipeline.network_setup import base_network
    from solver.spec import CORONARY_SEGMENTS

    net = base_network()
    short = [(net.segment(n).length_m * 1e3, n) for n in CORONARY_SEGMENTS]
    seg_mm, vessel = min(short)
    # a fact of the default network, not a precondition to skip on (issue 15)
    assert seg_mm < 60.0, f"every coronary segment is >= 60 mm, the lesion cap (shortest {vessel})"
    body = example_case()
    body["lesion"].update(vessel=vessel, length_mm=min(60.0, seg_mm + 1.0), position_fraction=0.5)
    err = field_error(client.post("/v1/cases", json=body, headers=auth))
    assert err["field"] == "lesion.length_mm" and vessel in err["message"]
    assert enqueuer.sent == []
