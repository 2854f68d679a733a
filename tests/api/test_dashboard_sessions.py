"""Server-side dashboard sessions (app/sessions.py): the cookie holds an opaque token,
never the key, and the database only its hash; sessions expire (idle, absolute),
rotate, die at logout (a CSRF- and Origin-checked POST) and with their API key; login
and logout refuse cross-origin POSTs; hostile form bodies and cookies give a 4xx or
the login page, never a 500, on SQLite and (marked integration) PostgreSQL."""

from __future__ import annotations

import hashlib
import re
import uuid
from collections.abc import Iterator
from datetime import timedelta
from pathlib import Path
from urllib.parse import quote

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from app import sessions
from app.db import as_utc, session_scope
from app.keys import create_key, revoke_key
from app.main import create_app
from app.migrate import upgrade
from app.models import ApiKey, DashboardSession, utcnow
from app.settings import Settings
from tests.api.conftest import issue_key
from tests.integration.conftest import pg_base_url, private_schema  # noqa: F401

ORIGIN = "http://testserver"
FORM = {"Content-Type": "application/x-www-form-urlencoded"}
COOKIE = "coroflow_session"


def login(client: TestClient, key: str, headers: dict[str, str] | None = None, **kw):
    return client.post(
        "/dashboard/login",
        content=f"api_key={quote(key)}",
        headers={**FORM, "Origin": ORIGIN, **(headers or {})},
        follow_redirects=False,
        **kw,
    )


def token_of(response) -> str:
    match = re.search(COOKIE + r"=([^;]+)", response.headers.get("set-cookie", ""))
    assert match, response.headers.get("set-cookie")
    return match.group(1)


def page(client: TestClient, token: str, path: str = "/dashboard"):
    """A dashboard page with exactly this cookie (nothing from the client's jar)."""
    client.cookies.clear()
    return client.get(path, headers={"Cookie": f"{COOKIE}={token}"}, follow_redirects=False)


def csrf_of(html: str) -> str:
    return re.search(r'name="csrf" value="([0-9a-f]+)"', html).group(1)


def logout(client: TestClient, token: str, csrf: str | None, origin: str | None = ORIGIN):
    client.cookies.clear()
    headers = {**FORM, "Cookie": f"{COOKIE}={token}"}
    if origin is not None:
        headers["Origin"] = origin
    body = f"csrf={csrf}" if csrf is not None else ""
    return client.post("/dashboard/logout", content=body, headers=headers, follow_redirects=False)


def row_of(db_url: str, token: str) -> DashboardSession | None:
    with session_scope(db_url) as s:
        row = s.get(DashboardSession, hashlib.sha256(token.encode()).hexdigest())
        if row is not None:
            s.expunge(row)
        return row


def age(db_url: str, token: str, **delta: float) -> None:
    """Move a session's clocks into the past (time travel, database side)."""
    sid = hashlib.sha256(token.encode()).hexdigest()
    with session_scope(db_url) as s:
        row = s.get(DashboardSession, sid)
        assert row is not None
        for column, seconds in delta.items():
            setattr(row, column, getattr(row, column) - timedelta(seconds=seconds))


def app_with(settings: Settings, enqueuer, **changes) -> TestClient:
    return TestClient(
        create_app(settings.model_copy(update=changes), enqueuer), raise_server_exceptions=False
    )


# --- the cookie and the stored session ------------------------------------------------


def test_cookie_holds_an_opaque_token_not_the_key_and_the_db_only_its_hash(
    client, tenant_key, settings
):
    r = login(client, tenant_key)
    assert r.status_code == 303 and r.headers["location"] == "/dashboard"
    cookie = r.headers["set-cookie"]
    token = token_of(r)
    assert tenant_key not in cookie and tenant_key.split("_", 2)[2] not in cookie
    assert re.fullmatch(r"cfs_[A-Za-z0-9_-]{43}", token)
    low = cookie.lower()
    assert "httponly" in low and "samesite=strict" in low and "path=/dashboard" in low
    assert "secure" not in low  # COROFLOW_SECURE_COOKIES is off here
    row = row_of(settings.database_url, token)
    assert row is not None and row.id == hashlib.sha256(token.encode()).hexdigest()
    assert row.revoked_at is None and row.api_key_id == tenant_key.split("_")[1]
    # nothing in the database file (and its WAL) holds the token or the key in clear
    db_file = Path(settings.database_url.removeprefix("sqlite:///"))
    stored = b"".join(
        p.read_bytes() for p in (db_file, db_file.with_name(db_file.name + "-wal")) if p.exists()
    )
    assert token.encode() not in stored and tenant_key.encode() not in stored
    assert row.id.encode() in stored  # the check does see the session's row
    # the session works, and the page never echoes the token
    listing = page(client, token)
    assert listing.status_code == 200 and token not in listing.text
    assert tenant_key not in listing.text


