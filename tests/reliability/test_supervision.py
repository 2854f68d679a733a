"""Supervision: ``coroflow serve`` restarts a dead worker and a dead beat, leaves no
orphan (a killed worker's pool goes with it; one beat at a time), and ``/readyz`` says
503 naming the worker while none is alive (the ``workers`` table: a row renewed every
``worker_heartbeat_s``, stale after ``worker_stale_s``). SIGTERM/SIGINT of serve are
tests/service_paths/test_serve_embedded.py."""

from __future__ import annotations

import os
import signal
from pathlib import Path

import httpx
import pytest

from tests.reliability.faults import beat_pid, wait_until, worker_group
from tests.service_paths.procs import alive, descendants, serve, worker_ready

pytestmark = pytest.mark.timeout(240)

STALE_S = 3.0


def beats(svc) -> list[int]:
    return [
        p
        for p in descendants(svc.proc.pid)
        if alive(p) and b"beat" in Path(f"/proc/{p}/cmdline").read_bytes().split(b"\0")
    ]


def test_serve_restarts_its_worker_and_beat_and_readyz_sees_a_missing_worker(tmp_path):
    with serve(
        tmp_path,
        worker_heartbeat_s="1",
        worker_stale_s=str(STALE_S),
        supervisor_restart_delay_s="0.5",
    ) as svc:
        worker_ready(svc)

        def ready() -> int:
            return httpx.get(f"{svc.url}/readyz", timeout=10).status_code

        wait_until(lambda: ready() == 200, 60, "/readyz never 200", svc.tail)

        # the worker, main process and pool, killed: restarted, nothing of it left
        old = worker_group(svc)
        old_procs = {old} | descendants(old)
        assert len(old_procs) >= 2, old_procs  # main process and its pool
        os.killpg(old, signal.SIGKILL)
        wait_until(
            lambda: any(g != old for g in [_quiet(worker_group, svc)] if g is not None),
            60,
            "worker not restarted",
            svc.tail,
        )
        wait_until(lambda: not any(alive(p) for p in old_procs), 10, "old worker left behind")
        wait_until(lambda: ready() == 200, 90, "/readyz not back to 200", svc.tail)

        # beat killed: restarted, one beat at a time
        b = beat_pid(svc)
        os.kill(b, signal.SIGKILL)
        wait_until(lambda: beats(svc) and b not in beats(svc), 60, "beat not restarted", svc.tail)
        assert len(beats(svc)) == 1, beats(svc)

        # no live worker (stopped, not dead: the supervisor cannot tell): /readyz 503
        g = worker_group(svc)
        os.killpg(g, signal.SIGSTOP)
        details: list[str] = []

        def worker_missing() -> bool:
            r = httpx.get(f"{svc.url}/readyz", timeout=10)
            if r.status_code == 503:
                details.append(r.json()["detail"])
            return r.status_code == 503 and "worker none seen" in r.json()["detail"]

        try:
            took = wait_until(worker_missing, STALE_S + 15, "/readyz never named the worker")
        finally:
            os.killpg(g, signal.SIGCONT)
        wait_until(lambda: ready() == 200, 30, "/readyz not 200 after SIGCONT", svc.tail)
        assert "restarting it" in svc.log.read_text(errors="replace")
        print(
            f"\n/readyz 503 naming the worker {took:.1f} s after it stopped (stale after "
            f"{STALE_S} s); first 503: {details[0]!r}"
        )


def _quiet(fn, *args):  # noqa: ANN001, ANN202
    try:
        return fn(*args)
    except AssertionError:
        return None
