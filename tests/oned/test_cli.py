"""`coroflow network run` writes the waveforms, a summary and plots."""

from __future__ import annotations

import csv
import json

from click.testing import CliRunner

from cli.network import network_cli

from .conftest import OPENBF


def test_network_run_writes_csv_summary_and_plots(tmp_path):
    cca = OPENBF / "cca" / "cca.yaml"
    out = tmp_path / "run"
    res = CliRunner().invoke(
        network_cli, ["run", str(cca), "--out", str(out), "--points", "20", "--cycles", "20"]
    )
    assert res.exit_code == 0, res.output
    for name in ("pressure_pa.csv", "flow_m3_s.csv", "area_m2.csv", "velocity_m_s.csv"):
        with (out / name).open() as fh:
            rows = list(csv.reader(fh))
        assert rows[0][0] == "t_s" and len(rows[0]) == 4  # inlet, mid, outlet
        assert len(rows) > 100
    summary = json.loads((out / "summary.json").read_text())
    assert summary["converged"] and summary["cycles_used"] <= 20
    assert (out / "pressure.png").stat().st_size > 0


def test_network_run_reports_bad_files(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("segments: 3\n")
    res = CliRunner().invoke(network_cli, ["run", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code != 0
    assert "Traceback" not in res.output and "bad.yaml" in res.output
