"""Report figures (PNG) for the design and bench commands. Imported only when plotting."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from bistable_gripper.bench import READING_VOLUME, BenchResult
from bistable_gripper.pvcurve import PVCurve

__all__ = ["plot_bench", "plot_pv_curve"]


def _save(fig: plt.Figure, path: Path) -> None:
    """Writes atomically: a temporary name beside the target, then a rename."""
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        fig.savefig(tmp, dpi=150, format="png")
        tmp.replace(path)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()


def plot_pv_curve(curve: PVCurve, title: str, path: Path) -> None:
    """Pressure–volume figure: equilibrium path, snap path, enclosed area, limit points."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    v = curve.volume_m3 * 1e9
    p = curve.pressure_pa / 1e3
    ax.plot(v, p, color="tab:blue", lw=1.8, label="equilibrium path (arc length)")
    ax.plot(curve.snap_volume_m3 * 1e9, curve.snap_pressure_pa / 1e3, color="tab:red", lw=1.4,
            ls="--", label="snap path (volume controlled)")
    for j in curve.jumps:
        mask = (curve.x_m >= j.x_from_m) & (curve.x_m <= j.x_to_m)
        ax.fill_betweenx(p[mask], v[mask], j.volume_m3 * 1e9, color="tab:orange", alpha=0.35,
                         label=f"enclosed area {j.energy_released_j * 1e3:.3g} mJ")
        ax.annotate("isochoric snap", (j.volume_m3 * 1e9, 0.5 * (j.pressure_from_pa
                                                                 + j.pressure_to_pa) / 1e3),
                    xytext=(12, 0), textcoords="offset points", fontsize=8)
    if curve.peak_pressure_pa is not None:
        i = int(np.argmax(curve.pressure_pa == curve.peak_pressure_pa))
        ax.plot(v[i], p[i], "k^", ms=6, label=f"onset p_s = {curve.peak_pressure_pa / 1e3:.2f} kPa")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("cavity volume change ΔV [mm³]")
    ax.set_ylabel("pressure p [kPa]")
    crit = (f"negative pressure: {'yes' if curve.negative_pressure else 'no'}; "
            f"enclosed area: {'yes' if curve.enclosed_area_j > 0 else 'no'}; "
            f"limit points: {curve.limit_points}")
    ax.set_title(f"{title}\n{crit}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    _save(fig, path)


def plot_bench(result: BenchResult, path: Path) -> None:
    """Bench figure: pressure against injected volume with the three phases marked."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    v = result.injected_m3 * 1e9
    p = result.pressure_pa / 1e3
    ax.plot(v, p, color="tab:blue", lw=1.5)
    end1, end2 = result.phase_end_volume_m3
    edges = [0.0, end1 * 1e9 if end1 else None, end2 * 1e9 if end2 else None, float(v[-1])]
    names = ["I", "II", "III"]
    colors = ["tab:green", "tab:orange", "tab:purple"]
    for k in range(3):
        lo, hi = edges[k], edges[k + 1]
        if lo is None or hi is None or hi <= lo:
            continue
        ax.axvspan(lo, hi, color=colors[k], alpha=0.12)
        ax.text(0.5 * (lo + hi), 0.96, names[k], transform=ax.get_xaxis_transform(),
                ha="center", va="top", fontsize=11, weight="bold")
    ax.axvline(READING_VOLUME * 1e9, color="0.3", ls=":", lw=1)
    ax.plot(READING_VOLUME * 1e9, result.pressure_at_reading_pa / 1e3, "ko", ms=5)
    ax.annotate(f"{result.pressure_at_reading_pa / 1e3:.1f} kPa at 3500 mm³",
                (READING_VOLUME * 1e9, result.pressure_at_reading_pa / 1e3),
                xytext=(-120, 10), textcoords="offset points", fontsize=8)
    block = result.config.block or "no block (free snap)"
    ax.set_title(f"syringe bench: gripping chamber, {block}\n"
                 "I: before contact  II: contact and snap-through  III: pressurisation",
                 fontsize=9)
    ax.set_xlabel("injected volume [mm³]")
    ax.set_ylabel("chamber pressure [kPa]")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    _save(fig, path)
