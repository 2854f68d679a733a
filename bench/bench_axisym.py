"""Speed of the 2D axisymmetric solver on the coronary bench case (printed, never asserted).

Case: 70 % diameter stenosis, 10 mm cosine lesion, 3 mm vessel (5 D inlet, 15 D
outlet extension), blood at 1060 kg/m^3. Steps:

1. grid study (Newtonian, steady, mean hyperaemic flow) over mesh levels: the
   bench level is the coarsest whose pressure drop changes < 1 % under refinement;
2. at that level, a steady solve per rheology model: wall time, elements, unknowns;
3. at that level, one cardiac cycle of a hyperaemic inflow waveform per rheology:
   wall time, steps, time per step.

The hyperaemic inflow waveform is illustrative (not patient data): a coronary
flow with a systolic dip and a diastolic maximum, Q(t) = Q_mean [1 + 0.45 cos(2 pi
(t/T - 0.62)) + 0.15 cos(4 pi (t/T - 0.55))] at 70 bpm; Q_mean = 1.5 ml/s
(~90 ml/min, a hyperaemic LAD flow of the order reported for a 3 mm vessel), outlet
pressure 80 mmHg (its level does not change a rigid-wall incompressible solve).

Usage::

    .venv/bin/python bench/bench_axisym.py [--levels 0,1,2,3] [--steps-per-cycle N]
        [--rheology newtonian,power_law,carreau_yasuda,casson] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from research import axisym_grid_study as gs  # noqa: E402
from research.axisym_validation_cases import stenosis_case  # noqa: E402
from solver.rheology import default_model  # noqa: E402
from solver.units import ML_TO_M3, MMHG_TO_PA  # noqa: E402

Q_MEAN_M3_S = 1.5 * ML_TO_M3
HEART_RATE_BPM = 70.0
P_OUT_PA = 80.0 * MMHG_TO_PA


def hyperaemic_waveform(n: int = 401) -> tuple[np.ndarray, np.ndarray]:
    """(t [s], Q [m^3/s]) over one cycle, mean Q_MEAN_M3_S."""
    period = 60.0 / HEART_RATE_BPM
    t = np.linspace(0.0, period, n)
    s = t / period
    shape = 1.0 + 0.45 * np.cos(2 * np.pi * (s - 0.62)) + 0.15 * np.cos(4 * np.pi * (s - 0.55))
    return t, Q_MEAN_M3_S * shape


def main() -> None:
    from solver.axisym import AxisymSettings, solve_steady, solve_transient

    ap = argparse.ArgumentParser(description="2D axisymmetric solver bench")
    ap.add_argument("--levels", default="0,1,2,3")
    ap.add_argument("--rheology", default="newtonian,power_law,carreau_yasuda,casson")
    ap.add_argument(
        "--steps-per-cycle",
        type=int,
        default=None,
        help="time steps per cycle (default: AxisymSettings.time_steps_per_cycle)",
    )
    ap.add_argument("--level", type=int, default=None, help="skip the grid study, use this level")
    ap.add_argument("--no-transient", action="store_true")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()

    case = stenosis_case(70.0, 10.0, 3.0)
    sections = (case.upstream_section_m, case.downstream_section_m)
    print(
        f"case: {case.description}; Q_mean = {Q_MEAN_M3_S / ML_TO_M3:g} ml/s; load {os.getloadavg()}"
    )
    out: dict = {"case": case.description, "load_start": os.getloadavg()}

    if args.level is None:
        levels = [int(v) for v in args.levels.split(",")]
        study = gs.run_grid_study(
            case.geometry,
            Q_MEAN_M3_S,
            default_model("newtonian"),
            levels,
            tolerance=0.01,
            pressure_sections_m=sections,
            progress=lambda lv, lr: print(
                f"  level {lv}: {lr.n_elements} el, dp {lr.pressure_drop_pa:.1f} Pa, {lr.wall_time_s:.2f} s",
                flush=True,
            ),
        )
        print(study.table())
        level = study.recommended_level
        out["grid_study"] = study.to_dict()
    else:
        level = args.level
    print(f"\nbench level: {level}")
    out["level"] = level

    rows = []
    t_wave, q_wave = hyperaemic_waveform()
    for name in args.rheology.split(","):
        model = default_model(name)
        settings = AxisymSettings(mesh_level=level)
        t0 = time.perf_counter()
        res = solve_steady(case.geometry, Q_MEAN_M3_S, model, settings)
        steady_s = time.perf_counter() - t0
        dp = float(res.pressure_at(sections[0])) - float(res.pressure_at(sections[1]))
        row = {
            "rheology": name,
            "n_elements": res.n_elements,
            "n_unknowns": res.n_unknowns,
            "steady_wall_s": steady_s,
            "steady_dp_mmhg": dp / MMHG_TO_PA,
        }
        if not args.no_transient:
            tsettings = AxisymSettings(
                mesh_level=level,
                time_steps_per_cycle=args.steps_per_cycle or settings.time_steps_per_cycle,
            )
            t0 = time.perf_counter()
            tr = solve_transient(
                case.geometry,
                t_wave,
                q_wave,
                np.full_like(t_wave, P_OUT_PA),
                model,
                tsettings,
                cycles=1,
            )
            cycle_s = time.perf_counter() - t0
            n_steps = tsettings.time_steps_per_cycle
            dp_t = tr.pressure_at(sections[0]) - tr.pressure_at(sections[1])
            row.update(
                {
                    "cycle_wall_s": cycle_s,
                    "steps": n_steps,
                    "time_per_step_s": cycle_s / n_steps,
                    "linear_solves": int(tr.linear_solves),
                    "factorizations": int(tr.factorizations),
                    "mean_dp_mmhg": float(np.mean(dp_t)) / MMHG_TO_PA,
                    "peak_dp_mmhg": float(np.max(dp_t)) / MMHG_TO_PA,
                }
            )
        rows.append(row)
        print(json.dumps(row), flush=True)
    out["rows"] = rows
    out["load_end"] = os.getloadavg()

    print(
        "\n| rheology | elements | unknowns | steady [s] | dP steady [mmHg] | cycle [s] | steps "
        "| per step [s] | mean / peak dP cycle [mmHg] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        cyc = (
            f"{r['cycle_wall_s']:.1f} | {r['steps']} | {r['time_per_step_s']:.3f} | "
            f"{r['mean_dp_mmhg']:.2f} / {r['peak_dp_mmhg']:.2f}"
            if "cycle_wall_s" in r
            else "- | - | - | -"
        )
        print(
            f"| {r['rheology']} | {r['n_elements']} | {r['n_unknowns']} | {r['steady_wall_s']:.2f} | "
            f"{r['steady_dp_mmhg']:.2f} | {cyc} |"
        )
    print(f"load at end: {os.getloadavg()}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2, default=float))


if __name__ == "__main__":
    main()
