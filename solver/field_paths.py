"""The one spelling of a field's path in validation errors (API and CLI alike).

``lesion.severity_percent``, ``rheology[0].parameters.yield_stress_pa``: attribute names
joined by dots, list positions in brackets, and the tag pydantic adds for a
discriminated union (the rheology model name after a list position) left out, since
the user never wrote it.
"""

from __future__ import annotations

from collections.abc import Sequence

from solver.vocabulary import RHEOLOGY_NAMES

UNION_TAGS: frozenset[str] = frozenset(RHEOLOGY_NAMES)
"""Tags of the spec's discriminated unions (``rheology[i]`` is tagged by its model)."""


def field_path(loc: Sequence[int | str], root: str = "case") -> str:
    """The path of a pydantic error location; ``root`` when the location is empty."""
    out = ""
    after_index = False
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
            after_index = True
            continue
        if after_index and part in UNION_TAGS:
            after_index = False
            continue
        out += ("." if out else "") + str(part)
        after_index = False
    return out or root
