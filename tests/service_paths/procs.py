"""Real processes for the service-path tests: the ``coroflow`` console script in a
temporary working directory on the embedded defaults (SQLite database, kombu's
SQLAlchemy transport on a SQLite file, SQLite result backend), each file in tmp.

Every process is started in a session of its own, so that the test can find all its
descendants (``/proc``; psutil is not a dependency) and kill whatever is left, even
when the test fails."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path

import httpx

COROFLOW = Path(sys.executable).parent / "coroflow"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until_up(
    url: str, proc: subprocess.Popen, timeout_s: float, log: Path, path: str = "/healthz"
) -> None:
    """Poll ``url + path`` until it answers 200; fail with ``log``'s text if ``proc``
    exits first or ``timeout_s`` passes."""
    deadline = time.monotonic() + timeout_s
    while True:
        with suppress(httpx.HTTPError):
            if httpx.get(f"{url}{path}", timeout=5).status_code == 200:
                return
        assert proc.poll() is None, f"{proc.args} exited with {proc.returncode}\n{log.read_text()}"
        assert time.monotonic() < deadline, f"{path} not 200 in {timeout_s} s\n{log.read_text()}"
        time.sleep(0.3)


def embedded_env(tmp: Path, **settings: str) -> dict[str, str]:
    """The caller's environment without any COROFLOW_* variable, plus the embedded
    database, broker and result backend as SQLite files in ``tmp``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("COROFLOW_")}
    env.update(
        PYTHONUNBUFFERED="1",
        COROFLOW_DATABASE_URL=f"sqlite:///{tmp}/coroflow.sqlite",
        COROFLOW_BROKER_URL=f"sqla+sqlite:///{tmp}/broker.sqlite",
        COROFLOW_RESULT_BACKEND=f"db+sqlite:///{tmp}/celery-results.sqlite",
    )
    env.update({f"COROFLOW_{k.upper()}": v for k, v in settings.items()})
    return env


def run_cli(
    args: list[str], cwd: Path, env: dict[str, str], timeout_s: float
) -> subprocess.CompletedProcess:
    """``coroflow ARGS`` to completion (killed with its session after ``timeout_s``)."""
    proc = subprocess.Popen(
        [str(COROFLOW), *args],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired as exc:
        kill_session(proc.pid)
        out, err = proc.communicate()
        raise AssertionError(
            f"coroflow {' '.join(args)} ran over {timeout_s} s\n{out}\n{err}"
        ) from exc
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


# --- /proc -----------------------------------------------------------------------------


def _stat(pid: int) -> tuple[str, int, int] | None:
    """(state, ppid, session id) of a process, None if it is gone."""
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return None
    fields = raw[raw.rindex(")") + 2 :].split()  # the name may contain spaces
    return fields[0], int(fields[1]), int(fields[3])


def _all_pids() -> list[int]:
    return [int(p) for p in os.listdir("/proc") if p.isdigit()]


def alive(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] != "Z"


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid`` (children, grandchildren, ...)."""
    children: dict[int, list[int]] = {}
    for p in _all_pids():
        st = _stat(p)
        if st is not None and st[0] != "Z":
            children.setdefault(st[1], []).append(p)
    found, todo = set(), [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            if c not in found:
                found.add(c)
                todo.append(c)
    return found


def session_members(sid: int) -> set[int]:
    """Live processes of the session ``sid`` (orphans reparented to init included)."""
    return {
        p for p in _all_pids() if (st := _stat(p)) is not None and st[2] == sid and st[0] != "Z"
    }


def kill_session(sid: int) -> None:
    """SIGKILL to every process of a session this test started (its leader's pid)."""
    for pid in session_members(sid) | descendants(sid):
        with suppress(ProcessLookupError, PermissionError):
            os.kill(pid, signal.SIGKILL)


# --- a running service -------------------------------------------------------------------


@dataclass
class Service:
    """``coroflow serve`` (API + embedded worker with beat) on a free port."""

    proc: subprocess.Popen
    url: str
    cwd: Path
    env: dict[str, str]
    log: Path
    key: str = ""
    extra: dict = field(default_factory=dict)

    def tail(self, n: int = 8000) -> str:
        text = self.log.read_text(errors="replace")
        keep = [ln for ln in text.splitlines() if "GET /v1/cases/" not in ln]
        return "--- coroflow serve log ---\n" + "\n".join(keep)[-n:]

    def client(self) -> httpx.Client:
        return httpx.Client(base_url=self.url, headers={"X-API-Key": self.key}, timeout=30)

    def wait_for(self, case_id: str, timeout_s: float, until=("succeeded", "failed", "cancelled")):
        """Poll the case until its status is in ``until``; every status resource seen."""
        seen = []
        deadline = time.monotonic() + timeout_s
        with self.client() as c:
            while time.monotonic() < deadline:
                r = c.get(f"/v1/cases/{case_id}")
                assert r.status_code == 200, r.text
                seen.append(r.json())
                if seen[-1]["status"] in until:
                    return seen
                assert self.proc.poll() is None, f"serve exited\n{self.tail()}"
                time.sleep(0.5)
        raise AssertionError(
            f"case {case_id} still {seen[-1]['status']} after {timeout_s} s\n{self.tail()}"
        )


@contextmanager
def serve(tmp: Path, ready_timeout_s: float = 120, **settings: str) -> Iterator[Service]:
    """Start ``coroflow serve`` in ``tmp`` (migrations, embedded worker with beat, API),
    wait for /readyz, issue an API key; on exit kill whatever of it is left."""
    env = embedded_env(tmp, **settings)
    port = free_port()
    log = tmp / "serve.log"
    with log.open("w") as out:
        proc = subprocess.Popen(
            [str(COROFLOW), "serve", "--port", str(port)],
            cwd=tmp,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    svc = Service(proc, f"http://127.0.0.1:{port}", tmp, env, log)
    try:
        wait_until_up(svc.url, proc, ready_timeout_s, log, path="/readyz")
        keys = run_cli(["keys", "create", "--tenant", "t"], tmp, env, timeout_s=60)
        assert keys.returncode == 0, keys.stderr
        svc.key = keys.stdout.strip().splitlines()[-1]
        yield svc
    finally:
        if proc.poll() is None:
            with suppress(ProcessLookupError):
                proc.send_signal(signal.SIGTERM)
            with suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=10)
        kill_session(proc.pid)
        with suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=10)


def worker_ready(svc: Service, timeout_s: float = 120) -> None:
    """Wait until the embedded worker has logged that it is ready (consuming)."""
    deadline = time.monotonic() + timeout_s
    while " ready." not in svc.log.read_text(errors="replace"):
        assert svc.proc.poll() is None, f"serve exited\n{svc.tail()}"
        assert time.monotonic() < deadline, f"worker not ready in {timeout_s} s\n{svc.tail()}"
        time.sleep(0.3)
