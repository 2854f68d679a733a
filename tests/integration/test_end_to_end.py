"""A case through the real stack: HTTP (``coroflow serve`` subprocess) -> PostgreSQL ->
Redis -> Celery worker subprocess -> the real solver (coarsest numerics) -> database.

Cost: one ``1d`` case and one ``1d+2d`` case (2D mesh level 0, one cycle; Newtonian and
Casson fanned out to two worker processes) run to the end, submitted together; a case
whose enqueue "failed", found by the worker's start-up sweep and cancelled once running;
a case cancelled while queued. The 2D case dominates the time.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
import uuid
from dataclasses import dataclass
from datetime import timedelta
from pathlib import Path

import httpx
import pytest
from sqlalchemy import select

from app.db import session_scope
from app.keys import create_key
from app.migrate import upgrade
from app.models import Case, CaseStage, Tenant, WaveformRow, utcnow
from app.queue import build_celery, plan_task_ids
from app.settings import Settings
from solver.pipeline.stages import OneDStage
from solver.spec import EXAMPLE_CASE
from tests.service_paths.procs import free_port, wait_until_up

pytestmark = [pytest.mark.integration, pytest.mark.timeout(1500)]

REPO = Path(__file__).resolve().parents[2]
COARSE = {"axisym_mesh_level": 0, "axisym_cycles": 1}


@dataclass
class Stack:
    url: str
    key: str
    pg_url: str
    settings: Settings
    logs: dict[str, Path]
    lost_case_id: str

    def tail(self) -> str:
        return "\n".join(
            f"--- {name} ---\n"
            + "\n".join(
                ln
                for ln in p.read_text(errors="replace").splitlines()
                if "GET /v1/cases/" not in ln
            )[-6000:]
            for name, p in self.logs.items()
        )


def insert_lost_case(pg_url: str, tenant_name: str) -> str:
    """A case committed a minute ago whose enqueue never happened (broker was down)."""
    spec = {**EXAMPLE_CASE, "fidelity": "1d"}
    with session_scope(pg_url) as s:
        tenant = s.scalar(select(Tenant).where(Tenant.name == tenant_name))
        case = Case(
            tenant_id=tenant.id,
            inputs=spec,
            request_hash="0" * 64,
            solver_version="test",
            task_ids=plan_task_ids("1d", ["newtonian"]),
            created_at=utcnow() - timedelta(minutes=1),
        )
        s.add(case)
        s.flush()
        return case.id


@pytest.fixture(scope="module")
def stack(pg_url, redis_url, tmp_path_factory) -> Stack:
    tmp = tmp_path_factory.mktemp("stack")
    upgrade(pg_url)
    tenant = f"e2e-{uuid.uuid4().hex[:6]}"
    with session_scope(pg_url) as s:
        key = create_key(s, tenant).token
    lost = insert_lost_case(pg_url, tenant)
    port = free_port()
    env = {
        **os.environ,
        "PYTHONPATH": str(REPO),
        "COROFLOW_DATABASE_URL": pg_url,
        "COROFLOW_BROKER_URL": redis_url,
        "COROFLOW_RESULT_BACKEND": redis_url,
        "COROFLOW_QUEUE": f"coroflow-test-{uuid.uuid4().hex[:8]}",
        "COROFLOW_WORKER_CONCURRENCY": "2",
        "COROFLOW_TASK_SOFT_TIME_LIMIT_S": "900",
        "COROFLOW_TASK_TIME_LIMIT_S": "960",
    }
    settings = Settings(
        database_url=pg_url,
        broker_url=redis_url,
        result_backend=redis_url,
        queue=env["COROFLOW_QUEUE"],
    )
    logs = {"worker": tmp / "worker.log", "api": tmp / "api.log"}
    procs = []
    try:
        for name, cmd in (
            ("worker", [sys.executable, "-m", "cli", "worker"]),
            (
                "api",
                [
                    sys.executable,
                    "-m",
                    "cli",
                    "serve",
                    "--no-worker",
                    "--no-migrate",
                    "--port",
                    str(port),
                ],
            ),
        ):
            log = logs[name].open("w")
            procs.append(
                subprocess.Popen(cmd, cwd=tmp, env=env, stdout=log, stderr=subprocess.STDOUT)
            )
        url = f"http://127.0.0.1:{port}"
        wait_until_up(url, procs[1], 60, logs["api"])
        yield Stack(url, key, pg_url, settings, logs, lost)
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def wait_for(stack: Stack, client: httpx.Client, case_id: str, timeout_s: float) -> list[dict]:
    """Poll the status resource until terminal; returns every status seen."""
    seen = []
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        st = client.get(f"/v1/cases/{case_id}").json()
        seen.append(st)
        if st["status"] in ("succeeded", "failed", "cancelled"):
            return seen
        time.sleep(1.0)
    pytest.fail(f"case {case_id} still {seen[-1]['status']} after {timeout_s} s\n{stack.tail()}")


def test_readyz_sees_real_database_and_broker(stack):
    deadline = time.monotonic() + 60  # and the worker, once it has registered
    while (r := httpx.get(f"{stack.url}/readyz", timeout=10)).status_code != 200:
        assert time.monotonic() < deadline, f"{r.text}\n{stack.tail()}"
        time.sleep(0.5)
    assert r.json()["checks"] == {"database": "ok", "broker": "ok", "worker": "ok"}


def test_a_case_whose_enqueue_failed_is_run_after_the_sweep_and_cancel_stops_it(stack):
    """The worker's start-up sweep sends the lost case; once it runs, cancelling it
    stops the solver at its next progress report (the task ends 'cancelled')."""
    with httpx.Client(base_url=stack.url, headers={"X-API-Key": stack.key}, timeout=30) as c:
        deadline = time.monotonic() + 90
        while (st := c.get(f"/v1/cases/{stack.lost_case_id}").json())["status"] == "queued":
            assert time.monotonic() < deadline, f"lost case never picked up\n{stack.tail()}"
            time.sleep(0.5)
        assert st["status"] == "running", f"{st}\n{stack.tail()}"
        with session_scope(stack.pg_url) as s:
            plan = s.get(Case, stack.lost_case_id).task_ids
        assert c.post(f"/v1/cases/{stack.lost_case_id}/cancel").status_code == 200
        task = build_celery(stack.settings).AsyncResult(plan["oned"])
        outcome = task.get(timeout=180, propagate=False)
        assert outcome == "cancelled", (task.state, outcome, stack.tail())
        final = c.get(f"/v1/cases/{stack.lost_case_id}").json()
        assert final["status"] == "cancelled"


@pytest.fixture(scope="module")
def submitted(stack) -> dict[str, str]:
    """Both solver cases, submitted together so that the two worker processes overlap."""
    bodies = {
        "1d": {**EXAMPLE_CASE, "fidelity": "1d"},
        "1d+2d": {
            **EXAMPLE_CASE,
            "rheology": [{"model": "newtonian"}, {"model": "casson"}],
            "fidelity": "1d+2d",
            "numerics": COARSE,
        },
    }
    ids = {}
    with httpx.Client(base_url=stack.url, headers={"X-API-Key": stack.key}, timeout=30) as c:
        for name, body in bodies.items():
            r = c.post("/v1/cases", json=body)
            assert r.status_code == 202, r.text
            ids[name] = r.json()["id"]
    return ids


def client(stack) -> httpx.Client:
    return httpx.Client(base_url=stack.url, headers={"X-API-Key": stack.key}, timeout=30)


def finished(stack, case_id: str, timeout_s: float) -> list[dict]:
    with client(stack) as c:
        seen = wait_for(stack, c, case_id, timeout_s)
    final = seen[-1]
    assert final["status"] == "succeeded", f"{final}\n{stack.tail()}"
    assert final["progress_percent"] == 100.0 and final["error"] is None
    progress = [s["progress_percent"] for s in seen]
    assert all(b >= a for a, b in zip(progress, progress[1:], strict=False)), progress
    return seen


def stored_rows(pg_url: str, case_id: str) -> tuple[dict, list]:
    with session_scope(pg_url) as s:
        stages = {
            st.name: st for st in s.scalars(select(CaseStage).where(CaseStage.case_id == case_id))
        }
        waves = s.scalars(select(WaveformRow).where(WaveformRow.case_id == case_id)).all()
    return stages, list(waves)


def test_a_1d_case_goes_from_http_to_stored_results(stack, submitted):
    case_id = submitted["1d"]
    finished(stack, case_id, timeout_s=240)
    with client(stack) as c:
        res = c.get(f"/v1/cases/{case_id}/result").json()
        rows = {(ix["condition"], ix["fidelity"], ix["rheology"]): ix for ix in res["indices"]}
        assert set(rows) == {("rest", "1d", "newtonian"), ("hyperaemia", "1d", "newtonian")}
        assert 0.0 < rows[("hyperaemia", "1d", "newtonian")]["ffr"] < 1.0
        assert 0.0 < rows[("rest", "1d", "newtonian")]["ifr"] < 1.0
        waves = c.get(
            f"/v1/cases/{case_id}/waveforms",
            params={"quantity": "pressure", "condition": "hyperaemia"},
        ).json()["waveforms"]
        assert waves and all(len(w["t_s"]) == len(w["values"]) > 10 for w in waves)
        csv_text = c.get(f"/v1/cases/{case_id}/waveforms", params={"format": "csv"}).text
        assert csv_text.count("\n") > 100
    stages, wave_rows = stored_rows(stack.pg_url, case_id)
    stored = OneDStage.from_dict(stages["oned"].output)  # the stored 1D stage reads back
    assert set(stored.traces) == {"rest", "hyperaemia"} and stored.period_s > 0
    assert wave_rows and all(len(w.samples) == 4 * w.n_samples for w in wave_rows)


def test_a_1d_2d_case_fans_out_one_2d_task_per_rheology(stack, submitted):
    case_id = submitted["1d+2d"]
    finished(stack, case_id, timeout_s=900)
    with client(stack) as c:
        res = c.get(f"/v1/cases/{case_id}/result").json()
    rows = {(ix["condition"], ix["fidelity"], ix["rheology"]) for ix in res["indices"]}
    for cond in ("rest", "hyperaemia"):
        assert (cond, "1d", "newtonian") in rows
        for rheo in ("newtonian", "casson"):
            assert (cond, "1d+2d", rheo) in rows
    stages, wave_rows = stored_rows(stack.pg_url, case_id)
    assert {"oned", "axisym:newtonian", "axisym:casson", "finalize"} <= set(stages)
    assert all(stages[n].output for n in ("oned", "axisym:newtonian", "axisym:casson"))
    assert {w.rheology for w in wave_rows if w.fidelity == "1d+2d"} == {"newtonian", "casson"}


def test_cancel_stops_a_case_and_its_tasks_do_nothing(stack):
    body = {**EXAMPLE_CASE, "fidelity": "1d"}
    with httpx.Client(base_url=stack.url, headers={"X-API-Key": stack.key}, timeout=30) as c:
        case_id = c.post("/v1/cases", json=body).json()["id"]
        assert c.post(f"/v1/cases/{case_id}/cancel").json()["status"] == "cancelled"
        with session_scope(stack.pg_url) as s:
            plan = s.get(Case, case_id).task_ids
        celery = build_celery(stack.settings)
        task = celery.AsyncResult(plan["oned"])
        outcome = task.get(timeout=120, propagate=False)
        # revoked by the broadcast, or run and found the case cancelled
        assert task.state == "REVOKED" or outcome in ("skipped", "cancelled"), (task.state, outcome)
        final = c.get(f"/v1/cases/{case_id}").json()
        assert final["status"] == "cancelled"
        assert c.get(f"/v1/cases/{case_id}/result").status_code == 409
