"""``POST /v1/cases/{id}/cancel`` during the 1D stage frees the worker (``coroflow
serve`` on the embedded defaults, one worker process).

The slow case would run for minutes (300 points per segment, ~50 s a cycle). A second,
quick case waits in the queue behind it; the worker can start it only once the first
task has ended. From the cancel request to the second case running takes:

- up to PROGRESS_INTERVAL_S (0.25 s) until the 1D solver's next progress report, and up
  to the progress writer's 1 s interval until that report reads the cancelled status
  (CaseGone);
- one batch of macro steps (~10-40 ms here) for both solver threads to stop: the
  failed report sets the task's stop flag;
- the worker taking the next message and claiming the case (the embedded transport
  polls its SQLite table).

The bound, FREED_WITHIN_S = 10 s, leaves room for the shared 2-core machine; the
measured time is printed (pytest -s). Before the stop flag, the slow case would have
held the worker until its next cycle's end (up to ~50 s).
"""

from __future__ import annotations

import time

import pytest

from tests.service_paths.procs import serve, worker_ready
from tests.service_paths.test_time_limits import QUICK_1D, SLOW_1D

pytestmark = pytest.mark.timeout(300)

FREED_WITHIN_S = 10.0


def test_cancel_during_the_1d_stage_frees_the_worker(tmp_path) -> None:
    with serve(tmp_path) as svc:
        worker_ready(svc)
        with svc.client() as c:
            slow = c.post("/v1/cases", json=SLOW_1D).json()["id"]
            # running its 1D stage, the solver reporting progress (written once a second)
            seen = svc.wait_for(slow, 120, until=("running", "failed", "cancelled", "succeeded"))[
                -1
            ]
            deadline = time.monotonic() + 120
            while not (seen["stage"] == "oned" and seen["progress_percent"] > 0.0):
                assert seen["status"] == "running", f"{seen}\n{svc.tail()}"
                assert time.monotonic() < deadline, f"{seen}\n{svc.tail()}"
                time.sleep(0.2)
                seen = c.get(f"/v1/cases/{slow}").json()
            quick = c.post("/v1/cases", json=QUICK_1D).json()["id"]
            time.sleep(2.0)  # the quick case is queued behind the slow one
            assert c.get(f"/v1/cases/{quick}").json()["status"] == "queued"

            t_cancel = time.monotonic()
            r = c.post(f"/v1/cases/{slow}/cancel")
            assert r.status_code == 200, r.text
            assert r.json()["status"] == "cancelled"
            while c.get(f"/v1/cases/{quick}").json()["status"] == "queued":
                assert time.monotonic() - t_cancel < 60, f"worker still busy\n{svc.tail()}"
                time.sleep(0.1)
            freed = time.monotonic() - t_cancel
        print(f"\nworker took the next case {freed:.2f} s after the cancel request")
        assert freed < FREED_WITHIN_S, svc.tail()
        final = svc.wait_for(quick, 120)[-1]
        assert final["status"] == "succeeded", f"{final}\n{svc.tail()}"
        with svc.client() as c:
            cancelled = c.get(f"/v1/cases/{slow}").json()
            assert cancelled["status"] == "cancelled" and cancelled["error"] is None
            assert c.get(f"/v1/cases/{slow}/result").status_code == 409
        log = svc.log.read_text(errors="replace")
        assert "'cancelled'" in log, svc.tail()  # the oned task returned "cancelled"
