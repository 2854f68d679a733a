"""Reading a case file with one-line, field-naming error messages (CLI and study)."""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import ValidationError

from solver.field_paths import field_path
from solver.spec import CaseSpec


class CaseFileError(ValueError):
    """A case file that cannot be read or does not validate; the message is one line."""


def validation_message(exc: ValidationError) -> str:
    """The first validation error as 'field: message' (+ how many more)."""
    errs = exc.errors()
    first = errs[0]
    field = field_path(tuple(first.get("loc", ())))
    if first.get("type") == "extra_forbidden":
        msg = "unknown field"
    else:
        msg = first.get("msg", "invalid value")
    more = (
        f" (and {len(errs) - 1} more error{'s' if len(errs) > 2 else ''})" if len(errs) > 1 else ""
    )
    return f"{field}: {msg}{more}"


def parse_case(data: object) -> CaseSpec:
    """Validate a decoded JSON object as a case; CaseFileError on failure."""
    try:
        return CaseSpec.model_validate(data)
    except ValidationError as exc:
        raise CaseFileError(validation_message(exc)) from None


def read_case(path: str | Path) -> CaseSpec:
    """Read and validate a case JSON file; CaseFileError with a one-line message."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise CaseFileError(f"cannot read case file {p}: {reason}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CaseFileError(
            f"case file {p} is not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None
    return parse_case(data)
