"""Load on loopback: N concurrent clients submitting and polling against `coroflow
serve`-like API processes (uvicorn, `app.main:create_app`) on PostgreSQL + Redis.

    .venv/bin/python bench/bench_load.py [--clients 20] [--count 2000] [--seconds 30]
        [--workers 2] [--database-url URL] [--redis-url URL]

Bounded: stops after --count submissions or --seconds, whichever first. Uses a schema
of its own in the database (created, migrated, dropped) and a queue of its own in
Redis (deleted). No worker runs: at the end every accepted case is cancelled through
the API, then the bench checks in the database that each accepted case exists and is
in a final state. The tenant's limits are off for the run (COROFLOW_SUBMISSION_RATE_LIMIT=0,
COROFLOW_MAX_UNFINISHED_CASES=0): it measures the request path, not the limits.
Prints submissions/s, POST and GET p50/p99 in ms and the error count.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import signal
import socket
import subprocess
import sys
import time
import uuid
from pathlib import Path
from urllib.parse import quote

import httpx
from sqlalchemy import create_engine, select, text

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from app.db import session_scope  # noqa: E402
from app.keys import create_key  # noqa: E402
from app.migrate import upgrade  # noqa: E402
from app.models import Case  # noqa: E402
from solver.spec import EXAMPLE_CASE  # noqa: E402

CASE = {**EXAMPLE_CASE, "fidelity": "1d"}
FINAL = {"succeeded", "failed", "cancelled"}


def pct(xs: list[float], q: float) -> float:
    return sorted(xs)[min(len(xs) - 1, int(q * len(xs)))] if xs else float("nan")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def client(
    base: str, key: str, stop_at: float, budget: list[int], out: dict[str, list]
) -> None:
    headers = {"X-API-Key": key}
    async with httpx.AsyncClient(base_url=base, timeout=30) as c:
        while time.monotonic() < stop_at and budget[0] > 0:
            budget[0] -= 1
            t = time.perf_counter()
            try:
                r = await c.post("/v1/cases", json=CASE, headers=headers)
            except httpx.HTTPError as exc:
                out["errors"].append(f"POST {type(exc).__name__}")
                continue
            out["post"].append((time.perf_counter() - t) * 1e3)
            if r.status_code != 202:
                out["errors"].append(f"POST {r.status_code}")
                continue
            case_id = r.json()["id"]
            out["ids"].append(case_id)
            t = time.perf_counter()
            try:
                g = await c.get(f"/v1/cases/{case_id}", headers=headers)
            except httpx.HTTPError as exc:
                out["errors"].append(f"GET {type(exc).__name__}")
                continue
            out["get"].append((time.perf_counter() - t) * 1e3)
            if g.status_code != 200:
                out["errors"].append(f"GET {g.status_code}")


async def cancel_all(base: str, key: str, ids: list[str]) -> list[str]:
    errors: list[str] = []
    sem = asyncio.Semaphore(20)
    async with httpx.AsyncClient(base_url=base, timeout=30) as c:

        async def one(case_id: str) -> None:
            async with sem:
                r = await c.post(f"/v1/cases/{case_id}/cancel", headers={"X-API-Key": key})
                if r.status_code not in (200, 409):
                    errors.append(f"cancel {r.status_code}")

        await asyncio.gather(*(one(i) for i in ids))
    return errors


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--count", type=int, default=2000)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--workers", type=int, default=2, help="uvicorn worker processes")
    ap.add_argument(
        "--database-url",
        default=os.environ.get(
            "COROFLOW_TEST_DATABASE_URL", "postgresql+psycopg://postgres@127.0.0.1:5432/test"
        ),
    )
    ap.add_argument(
        "--redis-url", default=os.environ.get("COROFLOW_TEST_REDIS_URL", "redis://127.0.0.1:6379/0")
    )
    args = ap.parse_args()

    tag = uuid.uuid4().hex[:10]
    schema, queue = f"cf_bench_{tag}", f"bench-{tag}"
    admin = create_engine(args.database_url)
    with admin.begin() as conn:
        conn.execute(text(f'CREATE SCHEMA "{schema}"'))
    sep = "&" if "?" in args.database_url else "?"
    db = f"{args.database_url}{sep}options={quote(f'-csearch_path={schema}')}"
    proc = None
    exit_code = 1
    try:
        upgrade(db)
        with session_scope(db) as s:
            key = create_key(s, f"bench-{tag}").token
        port = free_port()
        env = {
            **os.environ,
            "COROFLOW_DATABASE_URL": db,
            "COROFLOW_BROKER_URL": args.redis_url,
            "COROFLOW_RESULT_BACKEND": args.redis_url,
            "COROFLOW_QUEUE": queue,
            "COROFLOW_SUBMISSION_RATE_LIMIT": "0",
            "COROFLOW_MAX_UNFINISHED_CASES": "0",
            "COROFLOW_LOG_LEVEL": "warning",
        }
        cmd = [sys.executable, "-m", "uvicorn", "--factory", "app.main:create_app"]
        proc = subprocess.Popen(
            [*cmd, "--port", str(port), "--workers", str(args.workers), "--log-level", "warning"],
            cwd=REPO,
            env=env,
            start_new_session=True,
        )
        base = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 90
        while True:
            try:
                if httpx.get(f"{base}/healthz", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline:
                raise SystemExit("the API did not start")
            time.sleep(0.3)
        # warm every worker process (engine, network check cache)
        for _ in range(4 * args.workers):
            httpx.get(f"{base}/v1/cases?limit=1", headers={"X-API-Key": key}, timeout=30)
        out: dict[str, list] = {"post": [], "get": [], "ids": [], "errors": []}
        budget = [args.count]
        t0 = time.monotonic()
        stop_at = t0 + args.seconds

        async def run() -> None:
            await asyncio.gather(
                *(client(base, key, stop_at, budget, out) for _ in range(args.clients))
            )

        asyncio.run(run())
        wall = time.monotonic() - t0
        load = os.getloadavg()
        cancel_errors = asyncio.run(cancel_all(base, key, out["ids"]))
        with session_scope(db) as s:
            rows = dict(s.execute(select(Case.id, Case.status)).all())
        missing = [i for i in out["ids"] if i not in rows]
        unfinished = [i for i in out["ids"] if rows.get(i) not in FINAL]
        n = len(out["ids"])
        print(
            f"clients {args.clients}, API workers {args.workers}, {n} accepted in {wall:.1f} s: "
            f"{n / wall:.0f} submissions/s"
        )
        print(
            f"POST p50 {pct(out['post'], 0.5):.1f} ms, p99 {pct(out['post'], 0.99):.1f} ms; "
            f"GET p50 {pct(out['get'], 0.5):.1f} ms, p99 {pct(out['get'], 0.99):.1f} ms"
        )
        errors = out["errors"] + cancel_errors
        print(f"errors {len(errors)}" + (f": {sorted(set(errors))[:5]}" if errors else ""))
        print(
            f"database: {n - len(missing)}/{n} accepted cases stored, "
            f"{n - len(unfinished)}/{n} in a final state (cancelled at the end, no worker)"
        )
        print(f"load average during the run: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
        ok = not errors and not missing and not unfinished
        exit_code = 0 if ok else 1
    finally:
        if proc is not None:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
        with admin.begin() as conn:
            conn.execute(text(f'DROP SCHEMA "{schema}" CASCADE'))
        admin.dispose()
        try:
            import redis

            redis.Redis.from_url(args.redis_url).delete(queue)
        except Exception as exc:  # noqa: BLE001 - cleanup only
            print(f"(could not delete the Redis queue {queue}: {exc})")
    return exit_code


if __name__ == "__main__":
    sys.exit(main())
