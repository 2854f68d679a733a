"""``coroflow serve``'s children: the worker and beat, supervised.

Each child runs in a process group of its own (the worker's pool processes are in the
worker's group), so stopping or cleaning up after a child reaches all its processes and
a Ctrl-C in the terminal reaches ``serve`` only. A child that dies is restarted (its
group killed first, so no pool process or beat is left behind) after
``supervisor_restart_delay_s``. :meth:`Supervisor.stop` asks each child to stop
(SIGTERM: a warm shutdown for the worker), waits up to ``stop_timeout_s`` and then kills
the group: a task cut short that way is handed on by its lease (docs/reliability.md).
"""

from __future__ import annotations

import logging
import os
import signal
import subprocess
import threading
import time
from contextlib import suppress
from dataclasses import dataclass, field

log = logging.getLogger("coroflow.supervisor")


@dataclass
class Child:
    name: str
    argv: list[str]
    proc: subprocess.Popen[bytes] | None = None
    restarts: int = 0
    started_at: float = field(default=0.0)

    def start(self) -> None:
        self.proc = subprocess.Popen(self.argv, process_group=0)
        self.started_at = time.monotonic()
        log.info("started %s (pid %d)", self.name, self.proc.pid)

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def kill_group(self) -> None:
        """SIGKILL to every process left in the child's group (its pool, ...)."""
        if self.proc is not None:
            with suppress(ProcessLookupError, PermissionError):
                os.killpg(self.proc.pid, signal.SIGKILL)
            with suppress(subprocess.TimeoutExpired):
                self.proc.wait(timeout=5)


class Supervisor:
    """Starts the children, restarts any that dies, stops them all on :meth:`stop`."""

    def __init__(
        self, children: list[Child], restart_delay_s: float = 1.0, stop_timeout_s: float = 20.0
    ) -> None:
        self.children = children
        self.restart_delay_s, self.stop_timeout_s = restart_delay_s, stop_timeout_s
        self._stopping = threading.Event()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._watch, name="coroflow-supervisor", daemon=True)

    def start(self) -> None:
        with self._lock:
            for c in self.children:
                c.start()
        self._thread.start()

    def _watch(self) -> None:
        while not self._stopping.wait(0.5):
            for c in self.children:
                with self._lock:
                    if self._stopping.is_set() or c.alive():
                        continue
                    code = c.proc.returncode if c.proc is not None else None
                    log.warning("%s exited (%s); restarting it", c.name, code)
                    print(f"coroflow serve: {c.name} exited ({code}); restarting it", flush=True)
                    c.kill_group()  # what it left behind (pool processes)
                if self._stopping.wait(self.restart_delay_s):
                    return
                with self._lock:
                    if not self._stopping.is_set():
                        c.restarts += 1
                        c.start()

    def stop(self) -> None:
        """SIGTERM every child, wait up to ``stop_timeout_s``, then kill their groups."""
        self._stopping.set()
        with self._lock:
            for c in self.children:
                if c.alive() and c.proc is not None:
                    with suppress(ProcessLookupError):
                        c.proc.send_signal(signal.SIGTERM)
            deadline = time.monotonic() + self.stop_timeout_s
            for c in self.children:
                if c.proc is None:
                    continue
                with suppress(subprocess.TimeoutExpired):
                    c.proc.wait(timeout=max(0.1, deadline - time.monotonic()))
                if c.alive():
                    log.warning(
                        "%s did not stop in %.0f s; killing it", c.name, self.stop_timeout_s
                    )
                c.kill_group()
        self._thread.join(timeout=5)
