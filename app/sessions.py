"""Server-side dashboard sessions (table ``dashboard_sessions``).

Logging in with an API key creates a session; the browser's cookie holds only an
opaque random token (``cfs_`` + 32 random bytes, URL-safe base64), never the key.
The database stores the token's SHA-256 hex digest as the session id, so neither
the database nor the logs hold a usable token. A session

- expires after ``dashboard_idle_timeout_s`` without use and, whatever its use,
  ``dashboard_absolute_timeout_s`` after its login (a rotation keeps that deadline);
- rotates: older than ``dashboard_rotate_after_s`` it is replaced by a new one (new
  token, new id) and the old one is revoked at once;
- is revoked by a logout, and stops working when its API key is revoked.

:func:`csrf_token` derives the logout form's CSRF token from the session id (the
hash of the cookie's token: known to the server, not to another site).
See ``docs/security-dashboard.md``.
"""

from __future__ import annotations

import hashlib
import hmac
import re
import secrets
from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy import delete, or_, select, update
from sqlalchemy.orm import Session

from app.db import as_utc, rows_changed
from app.models import ApiKey, DashboardSession, Tenant, utcnow
from app.settings import Settings

TOKEN_PREFIX = "cfs_"
TOKEN_RE = re.compile(r"cfs_[A-Za-z0-9_-]{43}")
"""The only shape a session token has: anything else (control characters, NUL, a
huge value, another encoding) is refused before the database sees it."""


@dataclass(frozen=True)
class ActiveSession:
    """A resolved, live session. ``new_token`` is set when this request rotated it:
    the response must then carry the new cookie."""

    id: str
    tenant: Tenant
    api_key_id: str
    expires_at: datetime
    new_token: str | None = None

    @property
    def csrf(self) -> str:
        return csrf_token(self.id)


def session_id(token: str) -> str:
    return hashlib.sha256(token.encode("ascii")).hexdigest()


def well_formed(token: str | None) -> bool:
    return token is not None and TOKEN_RE.fullmatch(token) is not None


def csrf_token(sid: str) -> str:
    """The logout form's CSRF token of session ``sid`` (changes with each rotation)."""
    return hmac.new(sid.encode("ascii"), b"coroflow-dashboard-csrf", hashlib.sha256).hexdigest()


def csrf_ok(active: ActiveSession, submitted: str | None) -> bool:
    return submitted is not None and hmac.compare_digest(active.csrf, submitted)


def _new_row(
    tenant_id: str, api_key_id: str, expires_at: datetime, now: datetime
) -> tuple[str, DashboardSession]:
    token = TOKEN_PREFIX + secrets.token_urlsafe(32)
    row = DashboardSession(
        id=session_id(token),
        tenant_id=tenant_id,
        api_key_id=api_key_id,
        created_at=now,
        last_seen_at=now,
        expires_at=expires_at,
    )
    return token, row


def create(
    session: Session,
    settings: Settings,
    tenant_id: str,
    api_key_id: str,
    now: datetime | None = None,
) -> tuple[str, ActiveSession]:
    """A new session for a key that was just checked; returns the cookie's token.
    Also deletes the dead sessions (expired, idle or revoked). Commits."""
    now = now or utcnow()
    purge(session, settings, now)
    token, row = _new_row(
        tenant_id, api_key_id, now + timedelta(seconds=settings.dashboard_absolute_timeout_s), now
    )
    session.add(row)
    session.commit()
    tenant = session.get(Tenant, tenant_id)
    assert tenant is not None
    return token, ActiveSession(row.id, tenant, api_key_id, row.expires_at, new_token=token)


def resolve(
    session: Session,
    settings: Settings,
    token: str | None,
    now: datetime | None = None,
    may_rotate: bool = True,
) -> ActiveSession | None:
    """The live session of a cookie's token, or None (malformed, unknown, revoked,
    expired, idle too long, or its API key revoked). Records the use and, with
    ``may_rotate``, rotates the session when it is older than ``dashboard_rotate_after_s``
    (logout resolves without rotating: its form's CSRF token is the current id's).
    Commits."""
    if not well_formed(token):
        return None
    assert token is not None
    now = now or utcnow()
    sid = session_id(token)
    found = session.execute(
        select(DashboardSession, ApiKey, Tenant)
        .join(ApiKey, ApiKey.id == DashboardSession.api_key_id)
        .join(Tenant, Tenant.id == DashboardSession.tenant_id)
        .where(DashboardSession.id == sid)
    ).first()
    if found is None:
        return None
    row, key, tenant = found
    idle = timedelta(seconds=settings.dashboard_idle_timeout_s)
    if (
        row.revoked_at is not None
        or key.revoked_at is not None
        or key.tenant_id != row.tenant_id
        or as_utc(row.expires_at) <= now
        or as_utc(row.last_seen_at) + idle <= now
    ):
        return None
    age = timedelta(seconds=settings.dashboard_rotate_after_s)
    if may_rotate and as_utc(row.created_at) + age <= now:
        rotated = rotate(session, row, now)
        if rotated is not None:
            new_token, new_row = rotated
            return ActiveSession(
                new_row.id, tenant, key.id, as_utc(new_row.expires_at), new_token=new_token
            )
        # a concurrent request rotated it a moment ago: this request was still valid
        return ActiveSession(row.id, tenant, key.id, as_utc(row.expires_at))
    session.execute(
        update(DashboardSession).where(DashboardSession.id == sid).values(last_seen_at=now)
    )
    session.commit()
    return ActiveSession(row.id, tenant, key.id, as_utc(row.expires_at))


def rotate(
    session: Session, row: DashboardSession, now: datetime | None = None
) -> tuple[str, DashboardSession] | None:
    """Replace a session by a new one (new token and id, same tenant, key and absolute
    deadline) and revoke the old one; None if it was no longer live (revoked by a
    concurrent request). Commits."""
    now = now or utcnow()
    won = rows_changed(
        session.execute(
            update(DashboardSession)
            .where(DashboardSession.id == row.id, DashboardSession.revoked_at.is_(None))
            .values(revoked_at=now)
        )
    )
    if not won:
        session.rollback()
        return None
    token, new_row = _new_row(row.tenant_id, row.api_key_id, as_utc(row.expires_at), now)
    session.add(new_row)
    session.commit()
    return token, new_row


def revoke(session: Session, sid: str, now: datetime | None = None) -> bool:
    """Revoke session ``sid`` (logout); False if it was not live. Commits."""
    changed = rows_changed(
        session.execute(
            update(DashboardSession)
            .where(DashboardSession.id == sid, DashboardSession.revoked_at.is_(None))
            .values(revoked_at=now or utcnow())
        )
    )
    session.commit()
    return changed > 0


def revoke_token(session: Session, token: str | None) -> bool:
    """Revoke the session of a cookie's token, if it is one (login over an old one)."""
    return well_formed(token) and token is not None and revoke(session, session_id(token))


def purge(session: Session, settings: Settings, now: datetime | None = None) -> int:
    """Delete the sessions that can never be used again (no commit)."""
    now = now or utcnow()
    idle_cutoff = now - timedelta(seconds=settings.dashboard_idle_timeout_s)
    return rows_changed(
        session.execute(
            delete(DashboardSession).where(
                or_(
                    DashboardSession.revoked_at.is_not(None),
                    DashboardSession.expires_at <= now,
                    DashboardSession.last_seen_at <= idle_cutoff,
                )
            )
        )
    )
