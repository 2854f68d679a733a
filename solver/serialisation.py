"""One serialiser for the solver's data objects: dataclasses <-> JSON-safe dicts.

A dataclass that inherits :class:`JsonDataclass` gets ``to_dict`` and ``from_dict``
from its type hints, through one pydantic ``TypeAdapter`` per class; numpy arrays are
annotated :data:`FloatArray` (a list of floats in JSON). Nothing is written by hand per
field, so a new field serialises as soon as it is declared.
"""

from __future__ import annotations

from typing import Annotated, Any, Self

import numpy as np
from numpy.typing import NDArray
from pydantic import PlainSerializer, PlainValidator, TypeAdapter


def _as_array(value: Any) -> NDArray[np.float64]:
    return np.asarray(value, dtype=float)


def _as_list(array: NDArray[np.float64]) -> list[float]:
    return np.asarray(array, dtype=float).tolist()


FloatArray = Annotated[
    NDArray[np.float64],
    PlainValidator(_as_array),
    PlainSerializer(_as_list, return_type=list[float]),
]
"""A float64 array field: a list of floats in JSON."""


_ADAPTERS: dict[type, TypeAdapter[Any]] = {}


def _adapter(cls: type) -> TypeAdapter[Any]:
    """The TypeAdapter of a class, built once (building one compiles a schema)."""
    adapter = _ADAPTERS.get(cls)
    if adapter is None:
        adapter = _ADAPTERS[cls] = TypeAdapter(cls)
    return adapter


class JsonDataclass:
    """Mixin for dataclasses: ``to_dict()`` / ``from_dict()`` from the type hints."""

    def to_dict(self) -> dict[str, Any]:
        """The object as JSON-safe builtins (dicts, lists, str, float, ...)."""
        out: dict[str, Any] = _adapter(type(self)).dump_python(self, mode="json")
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Self:
        """The object back from :meth:`to_dict`'s output (validated; unknown keys ignored)."""
        out: Self = _adapter(cls).validate_python(data)
        return out
