"""Database outage: PostgreSQL unreachable for a while, for real.

``coroflow serve`` (embedded broker, real solver, coarse 1D cases) reaches the shared
PostgreSQL, on a schema of the test's own, through a TCP proxy the test controls. With
one case in flight and one queued, the proxy cuts every connection and refuses new ones
for OUTAGE_S: every API route that needs the database answers 503 problem+json with
Retry-After (never a hang, never a 500), ``/readyz`` says 503, ``/healthz`` stays 200, a
POST during the outage stores nothing; once restored, both cases finish (the worker
retried with backoff and the lease handed the case on)."""

from __future__ import annotations

import time
from urllib.parse import urlsplit

import httpx
import pytest

from tests.reliability.faults import TcpProxy, case_row, result_counts, wait_until
from tests.reliability.test_leases import FAST_1D, LEASED
from tests.service_paths.procs import serve, worker_ready

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]

OUTAGE_S = 8.0
ANSWER_BOUND_S = 10.0  # the engine's connect timeout is 5 s; refused connections fail at once


def test_the_api_answers_503_during_a_database_outage_and_cases_finish_after(
    tmp_path, pg_schema_url
):
    parts = urlsplit(pg_schema_url)
    proxy = TcpProxy((parts.hostname or "127.0.0.1", parts.port or 5432)).start()
    proxied = pg_schema_url.replace(parts.netloc, f"{parts.username}@127.0.0.1:{proxy.port}")
    try:
        with serve(tmp_path, database_url=proxied, **LEASED) as svc:
            worker_ready(svc)
            with httpx.Client(base_url=svc.url, headers={"X-API-Key": svc.key}, timeout=30) as c:
                ids = []
                for _ in range(2):
                    r = c.post("/v1/cases", json=FAST_1D)
                    assert r.status_code == 202, r.text
                    ids.append(r.json()["id"])
                wait_until(
                    lambda: case_row(pg_schema_url, ids[0])["status"] == "running",
                    90,
                    "first case never ran",
                    svc.tail,
                )
                proxy.cut()
                t_cut = time.monotonic()
                answers = {}
                for name, call in (
                    ("status", lambda: c.get(f"/v1/cases/{ids[0]}")),
                    ("list", lambda: c.get("/v1/cases")),
                    ("submit", lambda: c.post("/v1/cases", json=FAST_1D)),
                    ("readyz", lambda: c.get("/readyz")),
                ):
                    t0 = time.monotonic()
                    r = call()
                    answers[name] = time.monotonic() - t0
                    assert r.status_code == 503, (name, r.status_code, r.text)
                    assert r.headers["content-type"].startswith("application/problem+json")
                    assert int(r.headers["retry-after"]) > 0, name
                    assert answers[name] < ANSWER_BOUND_S, (name, answers[name])
                assert c.get("/healthz").status_code == 200
                time.sleep(max(0.0, OUTAGE_S - (time.monotonic() - t_cut)))
                proxy.restore()

                def both_done() -> bool:
                    rows = [case_row(pg_schema_url, i) for i in ids]
                    assert not [r for r in rows if r["status"] in ("failed", "cancelled")], rows
                    return all(r["status"] == "succeeded" for r in rows)

                took = wait_until(both_done, 150, "cases never finished", svc.tail)
                for case_id in ids:
                    rows, keys, waves, wkeys = result_counts(pg_schema_url, case_id)
                    assert rows == keys == 2 and waves == wkeys > 0, (case_id, rows, waves)
                listed = c.get("/v1/cases").json()
                assert listed["total"] == 2  # the POST answered 503 stored nothing
            print(
                f"\nDB outage: 503 answers in {', '.join(f'{k} {v:.2f} s' for k, v in answers.items())}; "
                f"both cases succeeded {took:.1f} s after the database came back"
            )
    finally:
        proxy.cut()
