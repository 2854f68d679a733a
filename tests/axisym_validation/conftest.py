"""Shared paths for the 2D validation tests (reference data live in ../shared)."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
FDA_RE500 = SHARED / "reference" / "fda-nozzle" / "sudden-expansion-re500"


@pytest.fixture(scope="session")
def fda_datasets():
    from research.axisym_validation_cases import read_piv_directory

    if not FDA_RE500.is_dir():
        # The reference data sit beside every checkout (and CI's clone): their absence
        # is a broken environment, never a reason to skip the validation quietly.
        pytest.fail(f"FDA PIV reference data not found at {FDA_RE500} (../shared missing?)")
    return read_piv_directory(FDA_RE500)
