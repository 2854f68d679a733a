"""The product's vocabulary, defined once: every name that crosses a layer boundary.

Case statuses and stage names (API, database, worker, dashboard), conditions,
fidelities, rheology model names, classifications, waveform locations, quantities
and their units, and the solver version. The solver is the lowest layer, so the
app, the worker and the CLI all import these from here; nothing else spells them.

The enums are :class:`enum.StrEnum`: a member *is* its string value, so it compares
equal to, stores and serialises as the plain string (``Condition.REST == "rest"``).
"""

from __future__ import annotations

from enum import StrEnum
from importlib.metadata import PackageNotFoundError, version


def _installed_version() -> str:
    try:
        return version("coroflow")
    except PackageNotFoundError:  # a source tree that was never installed
        return "0.0.0+unknown"


SOLVER_VERSION: str = _installed_version()
"""The version of the code that computed a result (the package version)."""


class CaseStatus(StrEnum):
    """Life cycle of a case: queued -> running -> succeeded | failed | cancelled."""

    QUEUED = "queued"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


TERMINAL_STATUSES: frozenset[CaseStatus] = frozenset(
    {CaseStatus.SUCCEEDED, CaseStatus.FAILED, CaseStatus.CANCELLED}
)


class Condition(StrEnum):
    """Physiological state of a run: resting flow, or hyperaemia (FFR)."""

    REST = "rest"
    HYPERAEMIA = "hyperaemia"


CONDITIONS: tuple[Condition, ...] = (Condition.REST, Condition.HYPERAEMIA)
"""The conditions every case runs, in the order they are reported."""


class Fidelity(StrEnum):
    """Model chain of a result row: the 1D network alone, or 1D driving the 2D lesion."""

    ONED = "1d"
    ONED_AXISYM = "1d+2d"


class Rheology(StrEnum):
    """Blood viscosity models (see :mod:`solver.rheology`)."""

    NEWTONIAN = "newtonian"
    POWER_LAW = "power_law"
    CARREAU_YASUDA = "carreau_yasuda"
    CASSON = "casson"


RHEOLOGY_NAMES: tuple[str, ...] = tuple(r.value for r in Rheology)

ONED_RHEOLOGY: Rheology = Rheology.NEWTONIAN
"""The 1D model is Newtonian: its result rows carry this rheology name."""


class Classification(StrEnum):
    """Functional significance of an index against its cut-offs (solver.indices.classify)."""

    SIGNIFICANT = "significant"
    GREY_ZONE = "grey_zone"
    NOT_SIGNIFICANT = "not_significant"


class Stage(StrEnum):
    """What a case is doing (``Case.stage``): the pipeline stages and the end states.

    The 2D stage runs once per rheology; its name is ``axisym:<rheology>``
    (:func:`axisym_stage`)."""

    QUEUED = "queued"
    ONED = "oned"
    AXISYM = "axisym"
    FINALIZE = "finalize"
    DONE = "done"
    CANCELLED = "cancelled"


def axisym_stage(rheology: str) -> str:
    """Stage name of the 2D run of one rheology, e.g. ``axisym:casson``."""
    return f"{Stage.AXISYM.value}:{Rheology(rheology).value}"


def axisym_stage_rheology(stage: str) -> str | None:
    """The rheology of an ``axisym:<rheology>`` stage name, else None."""
    head, sep, tail = stage.partition(":")
    return tail if sep and head == Stage.AXISYM.value else None


class WaveformLocation(StrEnum):
    """Where a result waveform is sampled."""

    AORTIC_ROOT = "aortic_root"
    LESION_PROXIMAL = "lesion_proximal"
    """The proximal measuring point (Pa of FFR)."""
    LESION_DISTAL = "lesion_distal"
    """The distal measuring point (Pd)."""
    LESION = "lesion"
    """Through the lesion (flows)."""


class WaveformQuantity(StrEnum):
    """What a result waveform measures."""

    PRESSURE = "pressure"
    FLOW = "flow"


class Unit(StrEnum):
    """Units at the product's edge (SI inside the solver)."""

    MMHG = "mmHg"
    ML_S = "ml/s"


QUANTITY_UNITS: dict[WaveformQuantity, Unit] = {
    WaveformQuantity.PRESSURE: Unit.MMHG,
    WaveformQuantity.FLOW: Unit.ML_S,
}
"""The unit each waveform quantity is reported in."""
