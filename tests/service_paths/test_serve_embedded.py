"""``coroflow serve`` end to end on its embedded defaults, with the real solver.

The console script in a temporary working directory, every SQLite file (database,
broker, result backend) in it: migrations at start-up, the embedded worker with beat,
the API. A 1D case on coarse numerics goes from HTTP to stored indices; a case whose enqueue
failed (accepted by an API whose broker is broken) is sent again by the beat sweep
and runs; and a signal to ``serve`` stops it and every process it started.
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import time
from datetime import UTC, datetime, timedelta
from pathlib import Path

import httpx
import pytest
import sqlalchemy as sa

from tests.service_paths.procs import (
    COROFLOW,
    alive,
    descendants,
    free_port,
    kill_session,
    serve,
    session_members,
    wait_until_up,
    worker_ready,
)

pytestmark = pytest.mark.timeout(300)

SWEEP_INTERVAL_S = 10  # COROFLOW_REQUEUE_INTERVAL_S, the smallest accepted


# About 5 s of 1D work (coarse grid, loose periodicity; the README's 70 % example runs
# through the PostgreSQL/Redis stack in tests/integration/test_end_to_end.py).
FAST_1D = {
    "lesion": {"vessel": "lad_proximal", "severity_percent": 50.0, "length_mm": 10.0},
    "fidelity": "1d",
    "numerics": {"oned_points_per_segment": 10, "oned_periodic_tolerance_mmhg": 5.0},
}


@pytest.fixture(scope="module")
def svc(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("serve")
    # the healthy API's dispatcher scans only on a commit's wake-up here (else it would
    # send the broken API's case before the beat sweep this module tests)
    with serve(tmp, requeue_interval_s=str(SWEEP_INTERVAL_S), dispatch_interval_s="3600") as s:
        yield s


def check_succeeded_1d(svc, case_id: str, timeout_s: float) -> dict:
    seen = svc.wait_for(case_id, timeout_s)
    final = seen[-1]
    assert final["status"] == "succeeded", f"{final}\n{svc.tail()}"
    assert final["progress_percent"] == 100.0 and final["error"] is None
    progress = [s["progress_percent"] for s in seen]
    assert progress == sorted(progress), progress
    with svc.client() as c:
        r = c.get(f"/v1/cases/{case_id}/result")
    assert r.status_code == 200, r.text
    rows = {(ix["condition"], ix["fidelity"], ix["rheology"]): ix for ix in r.json()["indices"]}
    assert set(rows) == {("rest", "1d", "newtonian"), ("hyperaemia", "1d", "newtonian")}
    assert 0.0 < rows[("hyperaemia", "1d", "newtonian")]["ffr"] < 1.0
    assert 0.0 < rows[("rest", "1d", "newtonian")]["ifr"] < 1.0
    return rows


def test_a_1d_case_runs_from_http_to_stored_indices(svc):
    """... and the stored indices are the solver's: the same case through
    ``coroflow estimate --json`` (run meanwhile) gives the same numbers (rel 1e-9)."""
    case_file = svc.cwd / "fast_1d.json"
    case_file.write_text(json.dumps(FAST_1D))
    with svc.client() as c:
        r = c.post("/v1/cases", json=FAST_1D)
        assert r.status_code == 202, r.text
        case_id = r.json()["id"]
        assert r.headers["location"] == f"/v1/cases/{case_id}"
    cli = subprocess.Popen(
        [str(COROFLOW), "estimate", "--json", "--no-figures", str(case_file)],
        cwd=svc.cwd,
        env=svc.env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        rows = check_succeeded_1d(svc, case_id, timeout_s=180)
        out, err = cli.communicate(timeout=180)
    finally:
        kill_session(cli.pid)
    assert cli.returncode == 0, err
    ref = {
        (ix["condition"], ix["fidelity"], ix["rheology"]): ix for ix in json.loads(out)["indices"]
    }
    assert set(ref) == set(rows)
    for key, row in rows.items():
        for name, value in ref[key].items():
            if isinstance(value, float):
                assert row[name] == pytest.approx(value, rel=1e-9), (key, name)
            else:
                assert row[name] == value, (key, name)
    with svc.client() as c:
        waves = c.get(f"/v1/cases/{case_id}/waveforms", params={"quantity": "pressure"})
    waves = waves.json()["waveforms"]
    assert waves and all(len(w["t_s"]) == len(w["values"]) > 10 for w in waves)
    # everything on the embedded defaults, in the test's own directory
    for name in ("coroflow.sqlite", "broker.sqlite", "celery-results.sqlite"):
        assert (svc.cwd / name).is_file(), name
    assert list((svc.cwd / "var").glob("celerybeat-schedule*"))


@pytest.fixture(scope="module")
def broken_api(svc):
    """``serve --no-worker`` on the same database, its broker a SQLite file that cannot
    be opened (a directory); yields its URL."""
    broken = svc.cwd / "broker-is-a-directory"
    broken.mkdir()
    env = {**svc.env, "COROFLOW_BROKER_URL": f"sqla+sqlite:///{broken}"}
    port = free_port()
    log = svc.cwd / "broken-api.log"
    with log.open("w") as out:
        api = subprocess.Popen(
            [str(COROFLOW), "serve", "--no-worker", "--no-migrate", "--port", str(port)],
            cwd=svc.cwd,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    try:
        url = f"http://127.0.0.1:{port}"
        wait_until_up(url, api, 60, log)
        yield url, log
    finally:
        kill_session(api.pid)
        api.wait(timeout=10)


def test_readyz_is_503_when_the_embedded_broker_cannot_be_opened(broken_api):
    url, _ = broken_api
    assert httpx.get(f"{url}/readyz", timeout=10).status_code == 503


def test_the_beat_sweep_sends_a_case_whose_enqueue_failed(svc, broken_api):
    """An API whose broker cannot be opened accepts the case (stored, never sent); the
    running worker's beat sweep sends it (after the 30 s grace, here back-dated) and it
    succeeds. The start-up sweep ran before the case existed: the beat sent it."""
    worker_ready(svc)
    url, api_log = broken_api
    r = httpx.post(f"{url}/v1/cases", json=FAST_1D, headers={"X-API-Key": svc.key}, timeout=60)
    assert r.status_code == 202, r.text
    case_id = r.json()["id"]
    deadline = time.monotonic() + 20  # the API's dispatcher tries to send it, and fails
    while f"enqueue of case {case_id} failed" not in api_log.read_text():
        assert time.monotonic() < deadline, api_log.read_text()
        time.sleep(0.2)

    engine = sa.create_engine(svc.env["COROFLOW_DATABASE_URL"])
    try:
        cases = sa.Table("cases", sa.MetaData(), autoload_with=engine)
        with engine.begin() as conn:
            row = conn.execute(sa.select(cases).where(cases.c.id == case_id)).mappings().one()
            assert row["status"] == "queued" and row["enqueued_at"] is None
            past = datetime.now(UTC).replace(tzinfo=None) - timedelta(minutes=5)
            conn.execute(cases.update().where(cases.c.id == case_id).values(created_at=past))
    finally:
        engine.dispose()

    check_succeeded_1d(svc, case_id, timeout_s=2 * SWEEP_INTERVAL_S + 120)
    log = svc.log.read_text(errors="replace")
    assert re.search(r"Task coroflow\.requeue_stale\[[^\]]+\] succeeded in [\d.]+s: 1\b", log), (
        svc.tail()
    )
    assert "stale queued case(s) at start-up" not in log


def stop_and_check(s, sig: signal.Signals) -> None:
    """Signal a running ``serve``: it must exit, and every process below it with it."""
    worker_ready(s)
    deadline = time.monotonic() + 60
    while "beat: Starting..." not in s.log.read_text(errors="replace"):
        assert time.monotonic() < deadline, s.tail()
        time.sleep(0.3)
    started = descendants(s.proc.pid)
    assert len(started) >= 2, started  # the worker and its pool process at least
    s.proc.send_signal(sig)
    try:
        s.proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"serve still running 60 s after {sig.name}\n{s.tail()}")
    deadline = time.monotonic() + 5  # serve waited for its worker: grandchildren only
    while any(alive(p) for p in started) and time.monotonic() < deadline:
        time.sleep(0.3)
    left = {p for p in started if alive(p)} | session_members(s.proc.pid)
    names = {p: Path(f"/proc/{p}/cmdline").read_bytes()[:120] for p in left if alive(p)}
    assert not left, f"{sig.name}: serve exited {s.proc.returncode}, left running {names}"


def test_sigterm_stops_serve_and_every_process_it_started(tmp_path):
    with serve(tmp_path) as s:
        stop_and_check(s, signal.SIGTERM)


def test_sigint_stops_serve_and_every_process_it_started(svc):
    """Last in this module: it stops the module's service (Ctrl-C on its own pid)."""
    stop_and_check(svc, signal.SIGINT)
