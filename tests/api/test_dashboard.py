"""The dashboard: API-key login (a server-side session in an HttpOnly cookie), the
tenant's cases, one case's indices and inline-SVG waveform plots; other tenants' cases
stay invisible. Sessions, Origin checks and hostile inputs: test_dashboard_sessions.py."""

from __future__ import annotations

import re

from app.db import session_scope
from app.keys import create_key
from tests.api.helpers import complete_case, example_case

ORIGIN = {"Origin": "http://testserver"}  # the TestClient's own origin


def login(client, token):
    return client.post(
        "/dashboard/login",
        content=f"api_key={token}",
        headers={"Content-Type": "application/x-www-form-urlencoded", **ORIGIN},
        follow_redirects=False,
    )


def csrf_of(page: str) -> str:
    return re.search(r'name="csrf" value="([0-9a-f]+)"', page).group(1)


def test_pages_need_a_login(client):
    for path in ("/dashboard", "/dashboard/cases/x"):
        r = client.get(path, follow_redirects=False)
        assert r.status_code == 303 and r.headers["location"] == "/dashboard/login"
    assert "<form" in client.get("/dashboard/login").text


def test_bad_key_is_refused(client):
    r = login(client, "cf_nope_nope")
    assert r.status_code == 401 and "Unknown or revoked" in r.text
    assert "set-cookie" not in r.headers


def test_login_lists_cases_and_shows_indices_and_svg_plots(client, auth, tenant_key, settings):
    case_id = client.post("/v1/cases", json=example_case(), headers=auth).json()["id"]
    complete_case(settings.database_url, case_id)
    r = login(client, tenant_key)
    assert r.status_code == 303
    cookie = r.headers["set-cookie"].lower()
    assert "httponly" in cookie and "samesite=strict" in cookie and "path=/dashboard" in cookie
    listing = client.get("/dashboard")
    assert listing.status_code == 200 and case_id[:8] in listing.text
    page = client.get(f"/dashboard/cases/{case_id}")
    assert page.status_code == 200
    assert "0.750" in page.text  # the stored FFR, formatted
    assert page.text.count("<svg") == 4  # pressure: 2 conditions x 2 fidelities
    assert "<script" not in page.text and "http://" not in page.text.replace(
        'xmlns="http://www.w3.org/2000/svg"', ""
    )  # no scripts, no CDN


def test_other_tenants_case_is_not_shown_and_names_are_escaped(client, auth, settings):
    case_id = client.post("/v1/cases", json=example_case(), headers=auth).json()["id"]
    with session_scope(settings.database_url) as s:
        evil = create_key(s, "<script>alert(1)</script>").token
    login(client, evil)
    page = client.get(f"/dashboard/cases/{case_id}")
    assert page.status_code == 404
    listing = client.get("/dashboard")
    assert "<script>alert(1)</script>" not in listing.text
    assert "&lt;script&gt;" in listing.text
    out = client.post(
        "/dashboard/logout",
        data={"csrf": csrf_of(listing.text)},
        headers=ORIGIN,
        follow_redirects=False,
    )
    assert out.status_code == 303
    client.cookies.clear()
    assert client.get("/dashboard", follow_redirects=False).status_code == 303