def test_secure_cookie_when_configured(settings, enqueuer, tenant_key):
    with app_with(settings, enqueuer, secure_cookies=True) as c:
        r = login(c, tenant_key)
        assert r.status_code == 303 and "secure" in r.headers["set-cookie"].lower()


def test_login_clears_the_legacy_key_cookie_and_revokes_the_previous_session(
    client, tenant_key, settings
):
    first = token_of(login(client, tenant_key))
    client.cookies.clear()
    r = login(client, tenant_key, headers={"Cookie": f"{COOKIE}={first}; coroflow_key=x"})
    second = token_of(r)
    assert second != first
    assert 'coroflow_key=""' in r.headers["set-cookie"]  # the old raw-key cookie deleted
    assert page(client, first).status_code == 303
    assert page(client, second).status_code == 200


# --- revocation, logout and CSRF ------------------------------------------------------


def test_a_revoked_keys_session_is_refused(client, settings):
    with session_scope(settings.database_url) as s:
        issued = create_key(s, f"revoked-{uuid.uuid4().hex[:8]}")
    token = token_of(login(client, issued.token))
    assert page(client, token).status_code == 200
    with session_scope(settings.database_url) as s:
        assert revoke_key(s, issued.key_id)
    r = page(client, token)
    assert r.status_code == 303 and r.headers["location"] == "/dashboard/login"
    assert page(client, token, "/dashboard/cases/x").status_code == 303


def test_logout_revokes_and_the_token_is_refused_afterwards(client, tenant_key, settings):
    token = token_of(login(client, tenant_key))
    csrf = csrf_of(page(client, token).text)
    out = logout(client, token, csrf)
    assert out.status_code == 303 and out.headers["location"] == "/dashboard/login"
    assert re.search(COOKIE + r'=""', out.headers["set-cookie"])  # cookie cleared
    row = row_of(settings.database_url, token)
    assert row is not None and row.revoked_at is not None
    # replaying the old cookie (e.g. copied before logout) gets nothing
    assert page(client, token).status_code == 303
    assert logout(client, token, csrf).status_code == 303  # nothing left to revoke


@pytest.mark.parametrize("csrf", [None, "", "0" * 64, "not-hex\x00"])
def test_logout_needs_the_pages_csrf_token(client, tenant_key, csrf):
    token = token_of(login(client, tenant_key))
    r = logout(client, token, quote(csrf) if csrf is not None else None)
    assert r.status_code == 403 and "form token" in r.text
    assert page(client, token).status_code == 200  # still logged in


def test_logout_from_another_origin_is_refused(client, tenant_key):
    token = token_of(login(client, tenant_key))
    csrf = csrf_of(page(client, token).text)
    r = logout(client, token, csrf, origin="https://evil.example")
    assert r.status_code == 403
    assert page(client, token).status_code == 200


# --- expiry and rotation --------------------------------------------------------------


def test_idle_session_expires(client, tenant_key, settings):
    token = token_of(login(client, tenant_key))
    age(settings.database_url, token, last_seen_at=settings.dashboard_idle_timeout_s + 1)
    assert page(client, token).status_code == 303


def test_use_keeps_a_session_alive_within_the_idle_timeout(client, tenant_key, settings):
    token = token_of(login(client, tenant_key))
    age(settings.database_url, token, last_seen_at=settings.dashboard_idle_timeout_s - 60)
    assert page(client, token).status_code == 200
    row = row_of(settings.database_url, token)
    assert utcnow() - as_utc(row.last_seen_at) < timedelta(seconds=30)  # use recorded


def test_absolute_timeout_whatever_the_use(client, tenant_key, settings):
    token = token_of(login(client, tenant_key))
    age(settings.database_url, token, expires_at=settings.dashboard_absolute_timeout_s)
    assert page(client, token).status_code == 303


def test_an_old_session_rotates_and_the_old_token_dies(client, tenant_key, settings):
    token = token_of(login(client, tenant_key))
    before = row_of(settings.database_url, token)
    age(settings.database_url, token, created_at=settings.dashboard_rotate_after_s + 1)
    r = page(client, token)
    assert r.status_code == 200
    new = token_of(r)
    assert new != token and "httponly" in r.headers["set-cookie"].lower()
    assert page(client, token).status_code == 303  # the old one is revoked
    assert page(client, new).status_code == 200
    after = row_of(settings.database_url, new)
    assert after.expires_at == before.expires_at  # rotation never extends the session
    # the rotated page's logout form carries the new session's token
    assert csrf_of(r.text) == sessions.csrf_token(after.id)


