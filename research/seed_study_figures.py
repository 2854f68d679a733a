"""Figures of the seed study, after the method paper's Figures 5, 8-11 (and 3, 6: grids).

- ``fig5_inflow.png``: the 1D lesion inflow handed to the 2D model, per severity;
- ``fig8_ffr_vs_severity.png``: FFR vs severity per model (1D beside);
- ``fig9_ifr_vs_severity.png``: iFR vs severity per model;
- ``fig10_lesion_length.png``: FFR and iFR vs severity for 10 and 30 mm;
- ``fig11_pressure_drop.png``: mean trans-lesion pressure drop vs severity per model;
- ``fig3_oned_grid.png`` / ``fig6_axisym_grid.png``: grid studies (:mod:`research.grid_studies`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from solver.indices import FFR_CUTOFF, IFR_CUTOFF, CutOff  # noqa: E402
from solver.vocabulary import Condition  # noqa: E402

if TYPE_CHECKING:
    from solver.pipeline.stages import OneDStage
    from solver.results import CaseResult, IndexSet

Geometry = tuple[float, float]
"""A study geometry: (severity %, lesion length mm)."""


class Study(Protocol):
    """What the figures read of a :class:`research.seed_study.SeedStudy` (a protocol:
    that module imports this one, so this one may not import it back)."""

    @property
    def basis(self) -> str: ...

    @property
    def fidelity(self) -> str: ...

    @property
    def lengths_mm(self) -> tuple[float, ...]: ...

    @property
    def rheologies(self) -> tuple[str, ...]: ...


MODEL_STYLE = {
    "newtonian": ("C0", "o"),
    "power_law": ("C1", "s"),
    "carreau_yasuda": ("C2", "^"),
    "casson": ("C3", "D"),
}


def _row(res: CaseResult, cond: str, fid: str, rh: str) -> IndexSet | None:
    for r in res.indices:
        if (r.condition, r.fidelity, r.rheology) == (cond, fid, rh):
            return r
    return None


def _series(
    results: dict[Geometry, CaseResult], length: float, cond: str, fid: str, rh: str, attr: str
) -> tuple[list[float], list[float]]:
    xs: list[float] = []
    ys: list[float] = []
    for (sev, seg_len), res in sorted(results.items()):
        if seg_len != length:
            continue
        r = _row(res, cond, fid, rh)
        if r is not None and getattr(r, attr) is not None:
            xs.append(sev)
            ys.append(getattr(r, attr))
    return xs, ys


def _models(study: Study) -> list[str]:
    return list(study.rheologies) if study.fidelity == "1d+2d" else []


def _vs_severity(
    study: Study,
    results: dict[Geometry, CaseResult],
    path: Path,
    cond: str,
    attr: str,
    ylabel: str,
    cut: CutOff | None = None,
) -> None:
    length = study.lengths_mm[0]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for m in _models(study):
        c, mk = MODEL_STYLE.get(m, ("k", "o"))
        xs, ys = _series(results, length, cond, "1d+2d", m, attr)
        ax.plot(xs, ys, marker=mk, color=c, label=f"2D {m}")
    xs, ys = _series(results, length, cond, "1d", "newtonian", attr)
    ax.plot(xs, ys, "k--", marker="x", label="1D (Newtonian)")
    if cut is not None:
        ax.axhspan(cut.grey_low, cut.grey_high, color="0.9", label=f"{cut.name} grey zone")
        ax.axhline(cut.threshold, color="0.5", lw=0.8)
    ax.set_xlabel(f"severity (% {study.basis})")
    ax.set_ylabel(ylabel)
    ax.set_title(f"{ylabel} vs severity, {length:g} mm lesion")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig5_inflow(study: Study, onedst: dict[Geometry, OneDStage], path: Path) -> None:
    length = study.lengths_mm[0]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=False)
    for ax, cond in zip(axes, (Condition.REST, Condition.HYPERAEMIA), strict=True):
        for i, ((sev, seg_len), st) in enumerate(sorted(onedst.items())):
            if seg_len != length:
                continue
            tr = st.traces[cond]
            ax.plot(tr.t_s, tr.q_inflow_m3_s * 1e6, color=f"C{i}", label=f"{sev:g} %")
        ax.set_title(f"1D lesion inflow to the 2D model, {cond}, {length:g} mm")
        ax.set_xlabel("time in cycle (s)")
        ax.set_ylabel("flow (ml/s)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig10_length(study: Study, results: dict[Geometry, CaseResult], path: Path) -> None:
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    fid, rh = ("1d+2d", "newtonian") if "newtonian" in _models(study) else ("1d", "newtonian")
    for ax, cond, attr, name, cut in (
        (axes[0], "hyperaemia", "ffr", "FFR", FFR_CUTOFF),
        (axes[1], "rest", "ifr", "iFR", IFR_CUTOFF),
    ):
        for j, length in enumerate(study.lengths_mm):
            xs, ys = _series(results, length, cond, fid, rh, attr)
            ax.plot(xs, ys, marker="os"[j % 2], color=f"C{j}", label=f"{length:g} mm")
        ax.axhspan(cut.grey_low, cut.grey_high, color="0.9")
        ax.set_xlabel(f"severity (% {study.basis})")
        ax.set_ylabel(name)
        ax.set_title(f"{name} vs severity by lesion length ({'2D' if fid != '1d' else '1D'} {rh})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def study_figures(
    study: Study,
    results: dict[Geometry, CaseResult],
    onedst: dict[Geometry, OneDStage],
    out_dir: Path,
) -> list[Path]:
    """Write the study's figures; returns their paths."""
    paths = []
    if onedst:
        p = out_dir / "fig5_inflow.png"
        fig5_inflow(study, onedst, p)
        paths.append(p)
    if results:
        for name, cond, attr, label, cut in (
            ("fig8_ffr_vs_severity.png", "hyperaemia", "ffr", "FFR", FFR_CUTOFF),
            ("fig9_ifr_vs_severity.png", "rest", "ifr", "iFR", IFR_CUTOFF),
            (
                "fig11_pressure_drop.png",
                "hyperaemia",
                "mean_pressure_drop_mmhg",
                "mean pressure drop at hyperaemia (mmHg)",
                None,
            ),
        ):
            p = out_dir / name
            _vs_severity(study, results, p, cond, attr, label, cut)
            paths.append(p)
        p = out_dir / "fig10_lesion_length.png"
        fig10_length(study, results, p)
        paths.append(p)
    return [p for p in paths if p.exists()]
