"""Every path, query, header and cookie value validated (issue 10, item 7): UUID case
ids, bounded integers, no control characters; a 4xx naming the field, never a 500,
on SQLite and PostgreSQL. Then a property-based fuzz of every route with NUL bytes,
control characters and huge integers: 0 5xx on both databases."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.api.helpers import example_case
from tests.api.limits_fixtures import db_client, db_url, new_key  # noqa: F401
from tests.integration.conftest import pg_base_url, pg_url  # noqa: F401

CASE = "00000000-0000-4000-8000-000000000000"
HUGE = "9223372036854775808"  # 2**63: one past PostgreSQL's BIGINT


def problem(r, status: int = 422) -> dict:
    assert r.status_code == status, (r.status_code, r.text)
    assert r.headers["content-type"].startswith("application/problem+json")
    return r.json()


def fields(body: dict) -> set[tuple[str, str]]:
    return {(e["field"], e["location"]) for e in body.get("errors", [])}


@pytest.fixture
def key(db_url) -> dict[str, str]:  # noqa: F811
    return {"X-API-Key": new_key(db_url)}


@pytest.mark.parametrize(
    "path",
    [
        "/v1/cases/%00",
        "/v1/cases/%00/result",
        f"/v1/cases/{CASE}%00/waveforms",
        "/dashboard/cases/%00",
    ],
)
def test_nul_in_a_path_is_422(db_client, key, path):  # noqa: F811
    body = problem(db_client.get(path, headers=key))
    assert ("path", "path") in fields(body)
    assert "control characters" in body["detail"]


@pytest.mark.parametrize(
    "bad", ["not-a-uuid", "1", "x" * 40, "00000000-0000-4000-8000-00000000000g"]
)
@pytest.mark.parametrize("suffix", ["", "/result", "/waveforms"])
def test_case_id_must_be_a_uuid(db_client, key, bad, suffix):  # noqa: F811
    body = problem(db_client.get(f"/v1/cases/{bad}{suffix}", headers=key))
    assert ("case_id", "path") in fields(body)
    assert (
        problem(db_client.post(f"/v1/cases/{bad}/cancel", headers=key))["errors"][0]["field"]
        == "case_id"
    )


def test_a_uuid_in_another_spelling_finds_the_case(db_client, key):  # noqa: F811
    case_id = db_client.post("/v1/cases", json=example_case(fidelity="1d"), headers=key).json()[
        "id"
    ]
    assert db_client.get(f"/v1/cases/{case_id.upper()}", headers=key).json()["id"] == case_id
    assert db_client.get(f"/v1/cases/{CASE}", headers=key).status_code == 404


@pytest.mark.parametrize(
    ("query", "field"),
    [
        ("quantity=%00", "quantity"),
        ("location=lesion%00", "location"),
        ("format=%01csv", "format"),
    ],
)
def test_control_characters_in_a_query_are_422_naming_it(db_client, key, query, field):  # noqa: F811
    body = problem(db_client.get(f"/v1/cases/{CASE}/waveforms?{query}", headers=key))
    assert (field, "query") in fields(body)


@pytest.mark.parametrize(
    ("url", "field"),
    [
        (f"/v1/cases?offset={HUGE}", "offset"),
        ("/v1/cases?offset=-1", "offset"),
        ("/v1/cases?offset=1000001", "offset"),
        (f"/v1/cases?limit={HUGE}", "limit"),
        ("/v1/cases?limit=0", "limit"),
        ("/v1/cases?status=%00", "status"),
        ("/v1/cases?created_after=%00", "created_after"),
        ("/v1/cases?created_after=99999-01-01", "created_after"),
    ],
)
def test_list_parameters_are_bounded(db_client, key, url, field):  # noqa: F811
    body = problem(db_client.get(url, headers=key))
    assert field in {f for f, _ in fields(body)}, body


def test_offset_at_its_bound_is_served(db_client, key):  # noqa: F811
    r = db_client.get("/v1/cases?offset=1000000", headers=key)
    assert r.status_code == 200 and r.json()["items"] == []


@pytest.mark.parametrize(
    ("query", "field"),
    [(f"offset={HUGE}", "offset"), ("offset=-1", "offset"), ("status=%00", "status")],
)
def test_dashboard_query_is_bounded(db_client, query, field):  # noqa: F811
    body = problem(db_client.get(f"/dashboard?{query}", follow_redirects=False))
    assert field in {f for f, _ in fields(body)}


def test_control_characters_in_a_cookie_are_422(db_client):  # noqa: F811
    for cookie in ('coroflow_session="\\000"', 'coroflow_key="abc\\001"'):
        r = db_client.get("/dashboard", headers={"Cookie": cookie}, follow_redirects=False)
        body = problem(r)
        assert any(loc == "cookie" for _, loc in fields(body)), body


def test_control_characters_in_key_headers_are_422(db_client, key):  # noqa: F811
    body = problem(
        db_client.post(
            "/v1/cases",
            json=example_case(fidelity="1d"),
            headers={**key, "Idempotency-Key": "order\x014711"},
        )
    )
    assert ("Idempotency-Key", "header") in fields(body)
    body = problem(db_client.get("/v1/cases", headers={"X-API-Key": "abc\x7f"}))
    assert ("X-API-Key", "header") in fields(body)


def test_a_1d_case_asking_for_other_rheologies_is_422_naming_rheology(db_client, key):  # noqa: F811
    case = example_case(fidelity="1d", rheology=[{"model": "newtonian"}, {"model": "casson"}])
    body = problem(db_client.post("/v1/cases", json=case, headers=key))
    assert fields(body) == {("rheology", "body")}
    message = body["errors"][0]["message"]
    assert "casson" in message and "1d+2d" in message and '{"model": "newtonian"}' in message
    ok = example_case(fidelity="1d+2d", rheology=[{"model": "newtonian"}, {"model": "casson"}])
    assert db_client.post("/v1/cases", json=ok, headers=key).status_code == 202


# --- property-based: every route, hostile values, 0 5xx --------------------------------

HOSTILE_TEXT = st.one_of(
    st.text(alphabet=st.characters(codec="utf-8"), max_size=40),
    st.sampled_from(
        ["\x00", "a\x00b", "%00", "\x7f", "\r\n", "'; DROP TABLE cases; --", "é" * 300]
    ),
)
HOSTILE_INT = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([2**63, 2**63 - 1, 2**64, -(2**63) - 1, 10**30]),
).map(str)
VALUE = st.one_of(HOSTILE_TEXT, HOSTILE_INT)

ROUTES = [
    ("GET", "/v1/cases"),
    ("POST", "/v1/cases"),
    ("GET", "/v1/cases/{id}"),
    ("GET", "/v1/cases/{id}/result"),
    ("GET", "/v1/cases/{id}/waveforms"),
    ("POST", "/v1/cases/{id}/cancel"),
    ("GET", "/dashboard"),
    ("GET", "/dashboard/cases/{id}"),
    ("GET", "/dashboard/login"),
    ("POST", "/dashboard/login"),
    ("GET", "/healthz"),
    ("GET", "/docs"),
]
PARAMS = [
    "offset",
    "limit",
    "status",
    "quantity",
    "location",
    "condition",
    "rheology",
    "fidelity",
    "format",
    "created_after",
    "created_before",
]


@settings(
    max_examples=100,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(
    route=st.sampled_from(ROUTES),
    case_id=st.one_of(VALUE, st.just(CASE)),
    query=st.dictionaries(st.sampled_from(PARAMS), VALUE, max_size=3),
    cookie=st.one_of(st.none(), VALUE),
    form=st.one_of(st.none(), VALUE),
)
def test_fuzz_every_route_never_5xx(db_client, key, route, case_id, query, cookie, form):  # noqa: F811
    from urllib.parse import quote

    method, template = route
    path = template.replace("{id}", quote(case_id, safe=""))
    headers = dict(key)
    if cookie is not None:
        escaped = "".join(f"\\{ord(c):03o}" if ord(c) < 32 or ord(c) == 127 else c for c in cookie)
        headers["Cookie"] = f'coroflow_session="{escaped.replace(chr(34), "")}"'
    kwargs = {}
    if method == "POST" and template == "/dashboard/login" and form is not None:
        kwargs["content"] = f"api_key={quote(form)}".encode()
        headers["Content-Type"] = "application/x-www-form-urlencoded"
        headers["Origin"] = "http://testserver"
    elif method == "POST" and template == "/v1/cases":
        kwargs["json"] = example_case(fidelity="1d")
        if form is not None:
            headers["Idempotency-Key"] = "".join(c for c in form if c.isprintable())[:200] or "k"
    raw = {k: v.encode("utf-8") for k, v in headers.items()}  # any byte a client may send
    r = db_client.request(method, path, params=query, headers=raw, follow_redirects=False, **kwargs)
    assert r.status_code < 500, (method, path, query, cookie, form, r.status_code, r.text[:300])


def test_the_cli_reports_the_rheology_error_too(tmp_path):
    import json

    from click.testing import CliRunner

    from cli.main import main

    case = example_case(fidelity="1d", rheology=[{"model": "casson"}])
    path = tmp_path / "case.json"
    path.write_text(json.dumps(case))
    result = CliRunner().invoke(main, ["estimate", str(path)])
    assert result.exit_code == 2
    line = result.output.strip().splitlines()[-1]
    assert line.startswith("error: rheology: fidelity '1d' runs the Newtonian 1D model only")
    assert "1d+2d" in line