def test_resolve_timeouts_in_process(settings):
    """The same rules on the module's own clock argument."""
    with session_scope(settings.database_url) as s:
        issued = create_key(s, f"clock-{uuid.uuid4().hex[:8]}")
    with session_scope(settings.database_url) as s:
        key = s.get(ApiKey, issued.key_id)
        t0 = utcnow()
        token, active = sessions.create(s, settings, key.tenant_id, key.id, now=t0)
        idle = settings.dashboard_idle_timeout_s
        step = timedelta(seconds=idle - 5)
        # used every idle-5 s: alive until the absolute deadline, rotated on the way
        now, live = t0, token
        while now + step < active.expires_at:
            now += step
            got = sessions.resolve(s, settings, live, now=now)
            assert got is not None, now - t0
            live = got.new_token or live
        assert sessions.resolve(s, settings, live, now=active.expires_at) is None
        assert sessions.resolve(s, settings, token, now=t0 + step) is None  # rotated away


# --- Origin checks -------------------------------------------------------------------


@pytest.mark.parametrize(
    "headers",
    [
        {"Origin": "https://evil.example"},
        {"Origin": "http://testserver.evil.example"},
        {"Origin": "http://testserver:8443"},
        {"Origin": "null"},
        {"Origin": "http://[::1"},  # not even a URL
        {"Referer": "https://evil.example/dashboard/login"},
        {},  # neither Origin nor Referer
    ],
    ids=["other-site", "lookalike", "other-port", "null", "garbage", "referer", "none"],
)
def test_cross_origin_login_is_refused(settings, enqueuer, tenant_key, headers):
    with TestClient(create_app(settings, enqueuer), raise_server_exceptions=False) as c:
        r = c.post(
            "/dashboard/login",
            content=f"api_key={tenant_key}",
            headers={**FORM, **headers},
            follow_redirects=False,
        )
    assert r.status_code == 403 and "Origin" in r.text
    assert "set-cookie" not in r.headers


@pytest.mark.parametrize(
    "headers",
    [
        {"Origin": "http://testserver"},
        {"Origin": "HTTP://TestServer:80"},
        {"Referer": "http://testserver/dashboard/login"},
    ],
    ids=["origin", "origin-normalised", "referer-fallback"],
)
def test_same_origin_login_works(settings, enqueuer, tenant_key, headers):
    with TestClient(create_app(settings, enqueuer), raise_server_exceptions=False) as c:
        r = c.post(
            "/dashboard/login",
            content=f"api_key={tenant_key}",
            headers={**FORM, **headers},
            follow_redirects=False,
        )
    assert r.status_code == 303 and COOKIE in r.headers["set-cookie"]


def test_pages_keep_their_origin_on_their_own_posts(client, tenant_key):
    """A page under ``Referrer-Policy: no-referrer`` makes the browser send
    ``Origin: null`` with its form POSTs (Fetch standard), which the login would refuse:
    every dashboard page sets its own policy, same-origin (no referrer to other sites)."""
    token = token_of(login(client, tenant_key))
    for r in (client.get("/dashboard/login"), page(client, token)):
        assert '<meta name="referrer" content="same-origin">' in r.text


def test_origin_settings(settings, enqueuer, tenant_key):
    # a proxy that rewrites Host: the public origin is configured
    with app_with(settings, enqueuer, dashboard_allowed_origins="https://coroflow.example") as c:
        assert login(c, tenant_key, {"Origin": "https://coroflow.example"}).status_code == 303
        assert login(c, tenant_key, {"Origin": "https://other.example"}).status_code == 403
    # TLS ends at a proxy (Secure cookies): the https form of the own host is accepted
    with app_with(settings, enqueuer, secure_cookies=True) as c:
        assert login(c, tenant_key, {"Origin": "https://testserver"}).status_code == 303
    # no Origin and no Referer: only when allowed
    with app_with(settings, enqueuer, dashboard_allow_missing_origin=True) as c:
        r = c.post(
            "/dashboard/login",
            content=f"api_key={tenant_key}",
            headers=FORM,
            follow_redirects=False,
        )
        assert r.status_code == 303
        assert login(c, tenant_key, {"Origin": "https://evil.example"}).status_code == 403


# --- hostile inputs: never a 500 ------------------------------------------------------

