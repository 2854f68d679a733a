"""Database side of the worker: claim a case, stage progress and outputs, results."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from datetime import timedelta
from typing import Protocol

from sqlalchemy import func, select, update

from app.db import rows_changed, session_scope
from app.models import Case, CaseStage, utcnow
from app.result_store import write_result
from solver.results import CaseResult
from solver.vocabulary import TERMINAL_STATUSES, CaseState, Stage, axisym_stage_rheology


class CaseGone(Exception):
    """The case was cancelled (or otherwise left 'running') while a stage ran."""


class Lease(Protocol):
    """What the progress callback needs of :class:`worker.lease.LeaseKeeper`."""

    def is_lost(self) -> bool: ...


def stage_weights(plan: dict[str, str]) -> dict[str, float]:
    """Share of the overall progress of each stage of the plan (sums to 100)."""
    axisym = [s for s in plan if axisym_stage_rheology(s) is not None]
    if not axisym:
        return {Stage.ONED: 90.0, Stage.FINALIZE: 10.0}
    weights = {Stage.ONED.value: 30.0, Stage.FINALIZE.value: 5.0}
    weights.update({s: 65.0 / len(axisym) for s in axisym})
    return weights


@dataclass
class Claim:
    """What a task needs to know about its case; ``None`` from :func:`claim` means skip."""

    inputs: dict
    plan: dict[str, str]
    stage_output: dict | None
    outputs: dict[str, dict] = field(default_factory=dict)


def claim(
    db_url: str,
    case_id: str,
    task_id: str | None,
    stage: str,
    lease_s: float | None = None,
    owner: str | None = None,
) -> Claim | None:
    """Mark the case running (if queued) and the stage started, taking the case's lease
    (``lease_s`` from now, :mod:`worker.lease`); None if the task must not run (no such
    case, terminal status, or superseded by a re-enqueue)."""
    with session_scope(db_url) as s:
        case = s.get(Case, case_id)
        if case is None or case.status in TERMINAL_STATUSES:
            return None
        if task_id is not None and task_id not in (case.task_ids or {}).values():
            return None
        s.execute(
            update(Case)
            .where(Case.id == case_id, Case.status == CaseState.QUEUED)
            .values(status=CaseState.RUNNING, started_at=func.coalesce(Case.started_at, utcnow()))
        )
        values: dict = {"stage": stage, "updated_at": utcnow()}
        if lease_s is not None:
            values.update(lease_owner=owner, lease_expires_at=utcnow() + timedelta(seconds=lease_s))
        s.execute(update(Case).where(Case.id == case_id).values(**values))
        rows = {r.name: r for r in s.scalars(select(CaseStage).where(CaseStage.case_id == case_id))}
        row = rows.get(stage)
        if row is None:
            s.add(CaseStage(case_id=case_id, name=stage, progress=0.0))
        outputs = {n: r.output for n, r in rows.items() if r.output is not None}
        return Claim(
            inputs=case.inputs,
            plan=dict(case.task_ids),
            stage_output=row.output if row is not None else None,
            outputs=outputs,
        )


class ProgressWriter:
    """The solver's progress callback: writes stage and overall progress at most once a
    second, never backwards (a stage may restart, e.g. a 1D fallback model), and raises
    :class:`CaseGone` when the case was cancelled meanwhile."""

    def __init__(
        self,
        db_url: str,
        case_id: str,
        stage: str,
        plan: dict[str, str],
        min_interval_s: float = 1.0,
    ) -> None:
        self.db_url, self.case_id, self.stage = db_url, case_id, stage
        self.weights = stage_weights(plan)
        self.min_interval_s = min_interval_s
        self.lease: Lease | None = None
        self._last = 0.0
        self._high = 0.0

    def __call__(self, _name: str, percent: float) -> None:
        if self.lease is not None and self.lease.is_lost():
            raise CaseGone(self.case_id)  # superseded: another task runs the case now
        now = time.monotonic()
        if now - self._last < self.min_interval_s and percent < 100.0:
            return
        self._last = now
        self._high = max(self._high, min(100.0, float(percent)))
        self.write(self._high)

    def write(self, percent: float, output: dict | None = None) -> None:
        with session_scope(self.db_url) as s:
            values: dict = {"progress": percent}
            if output is not None:
                values.update(output=output, finished_at=utcnow())
            s.execute(
                update(CaseStage)
                .where(CaseStage.case_id == self.case_id, CaseStage.name == self.stage)
                .values(**values)
            )
            done = dict(
                s.execute(
                    select(CaseStage.name, CaseStage.progress).where(
                        CaseStage.case_id == self.case_id
                    )
                ).all()
            )
            overall = sum(w * done.get(n, 0.0) / 100.0 for n, w in self.weights.items())
            moved = s.execute(
                update(Case)
                .where(Case.id == self.case_id, Case.status == CaseState.RUNNING)
                .values(progress=min(overall, 99.0), updated_at=utcnow())
            )
            if rows_changed(moved) == 0:
                raise CaseGone(self.case_id)


def ready_to_finalize(db_url: str, case_id: str) -> bool:
    """The case is running and every stage of its plan but finalize has its output."""
    with session_scope(db_url) as s:
        case = s.get(Case, case_id)
        if case is None or case.status != CaseState.RUNNING:
            return False
        done = set(
            s.scalars(
                select(CaseStage.name).where(
                    CaseStage.case_id == case_id, CaseStage.output.is_not(None)
                )
            )
        )
        return all(n in done for n in (case.task_ids or {}) if n != Stage.FINALIZE)


def save_checkpoint(db_url: str, case_id: str, name: str, output: dict) -> None:
    """Store the output of a step inside a task (e.g. ``lesion:<rheology>``) under its
    own stage name, so a redelivered task resumes after it; not part of the plan."""
    with session_scope(db_url) as s:
        row = s.scalar(
            select(CaseStage).where(CaseStage.case_id == case_id, CaseStage.name == name)
        )
        if row is None:
            row = CaseStage(case_id=case_id, name=name)
            s.add(row)
        row.progress, row.output, row.finished_at = 100.0, output, utcnow()


def current_status(db_url: str, case_id: str) -> str | None:
    with session_scope(db_url) as s:
        case = s.get(Case, case_id)
        return case.status if case is not None else None


def mark_failed(db_url: str, case_id: str, reason: str) -> None:
    with session_scope(db_url) as s:
        s.execute(
            update(Case)
            .where(Case.id == case_id, Case.status.not_in(TERMINAL_STATUSES))
            .values(
                status=CaseState.FAILED,
                error=reason[:4000],
                finished_at=utcnow(),
                updated_at=utcnow(),
            )
        )


def store_result(db_url: str, case_id: str, result: CaseResult) -> bool:
    """Replace the case's results and waveforms and mark it succeeded, in one
    transaction; False (nothing written) if the case is no longer running."""
    with session_scope(db_url) as s:
        moved = s.execute(
            update(Case)
            .where(Case.id == case_id, Case.status == CaseState.RUNNING)
            .values(
                status=CaseState.SUCCEEDED,
                stage=Stage.DONE,
                progress=100.0,
                finished_at=utcnow(),
                updated_at=utcnow(),
                lease_owner=None,
                lease_expires_at=None,
                statistics=result.statistics,
                warnings=result.warnings,
                solver_version=result.solver_version,
            )
        )
        if rows_changed(moved) == 0:
            s.rollback()
            return False
        write_result(s, case_id, result)
        return True
