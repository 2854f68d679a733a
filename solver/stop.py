"""Stopping a run from outside: a flag that the solver loops check.

A :class:`StopFlag` is set from any thread (a cancelled case, a time limit, a failed
sibling solve, Ctrl-C), with a reason. The loops check it and raise :class:`Stopped`
with that reason:

- the 1D network solver between batches of macro steps (a few ms of kernel time each,
  :data:`solver.oned.solver.BATCH_CELL_UPDATES`), so both threads of the 1D stage stop
  within a batch;
- the 2D solver at every time step and every Newton or Picard iteration, and at every
  continuation step of a steady solve.

A flag that is never set changes nothing: the numbers are bit-identical to a run
without one. A stage that was stopped raises; it never returns a half result.

The pipeline's stage functions take the flag as ``stop=``; where none is given they use
the flag of the enclosing :func:`stopping` block, if any (the worker's tasks call the
stages through closures and set the task's flag that way).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from typing import ParamSpec, TypeVar

__all__ = ["StopFlag", "Stopped", "current_stop", "resolve_stop", "stopping"]

P = ParamSpec("P")
R = TypeVar("R")


class Stopped(Exception):
    """A run stopped because its :class:`StopFlag` was set; ``reason`` says why."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class StopFlag:
    """A thread-safe stop request with a reason (the first reason set wins).

    ``StopFlag(parent)``, or ``parent.child()``: a flag that is also set when its
    parent is (setting the child leaves the parent alone), e.g. to stop the other
    solves of a stage when one fails, without stopping the caller's other work.
    """

    __slots__ = ("_event", "_lock", "_parent", "_reason")

    def __init__(self, parent: StopFlag | None = None) -> None:
        self._event = threading.Event()
        self._lock = threading.Lock()
        self._parent = parent
        self._reason: str | None = None

    def set(self, reason: str = "stopped") -> None:
        """Request the stop (from any thread); a second call keeps the first reason."""
        with self._lock:
            if self._reason is None:
                self._reason = reason
            self._event.set()

    def is_set(self) -> bool:
        if self._event.is_set():
            return True
        return self._parent is not None and self._parent.is_set()

    @property
    def reason(self) -> str | None:
        """Why it was set (this flag's own reason first, else its parent's); None if not set."""
        if self._event.is_set():
            return self._reason
        return self._parent.reason if self._parent is not None else None

    def check(self) -> None:
        """Raise :class:`Stopped` if the flag (or its parent) is set."""
        if self.is_set():
            raise Stopped(self.reason or "stopped")

    def child(self) -> StopFlag:
        return StopFlag(self)

    def watch(self, callback: Callable[P, R]) -> Callable[P, R]:
        """``callback`` (e.g. a progress callback) that sets this flag when it raises,
        so that a cancellation noticed in one solver thread stops the others too."""

        def watched(*args: P.args, **kwargs: P.kwargs) -> R:
            try:
                return callback(*args, **kwargs)
            except BaseException as exc:
                self.set(f"{type(exc).__name__} in a progress report")
                raise

        return watched

    def __repr__(self) -> str:
        return f"StopFlag(set={self.is_set()}, reason={self.reason!r})"


_current: ContextVar[StopFlag | None] = ContextVar("coroflow_stop_flag", default=None)


@contextmanager
def stopping(flag: StopFlag) -> Iterator[StopFlag]:
    """Make ``flag`` the default stop flag of the stage functions called inside the
    block (in this thread or asyncio task)."""
    token = _current.set(flag)
    try:
        yield flag
    finally:
        _current.reset(token)


def current_stop() -> StopFlag | None:
    """The flag of the enclosing :func:`stopping` block, None outside one."""
    return _current.get()


def resolve_stop(stop: StopFlag | None) -> StopFlag | None:
    """``stop`` if given, else the flag of the enclosing :func:`stopping` block."""
    return stop if stop is not None else _current.get()