HOSTILE_FORMS = {
    "nul": b"api_key=%00",
    "raw-nul": b"api_key=cf_0123456789abcdef_abc\x00def",
    "nul-in-key-id": b"api_key=cf_0123456789abcde%00_abcdef",
    "control": b"api_key=cf_0123456789abcdef_%01%02%1b%7f",
    "newline": b"api_key=cf_0123456789abcdef_x%0d%0aSet-Cookie:%20a=b",
    "not-utf8": b"api_key=\xff\xfe\xfa",
    "surrogate": b"api_key=%ED%A0%80",
    "huge-key": b"api_key=cf_" + b"a" * 3000,
    "empty": b"",
    "no-field": b"other=1",
    "not-a-form": b'{"api_key": "x"}',
}


def hostile_cookies(key: str) -> dict[str, str]:
    return {
        "nul": "cfs_" + "a" * 20 + "\x00" + "a" * 22,
        "control": "cfs_\x01\x02\x1b",
        "the-key-itself": key,  # the old cookie's content is no session
        "huge": "cfs_" + "a" * 3500,
        "non-ascii": "cfs_é" + "a" * 42,
        "quoted": '"cfs_' + "a" * 43 + '"',
        "unknown": "cfs_" + "a" * 43,
    }


def check_hostile_inputs(client: TestClient, key: str) -> None:
    for name, body in HOSTILE_FORMS.items():
        r = client.post(
            "/dashboard/login",
            content=body,
            headers={**FORM, "Origin": ORIGIN},
            follow_redirects=False,
        )
        assert r.status_code in (400, 401, 413), (name, r.status_code)
        assert "Log in" in r.text and "set-cookie" not in r.headers, name
    too_big = b"api_key=" + b"a" * 100_000
    r = client.post("/dashboard/login", content=too_big, headers={**FORM, "Origin": ORIGIN})
    assert r.status_code == 413 and "too large" in r.text
    many = b"&".join(b"f%d=1" % i for i in range(50))
    assert (
        client.post(
            "/dashboard/login", content=many, headers={**FORM, "Origin": ORIGIN}
        ).status_code
        == 400
    )
    for name, value in hostile_cookies(key).items():
        for path in ("/dashboard", "/dashboard/cases/x"):
            client.cookies.clear()
            r = client.get(
                path,
                headers={"Cookie": f"{COOKIE}={value}".encode()},
                follow_redirects=False,
            )
            # the login redirect, or a 4xx from the request guard (control characters)
            assert r.status_code == 303 or 400 <= r.status_code < 500, (name, path, r.status_code)
            assert "set-cookie" not in r.headers or COOKIE + '=""' in r.headers["set-cookie"]
        r = client.post(
            "/dashboard/logout",
            content=b"csrf=%00",
            headers={**FORM, "Origin": ORIGIN, "Cookie": f"{COOKIE}={value}".encode()},
            follow_redirects=False,
        )
        assert r.status_code == 303 or 400 <= r.status_code < 500, (name, "logout", r.status_code)
    # and the key still logs in after all that
    assert login(client, key).status_code == 303


def test_hostile_form_bodies_and_cookies_never_500_sqlite(client, tenant_key):
    check_hostile_inputs(client, tenant_key)


@pytest.fixture(scope="module")
def pg_settings(pg_base_url) -> Iterator[Settings]:  # noqa: F811
    with private_schema(pg_base_url) as url:
        upgrade(url)
        yield Settings(database_url=url, broker_url="memory://", result_backend="cache+memory://")
        from app.db import engine_for

        engine_for(url).dispose()


@pytest.mark.integration
def test_hostile_form_bodies_and_cookies_never_500_postgres(pg_settings, enqueuer):
    key = issue_key(pg_settings, f"pg-{uuid.uuid4().hex[:8]}")
    with TestClient(create_app(pg_settings, enqueuer), raise_server_exceptions=False) as c:
        check_hostile_inputs(c, key)
        # the whole session life on PostgreSQL too
        token = token_of(login(c, key))
        assert page(c, token).status_code == 200
        age(pg_settings.database_url, token, created_at=pg_settings.dashboard_rotate_after_s + 1)
        r = page(c, token)
        new = token_of(r)
        assert page(c, token).status_code == 303
        assert logout(c, new, csrf_of(r.text)).status_code == 303
        assert page(c, new).status_code == 303


def test_dead_sessions_are_purged_at_login(client, tenant_key, settings):
    old = token_of(login(client, tenant_key))
    age(settings.database_url, old, expires_at=settings.dashboard_absolute_timeout_s + 10)
    login(client, tenant_key)
    assert row_of(settings.database_url, old) is None
    with session_scope(settings.database_url) as s:
        dead = s.scalars(select(DashboardSession.id).where(DashboardSession.expires_at <= utcnow()))
        assert list(dead) == []
