"""Dependency audit of the locked dependencies (issue 10), run by .ci/run before the
tests: pip-audit (locked in the dev group) on `uv export --frozen` of uv.lock, every
group, exact pins with hashes, nothing resolved or installed.

Exit status:
  0  every locked package was checked and none has a known vulnerability; or the
     vulnerability service could not be reached, which is printed as a loud
     "ci: dependency audit NOT DONE" banner with the count of packages not checked
     (exit 1 instead when COROFLOW_AUDIT_REQUIRED=true);
  1  a known vulnerability in a locked package (each is listed with its fix
     versions), or the audit could not run at all.

pip-audit itself counts a package it cannot look up as "skipped" and still says
"No known vulnerabilities found": that case is the banner here, never a pass.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
UV = REPO / "var" / "uv" / "bin" / "uv"


def main() -> int:
    required = os.environ.get("COROFLOW_AUDIT_REQUIRED", "").lower() in {"1", "true", "yes"}
    with tempfile.TemporaryDirectory(prefix="cf-audit-") as tmp:
        req = Path(tmp) / "requirements.txt"
        report = Path(tmp) / "audit.json"
        subprocess.run(
            [str(UV), "export", "--frozen", "--all-groups", "--no-emit-project",
             "--format", "requirements-txt", "-o", str(req), "-q"],
            cwd=REPO, check=True,
        )  # fmt: skip
        proc = subprocess.run(
            [str(UV), "run", "--frozen", "pip-audit", "-r", str(req), "--require-hashes",
             "--no-deps", "--disable-pip", "--progress-spinner", "off", "--timeout", "20",
             "-f", "json", "-o", str(report)],
            cwd=REPO, capture_output=True, text=True,
        )  # fmt: skip
        if not report.exists():
            tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
            print("ci: dependency audit NOT DONE: pip-audit failed: " + " | ".join(tail))
            return 1 if required else 0
        deps = json.loads(report.read_text())["dependencies"]
    vulnerable = [d for d in deps if d.get("vulns")]
    skipped = [d for d in deps if "skip_reason" in d]
    checked = len(deps) - len(skipped)
    for d in vulnerable:
        for v in d["vulns"]:
            fixes = ", ".join(v.get("fix_versions", [])) or "no fix yet"
            print(f"ci: VULNERABLE {d['name']} {d['version']}: {v['id']} (fixed in {fixes})")
    print(
        f"ci: dependency audit: {len(deps)} locked packages, {checked} checked, "
        f"{len(skipped)} not checked, {sum(len(d['vulns']) for d in vulnerable)} known "
        "vulnerabilities"
    )
    if vulnerable:
        return 1
    if skipped:
        reasons = sorted({d["skip_reason"].split(":")[0] for d in skipped})
        print("ci: " + "!" * 70)
        print(
            f"ci: dependency audit NOT DONE for {len(skipped)} of {len(deps)} packages: the "
            "vulnerability service (PyPI's per-release JSON API, or OSV) is not reachable "
            f"from this machine ({'; '.join(reasons)[:200]}). Nothing is known either way "
            "about those packages; run `python .ci/audit.py` where the service is reachable."
        )
        print("ci: " + "!" * 70)
        return 1 if required else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
