"""Static indentation of a flex sphere under a known force, against Hertz theory.

An Ecoflex 00-30 sphere (R = 15 mm, E and the flex's Poisson ratio) between a rigid
floor and a rigid plate pushed with F, no gravity, integrated to rest (``discrete``,
`bistable_gripper.sim.flex_check`). Hertz: each contact indents
delta = (9 F^2 / (16 E*^2 R))^(1/3), E* = E / (1 - nu^2). Measured: the sphere's own
flattening, (2R - its height) / 2 from its vertices (the contacts' penetration excluded),

* for gmsh tetrahedral balls graded from ``h_pole`` at the contact poles to ``h_far``
  (`flex_check.graded_sphere`), at 0.1 ms with contacts of time constant 0.2 ms;
* for MuJoCo's ``ellipsoid`` flexcomp (a mapped grid, full dofs, and the trials'
  trilinear 5^3 ball, whose deformation is global), at 1 ms and 0.1 ms::

    python scripts/flex_hertz.py [--forces-n 0.45 1.0] [--counts 5 7 9]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from bistable_gripper.physics.materials import get_material
from bistable_gripper.sim import flex, flex_check

R = 0.015
#: Graded meshes (h_pole, h_far) [m], coarse to fine.
MESHES = ((0.003, 0.006), (0.0015, 0.006), (0.0015, 0.004), (0.0007, 0.004), (0.003, 0.003))


def grid_indentation(count: int, dof: str, force: float, young: float, poisson: float,
                     timestep: float = 0.001, seconds: float = 0.8
                     ) -> tuple[float, float, float, int]:
    """The ``ellipsoid`` flexcomp pressed to rest: (flattening [m], deepest vertex below
    the floor [m], s per step, vertices); contacts of time constant twice the step."""
    sp = 2 * R / (count - 1)
    steps = round(seconds / timestep)
    tc = 2.0 * timestep
    xml = f"""<mujoco><option timestep="{timestep}" integrator="discrete" gravity="0 0 0"/>
<worldbody><geom type="plane" size="1 1 0.1" solref="{tc} 1"/>
<flexcomp name="ball" type="ellipsoid" count="{count} {count} {count}" spacing="{sp} {sp} {sp}"
          pos="0 0 {R}" dim="3" radius="0.0001" mass="0.015" dof="{dof}">
  <elasticity young="{young}" poisson="{poisson}" damping="0.002"/>
  <contact condim="1" solref="{tc} 1" selfcollide="none"/>
</flexcomp>
<body name="plate" pos="0 0 {2 * R + 0.0051}"><joint name="z" type="slide" axis="0 0 1"
      damping="2"/><geom type="box" size="0.03 0.03 0.005" mass="0.01" condim="1"
      solref="{tc} 1"/></body>
</worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    bid = m.body("plate").id
    t = time.perf_counter()
    for i in range(steps):
        d.xfrc_applied[bid, 2] = -force * min(1.0, i / (0.25 * steps))
        mujoco.mj_step(m, d)
    per_step = (time.perf_counter() - t) / steps
    v, n = m.flex_vertadr[0], m.flex_vertnum[0]
    z = d.flexvert_xpos[v:v + n, 2]
    return (2 * R - np.ptp(z)) / 2, -float(z.min()), per_step, int(n)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--forces-n", type=float, nargs="+", default=[0.45, 1.0])
    ap.add_argument("--counts", type=int, nargs="+", default=[5, 7, 9])
    ap.add_argument("--poisson", type=float, default=flex.POISSON)
    args = ap.parse_args()
    young = get_material("ecoflex-00-30").youngs_modulus_pa
    nu = args.poisson
    hertz = {f: flex_check.hertz_indentation(f, R, young, nu) for f in args.forces_n}
    print(f"Ecoflex 00-30 sphere R = {R * 1e3:g} mm, E = {young / 1e3:.1f} kPa, nu = {nu:g}; "
          "Hertz indentation per contact: "
          + ", ".join(f"{h * 1e3:.3f} mm at {f:g} N" for f, h in hertz.items()))
    cols = " | ".join(f"{f:g} N: flattening / Hertz" for f in args.forces_n)
    print(f"| flex | vertices | {cols} | step [ms] |")
    print("|---|---|" + "---|" * len(args.forces_n) + "---|")
    for hp, hf in MESHES:
        pts, tets = flex_check.graded_sphere(R, hp, hf)
        ratios, per = [], 0.0
        for f in args.forces_n:
            r = flex_check.press_sphere(pts, tets, f, poisson=nu, seconds=0.3)
            ratios.append(f"{r.flattening_m / hertz[f]:.3f}")
            per = r.seconds_per_step
        print(f"| gmsh {hp * 1e3:g} -> {hf * 1e3:g} mm (0.1 ms) | {len(pts)} | "
              f"{' | '.join(ratios)} | {per * 1e3:.2f} |", flush=True)
    for dt in (1e-3, 1e-4):
        rows = [(c, "full") for c in args.counts] + [(5, "trilinear")]
        for count, dof in rows:
            ratios, nv = [], 0
            for f in args.forces_n:
                flat, _pen, per, nv = grid_indentation(count, dof, f, young, nu, timestep=dt)
                ratios.append(f"{flat / hertz[f]:.3f}")
            print(f"| ellipsoid {dof} {count}^3 ({dt * 1e3:g} ms) | {nv} | "
                  f"{' | '.join(ratios)} | {per * 1e3:.2f} |", flush=True)


if __name__ == "__main__":
    main()
