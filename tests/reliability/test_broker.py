"""Nothing waits on the broker: ``coroflow serve`` on PostgreSQL (a schema of the
test's own) and a redis-server the test started on its own port, with the real solver
on a coarse 1D case.

With one case in flight, Redis is stalled (SIGSTOP for STALL_S), then stopped, then
started again empty (no persistence): meanwhile every POST answers 202 within 1 s,
``/healthz`` stays 200 and ``/readyz`` says 503; once Redis is back every accepted case
(sent before the outage and lost with Redis, accepted during it, or in flight) finishes,
once, with one set of results."""

from __future__ import annotations

import time

import httpx
import pytest

from tests.reliability.faults import RedisServer, case_row, result_counts, wait_until
from tests.reliability.test_leases import FAST_1D, LEASED
from tests.service_paths.procs import serve, worker_ready

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]

STALL_S = 10.0
POST_BOUND_S = 1.0


def timed(fn, *args, **kwargs) -> tuple[httpx.Response, float]:  # noqa: ANN001
    t0 = time.monotonic()
    r = fn(*args, **kwargs)
    return r, time.monotonic() - t0


def test_posts_answer_while_redis_is_stalled_stopped_and_restarted_empty(tmp_path, pg_schema_url):
    redis = RedisServer(tmp_path).start()
    try:
        with serve(
            tmp_path,
            database_url=pg_schema_url,
            broker_url=f"{redis.url}/0",
            result_backend=f"{redis.url}/1",
            broker_timeout_s="1",
            lost_message_after_s="3",
            **LEASED,
        ) as svc:
            worker_ready(svc)
            ids: list[str] = []
            latencies: list[float] = []
            with httpx.Client(base_url=svc.url, headers={"X-API-Key": svc.key}, timeout=30) as c:

                def submit(bounded: bool = True) -> None:
                    r, dt = timed(c.post, "/v1/cases", json=FAST_1D)
                    assert r.status_code == 202, r.text
                    ids.append(r.json()["id"])
                    if bounded:
                        assert dt < POST_BOUND_S, f"POST took {dt:.2f} s\n{svc.tail()}"
                        latencies.append(dt)

                def broker_gone() -> None:
                    h, dt = timed(c.get, "/healthz")
                    assert h.status_code == 200 and dt < POST_BOUND_S, dt
                    ready, dt = timed(c.get, "/readyz")
                    assert ready.status_code == 503, ready.text
                    assert "broker" in ready.json()["detail"] and dt < 5.0, dt
                    assert ready.headers["content-type"].startswith("application/problem+json")

                submit(bounded=False)  # in flight when Redis stalls (its first POST
                # loads the solver's network checks: seconds, nothing to do with Redis)
                wait_until(
                    lambda: case_row(pg_schema_url, ids[0])["status"] == "running",
                    90,
                    "first case never ran",
                    svc.tail,
                )
                # 1. stalled: every socket to Redis hangs
                redis.stall()
                t_stall = time.monotonic()
                submit()
                broker_gone()
                submit()
                time.sleep(max(0.0, STALL_S - (time.monotonic() - t_stall)))
                redis.resume()
                # 2. stopped: connections refused
                time.sleep(2.0)
                redis.stop()
                submit()
                broker_gone()
                time.sleep(2.0)
                # 3. back, empty: whatever it held is lost
                redis.start()
                t_back = time.monotonic()

                def all_done() -> bool:
                    rows = [case_row(pg_schema_url, i) for i in ids]
                    assert not [r for r in rows if r["status"] in ("failed", "cancelled")], rows
                    return all(r["status"] == "succeeded" for r in rows)

                took = wait_until(all_done, 180, "accepted cases never finished", svc.tail)
                for case_id in ids:
                    rows, keys, waves, wkeys = result_counts(pg_schema_url, case_id)
                    assert rows == keys == 2 and waves == wkeys > 0, (case_id, rows, waves)
                wait_until(
                    lambda: c.get("/readyz").status_code == 200, 60, "/readyz not 200", svc.tail
                )
            print(
                f"\nPOST latency with Redis stalled/stopped: max {max(latencies) * 1000:.0f} ms "
                f"over {len(latencies)}; all {len(ids)} cases succeeded {took:.1f} s "
                f"after Redis came back ({time.monotonic() - t_back:.1f} s with /readyz)"
            )
    finally:
        redis.stop()
