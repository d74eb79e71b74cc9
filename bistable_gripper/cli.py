"""Command line: ``bistable-gripper <command>`` (see DESIGN.md, "Command line").

Lengths in mm, pressures in kPa, volumes in mm^3 on the command line and in JSON.
Exit codes: 0 done; 2 bad input (one line on stderr naming the value and the valid
choices, nothing written); 3 the simulation diverged or broke an invariant.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from bistable_gripper import params
from bistable_gripper.chamber import CHAMBER_NAMES
from bistable_gripper.exceptions import (
    BistableGripperError,
    ConfigError,
    DivergenceError,
    InvalidNameError,
)
from bistable_gripper.materials import BLOCK_NAMES, MATERIALS

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit code 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def _plot_path(value: str | None) -> Path | None:
    """Checks a --plot path before any work: .png, existing writable folder."""
    if value is None:
        return None
    path = Path(value)
    if path.suffix.lower() != ".png":
        raise ConfigError(f"--plot {value!r} must end in .png")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ConfigError(f"--plot {value!r}: folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise ConfigError(f"--plot {value!r}: folder {str(folder)!r} is not writable")
    return path


def _downsample(x: np.ndarray, y: np.ndarray, step: float) -> tuple[list[float], list[float]]:
    """Keeps one sample per ``step`` of x (plus the last), for compact JSON traces."""
    keep = [0]
    for i in range(1, len(x)):
        if abs(x[i] - x[keep[-1]]) >= step:
            keep.append(i)
    if keep[-1] != len(x) - 1:
        keep.append(len(x) - 1)
    return [float(x[i]) for i in keep], [float(y[i]) for i in keep]


def _r(v: float | None, nd: int = 6) -> float | None:
    return None if v is None else round(float(v), nd)


def cmd_pv_curve(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.chamber import make_law
    from bistable_gripper.pvcurve import pv_curve

    plot = _plot_path(args.plot)
    tilt = args.tilt_deg
    law = make_law(args.chamber, args.material, tilt)  # validates all three
    curve = pv_curve(law)
    ev = [float(v) for v in curve.volume_m3 * 1e9]
    ep = [float(v) for v in curve.pressure_pa / 1e3]
    out = {
        "chamber": args.chamber,
        "tilt_deg": tilt,
        "material": args.material,
        "c10_kpa": law.c10 / 1e3,
        "peak_pressure_kpa": _r(curve.peak_pressure_pa and curve.peak_pressure_pa / 1e3),
        "valley_pressure_kpa": _r(curve.valley_pressure_pa and curve.valley_pressure_pa / 1e3),
        "negative_pressure": curve.negative_pressure,
        "enclosed_area_mj": curve.enclosed_area_j * 1e3,
        "limit_points": curve.limit_points,
        "bistable": curve.bistable,
        "snap_jumps": [{"volume_mm3": j.volume_m3 * 1e9,
                        "from_pressure_kpa": j.pressure_from_pa / 1e3,
                        "to_pressure_kpa": j.pressure_to_pa / 1e3,
                        "energy_released_mj": j.energy_released_j * 1e3} for j in curve.jumps],
        "equilibrium": {"volume_mm3": [*ev[::4], ev[-1]], "pressure_kpa": [*ep[::4], ep[-1]]},
        "snap": {"volume_mm3": [float(v) for v in curve.snap_volume_m3[::4] * 1e9],
                 "pressure_kpa": [float(v) for v in curve.snap_pressure_pa[::4] / 1e3]},
    }
    if plot is not None:
        from bistable_gripper.plots import plot_pv_curve

        plot_pv_curve(curve, f"{args.chamber} chamber, {args.material}, tilt {tilt:g}°", plot)
    return out


def cmd_bench_chamber(args: argparse.Namespace) -> dict[str, Any]:
    from bistable_gripper.bench import BenchConfig, run_bench

    block = None if args.block == "none" else args.block
    if block is not None and block not in BLOCK_NAMES:
        raise InvalidNameError("block", args.block, (*BLOCK_NAMES, "none"))
    for flag, value in (("--gap-mm", args.gap_mm), ("--flow-mm3-per-s", args.flow_mm3_per_s),
                        ("--volume-mm3", args.volume_mm3)):
        if not math.isfinite(value) or value <= 0:
            raise ConfigError(f"{flag} {value!r} must be a finite number > 0")
    plot = _plot_path(args.plot)
    t0 = time.perf_counter()
    cfg = BenchConfig(block=block, gap_m=args.gap_mm * 1e-3,
                      flow_m3_s=args.flow_mm3_per_s * 1e-9, volume_m3=args.volume_mm3 * 1e-9)
    res = run_bench(cfg)
    wall = time.perf_counter() - t0
    vol, pres = _downsample(res.injected_m3 * 1e9, res.pressure_pa / 1e3, 5.0)
    e1, e2 = res.phase_end_volume_m3
    out = {
        "block": args.block,
        "gap_mm": args.gap_mm,
        "flow_mm3_per_s": args.flow_mm3_per_s,
        "volume_mm3": vol,
        "pressure_kpa": pres,
        "phase_end_volume_mm3": [_r(e1 and e1 * 1e9, 3), _r(e2 and e2 * 1e9, 3)],
        "pressure_at_3500_mm3_kpa": res.pressure_at_reading_pa / 1e3,
        "block_stiffness_n_per_m": res.block_stiffness_n_per_m,
        "beam_stiffness_n_per_m": res.beam_stiffness_n_per_m,
        "volume_error_rel": res.volume_error_rel,
        "timestep_ms": cfg.timestep_s * 1e3,
        "wall_time_s": wall,
    }
    if plot is not None:
        from bistable_gripper.plots import plot_bench

        plot_bench(res, plot)
    return out


def _summary(out: dict[str, Any]) -> str:
    skip = {"equilibrium", "snap", "volume_mm3", "pressure_kpa", "snap_jumps"}
    return "\n".join(f"{k:28s} {v}" for k, v in out.items() if k not in skip)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="bistable-gripper",
                 description="Simulate a source-free bistable fluidic gripper in MuJoCo.")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    pv = sub.add_parser("pv-curve", help="pressure-volume design curve of one chamber")
    pv.add_argument("--chamber", default="gripping", help=f"one of {', '.join(CHAMBER_NAMES)}")
    pv.add_argument("--tilt-deg", type=_number, default=params.DESIGN_TILT_DEG,
                    help="membrane tilt angle [deg], in (0, 90)")
    pv.add_argument("--material", default="dragon-skin-30",
                    help=f"chamber silicone: {', '.join(MATERIALS)}")
    pv.add_argument("--plot", metavar="FILE.png", help="write the P-V figure")
    pv.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    pv.set_defaults(func=cmd_pv_curve)

    bc = sub.add_parser("bench-chamber", help="syringe bench of one gripping chamber")
    bc.add_argument("--block", required=True,
                    help=f"block material: {', '.join(BLOCK_NAMES)}, or none")
    bc.add_argument("--gap-mm", type=_number, default=params.BENCH_GAP * 1e3,
                    help="chamber-block gap [mm]")
    bc.add_argument("--flow-mm3-per-s", type=_number, default=params.BENCH_FLOW * 1e9,
                    help="syringe flow [mm^3/s]")
    bc.add_argument("--volume-mm3", type=_number, default=params.BENCH_VOLUME * 1e9,
                    help="injected volume at which to stop [mm^3]")
    bc.add_argument("--plot", metavar="FILE.png", help="write the P-V figure with phases")
    bc.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    bc.set_defaults(func=cmd_bench_chamber)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code."""
    args = build_parser().parse_args(argv)
    try:
        out = args.func(args)
    except DivergenceError as exc:
        print(f"bistable-gripper: diverged: {exc}", file=sys.stderr)
        return 3
    except (ConfigError, BistableGripperError) as exc:
        print(f"bistable-gripper: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(out, allow_nan=False))
    else:
        print(_summary(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
