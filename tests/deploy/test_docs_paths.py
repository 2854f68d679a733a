"""Every repository path the README, CONTRIBUTING and docs name exists (no stale
paths after a move), and the docs index lists every page."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = [ROOT / "README.md", ROOT / "CONTRIBUTING.md", *sorted((ROOT / "docs").glob("*.md"))]
TOP = (
    "solver",
    "app",
    "worker",
    "cli",
    "research",
    "tests",
    "docs",
    "bench",
    "examples",
    "migrations",
)
# a backticked token that starts with a top-level folder: `solver/oned/kernel.py`
PATH = re.compile(r"`((?:" + "|".join(TOP) + r")/[^`\s]*)`")


def named_paths(text: str) -> set[str]:
    out = set()
    for token in PATH.findall(text):
        token = token.split("::")[0].rstrip(".,;:)")
        if any(c in token for c in "<>*{}[]$"):
            continue  # a pattern or a placeholder, not a path
        out.add(token)
    return out


@pytest.mark.parametrize("doc", DOCUMENTS, ids=lambda p: p.name)
def test_every_named_repository_path_exists(doc: Path) -> None:
    missing = sorted(p for p in named_paths(doc.read_text()) if not (ROOT / p).exists())
    assert missing == [], f"{doc.name} names paths that do not exist: {missing}"


def test_the_paths_check_sees_paths() -> None:
    assert named_paths("see `solver/indices.py` and `docs/x.md`, not `out/a`") == {
        "solver/indices.py",
        "docs/x.md",
    }


def test_the_docs_index_lists_every_page() -> None:
    index = (ROOT / "docs" / "index.md").read_text()
    pages = {p.name for p in (ROOT / "docs").glob("*.md")} - {"index.md"}
    assert {p for p in pages if f"]({p})" not in index} == set()


def test_the_licence_file_matches_pyproject() -> None:
    import tomllib

    licence = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["license"]
    text = (ROOT / "LICENSE").read_text()
    assert licence == {"text": "Apache-2.0"}
    assert "Apache License" in text and "Version 2.0, January 2004" in text
