"""The project type-checks: mypy, configured in ``[tool.mypy]`` of pyproject.toml,
reports no error on the packages listed there (``files``).

Part of the normal suite, so CI runs the type checker. mypy runs in a subprocess
of this interpreter (the locked mypy of the dev group) with its incremental cache
in the repository's ``.mypy_cache/``: a first run takes ~15 s, later ones ~2 s.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = ROOT / "pyproject.toml"
REQUIRED = ("solver", "app", "worker")


def _packages() -> list[str]:
    """The configured packages that exist in this checkout."""
    files = tomllib.loads(PYPROJECT.read_text())["tool"]["mypy"]["files"]
    assert set(REQUIRED) <= set(files), f"[tool.mypy] files must include {REQUIRED}"
    return [f for f in files if (ROOT / f).exists()]


def test_mypy_reports_no_error() -> None:
    packages = _packages()
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--config-file",
            str(PYPROJECT),
            "--cache-dir",
            str(ROOT / ".mypy_cache"),
            "--no-error-summary",
            "--show-error-codes",
            *packages,
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=540,
    )
    report = (proc.stdout + proc.stderr).strip()
    errors = [line for line in report.splitlines() if ": error:" in line]
    assert proc.returncode == 0, (
        f"mypy found {len(errors)} error(s) in {', '.join(packages)} "
        f"(exit {proc.returncode}):\n{report}"
    )
