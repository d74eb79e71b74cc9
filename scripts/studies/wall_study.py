"""How thin must the wall (or the membrane alone) be for a derived chamber to be bistable?

Answer: thinning the whole wall (45°, Dragon Skin 30), the gripping chamber is bistable by
both of the paper's criteria for walls up to 1.2 mm and encloses an area up to 1.4 mm, and
is monostable from 1.5 mm; its onset grows about as t² (1.34 kPa at 1 mm, 5.36 at 2 mm), so
a bistable wall snaps at ≤ 2.1 kPa, and the contact chamber never reaches negative pressure
or an area. Thinning only the membrane under the 2 mm side wall (1.0, 1.2, 1.5, 2.0 mm:
onset 2.56, 2.99, 3.76, 5.36 kPa) gives no negative pressure down to 1 mm and an area only
at 1.0–1.1 mm (0.17 and 0.02 mJ). These thresholds are the n = 6 tables'; on a converged
mesh the valley's zero moves to about 1.5 mm (uniform wall) and about 1.2 mm (membrane under
the 2 mm wall). (docs/derived.md)

Reproduce: python scripts/studies/wall_study.py (then again with --vary membrane)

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

Usage: python scripts/studies/wall_study.py [--chamber gripping contact] [--vary {wall,membrane}]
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
