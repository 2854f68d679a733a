"""Faults the reliability tests inject for real: a redis-server of the test's own (on a
free port, files in tmp) that can be stopped, stalled (SIGSTOP) and restarted empty; a
TCP proxy in front of PostgreSQL that can cut every connection and refuse new ones; the
worker processes of a running ``coroflow serve`` (to SIGKILL them).

Every process is started by the test and killed on exit, even when the test fails."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import threading
import time
from contextlib import suppress
from pathlib import Path

import pytest
import sqlalchemy as sa

from tests.service_paths.procs import Service, alive, descendants, free_port

REDIS_SERVER = shutil.which("redis-server")


class RedisServer:
    """``redis-server`` on its own port, no persistence (a restart is empty)."""

    def __init__(self, tmp: Path) -> None:
        if REDIS_SERVER is None:
            pytest.skip("redis-server is not installed")
        self.tmp, self.port = tmp, free_port()
        self.proc: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        return f"redis://127.0.0.1:{self.port}"

    def start(self) -> RedisServer:
        self.proc = subprocess.Popen(
            [
                REDIS_SERVER,
                "--port",
                str(self.port),
                "--bind",
                "127.0.0.1",
                "--save",
                "",
                "--appendonly",
                "no",
                "--dir",
                str(self.tmp),
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        deadline = time.monotonic() + 10
        while True:
            with suppress(OSError), socket.create_connection(("127.0.0.1", self.port), 0.5) as s:
                s.sendall(b"PING\r\n")
                if s.recv(16).startswith(b"+PONG"):
                    return self
            assert time.monotonic() < deadline, "redis-server did not start"
            time.sleep(0.05)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGCONT)
            self.proc.kill()
            self.proc.wait(timeout=10)

    def stall(self) -> None:
        assert self.proc is not None
        self.proc.send_signal(signal.SIGSTOP)

    def resume(self) -> None:
        assert self.proc is not None
        self.proc.send_signal(signal.SIGCONT)

    def restart_empty(self) -> None:
        self.stop()
        self.start()


class TcpProxy:
    """127.0.0.1:<port> -> upstream; :meth:`cut` closes every connection and refuses new
    ones (the port stops listening), :meth:`restore` listens again."""

    def __init__(self, upstream: tuple[str, int]) -> None:
        self.upstream, self.port = upstream, free_port()
        self._lock = threading.Lock()
        self._conns: list[socket.socket] = []
        self._listener: socket.socket | None = None

    def start(self) -> TcpProxy:
        lst = socket.socket()
        lst.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        lst.bind(("127.0.0.1", self.port))
        lst.listen(64)
        self._listener = lst
        threading.Thread(target=self._accept, args=(lst,), daemon=True).start()
        return self

    def _accept(self, lst: socket.socket) -> None:
        while True:
            try:
                client, _ = lst.accept()
            except OSError:
                return
            try:
                server = socket.create_connection(self.upstream, timeout=5)
                server.settimeout(None)
            except OSError:
                client.close()
                continue
            with self._lock:
                self._conns += [client, server]
            for a, b in ((client, server), (server, client)):
                threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    @staticmethod
    def _pump(src: socket.socket, dst: socket.socket) -> None:
        try:
            while data := src.recv(65536):
                dst.sendall(data)
        except OSError:
            pass
        for s in (src, dst):
            with suppress(OSError):
                s.shutdown(socket.SHUT_RDWR)

    def cut(self) -> None:
        if self._listener is not None:
            with suppress(OSError):  # wakes the thread blocked in accept() (Linux)
                self._listener.shutdown(socket.SHUT_RDWR)
            self._listener.close()
            self._listener = None
        with self._lock:
            conns, self._conns = self._conns, []
        for s in conns:
            with suppress(OSError):
                s.shutdown(socket.SHUT_RDWR)
            s.close()

    def restore(self) -> None:
        self.start()


def worker_group(svc: Service) -> int:
    """The pid (= process group) of the worker that ``serve`` supervises."""
    for pid in descendants(svc.proc.pid):
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0") if alive(pid) else []
        if b"cli" in cmd and b"worker" in cmd and os.getpgid(pid) == pid:
            return pid
    raise AssertionError(f"no worker under serve\n{svc.tail()}")


def beat_pid(svc: Service) -> int:
    for pid in descendants(svc.proc.pid):
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0") if alive(pid) else []
        if b"beat" in cmd and os.getpgid(pid) == pid:
            return pid
    raise AssertionError(f"no beat under serve\n{svc.tail()}")


def case_row(db_url: str, case_id: str) -> dict:
    engine = sa.create_engine(db_url)
    try:
        with engine.connect() as conn:
            return dict(
                conn.execute(sa.text("SELECT * FROM cases WHERE id = :i"), {"i": case_id})
                .mappings()
                .one()
            )
    finally:
        engine.dispose()


def result_counts(db_url: str, case_id: str) -> tuple[int, int, int, int]:
    """(index rows, distinct index keys, waveform rows, distinct waveform keys)."""
    engine = sa.create_engine(db_url)
    q = {
        "rows": "SELECT count(*) FROM case_results WHERE case_id = :i",
        "keys": "SELECT count(*) FROM (SELECT DISTINCT condition, rheology, fidelity "
        "FROM case_results WHERE case_id = :i) k",
        "waves": "SELECT count(*) FROM waveforms WHERE case_id = :i",
        "wkeys": "SELECT count(*) FROM (SELECT DISTINCT condition, rheology, fidelity, "
        "location, quantity FROM waveforms WHERE case_id = :i) k",
    }
    try:
        with engine.connect() as conn:
            got = [conn.execute(sa.text(v), {"i": case_id}).scalar_one() for v in q.values()]
    finally:
        engine.dispose()
    return got[0], got[1], got[2], got[3]


def wait_until(pred, timeout_s: float, what: str, tail=lambda: "") -> float:  # noqa: ANN001
    """Poll ``pred`` until true; seconds it took."""
    t0 = time.monotonic()
    while not pred():
        assert time.monotonic() - t0 < timeout_s, f"{what}: not within {timeout_s} s\n{tail()}"
        time.sleep(0.2)
    return time.monotonic() - t0
