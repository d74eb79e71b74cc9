"""How thin must the wall (or the membrane alone) be for a derived chamber to be bistable?

The derived chambers (the paper's outer dimensions, its 2 mm wall hanging from the
cylindrical side wall, Dragon Skin 30) are monostable at 45° (README, "Derived chamber
law"). This script keeps every outer dimension and the tilt and thins the whole wall
(membrane, side wall and cap; `derived_curve(..., wall_m=)`, as `pv-curve --law derived
--wall-mm T`), printing for each thickness the paper's two bistability criteria (negative
pressure, an enclosed area between the equilibrium and the isochoric snap path), the
onset, the first valley and the least pressure after the onset, the limit points, the
travel, and whether a reduced law in the apex exists (what trials need).

``--vary membrane`` keeps the side wall at ``--side-wall-mm`` (the paper's 2 mm) and thins
only the membrane and the cap (`derived_curve(..., membrane_m=)`, ``--membrane-mm``): the
paper meshes "the thinnest wall" with four elements, which suggests walls of more than
one thickness, though it gives only the 2 mm one.

A sensitivity of the model, not a fit: nothing in the package uses it. Paths are cached
as every derived path is (`--no-cache` recomputes).

Usage: python scripts/wall_study.py [--chamber gripping contact] [--vary {wall,membrane}]
                                    [--values-mm 1.0 1.1 ... 2.0] [--side-wall-mm 2]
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
    ap.add_argument("--vary", choices=("wall", "membrane"), default="wall")
    ap.add_argument("--values-mm", type=float, nargs="+",
                    default=[round(1.0 + 0.1 * i, 1) for i in range(11)])
    ap.add_argument("--side-wall-mm", type=float, default=2.0)
    ap.add_argument("--tilt-deg", type=float, default=45.0)
    ap.add_argument("--material", default="dragon-skin-30")
    ap.add_argument("--no-cache", action="store_true")
    args = ap.parse_args()
    t_all = time.perf_counter()
    col = "wall [mm]" if args.vary == "wall" else f"membrane [mm] (wall {args.side_wall_mm:g})"
    print(f"| chamber | {col} | onset [kPa] | first valley [kPa] | least after onset [kPa] "
          "| negative | area [mJ] | limit points | travel [mm] | law in the apex | time [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for chamber in args.chamber:
        for wall in args.values_mm:
            t0 = time.perf_counter()
            geo = ({"wall_m": wall * 1e-3} if args.vary == "wall" else
                   {"wall_m": args.side_wall_mm * 1e-3, "membrane_m": wall * 1e-3})
            d = derived_curve(chamber, args.material, args.tilt_deg, cache=not args.no_cache,
                              **geo)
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
