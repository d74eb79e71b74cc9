"""How thin must the wall be for a derived chamber to be bistable? A design study.

The derived chambers (the paper's outer dimensions, its 2 mm wall hanging from the
cylindrical side wall, Dragon Skin 30) are monostable at 45° (README, "Derived chamber
law"). This script keeps every outer dimension and the tilt and thins the whole wall
(membrane, side wall and cap; `derived_curve(..., wall_m=)`, as `pv-curve --law derived
--wall-mm T`), printing for each thickness the paper's two bistability criteria (negative
pressure, an enclosed area between the equilibrium and the isochoric snap path), the
onset, the first valley and the least pressure after the onset, the limit points, the
travel, and whether a reduced law in the apex exists (what trials need).

A sensitivity of the model, not a fit: nothing in the package uses it. Paths are cached
as every derived path is (`--no-cache` recomputes).

Usage: python scripts/wall_study.py [--chamber gripping contact] [--walls-mm 1.0 1.1 ... 2.0]
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from bistable_gripper.physics.axisym import first_peak, first_valley
from bistable_gripper.physics.tables import derived_curve


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--chamber", nargs="+", default=["gripping", "contact"])
    ap.add_argument("--walls-mm", type=float, nargs="+",
                    default=[round(1.0 + 0.1 * i, 1) for i in range(11)])
    ap.add_argument("--tilt-deg", type=float, default=45.0)
    ap.add_argument("--material", default="dragon-skin-30")
    ap.add_argument("--no-cache", action="store_true")
    args = ap.parse_args()
    t_all = time.perf_counter()
    print("| chamber | wall [mm] | onset [kPa] | first valley [kPa] | least after onset [kPa] "
          "| negative | area [mJ] | limit points | travel [mm] | law in the apex | time [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for chamber in args.chamber:
        for wall in args.walls_mm:
            t0 = time.perf_counter()
            d = derived_curve(chamber, args.material, args.tilt_deg, wall_m=wall * 1e-3,
                              cache=not args.no_cache)
            p = d.path.pressure_pa
            peak = first_peak(p)
            if peak is None:
                onset = valley = least = "–"
            else:
                onset = f"{p[peak] / 1e3:.2f}"
                valley = f"{p[first_valley(p, peak)] / 1e3:.2f}"
                least = f"{float(np.min(p[peak:])) / 1e3:.2f}"
            c = d.curve
            print(f"| {chamber} | {wall:.2f} | {onset} | {valley} | {least} | "
                  f"{'**yes**' if c.negative_pressure else 'no'} | "
                  f"{c.enclosed_area_j * 1e3:.3f} | {c.limit_points} | "
                  f"{d.travel_m * 1e3:.1f} | {'yes' if d.law is not None else 'no'} | "
                  f"{time.perf_counter() - t0:.1f} |", flush=True)
    print(f"({time.perf_counter() - t_all:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
