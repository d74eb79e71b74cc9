"""Material stiffness to direct solref: the static stiffness MuJoCo then produces."""

from __future__ import annotations

import mujoco
import pytest

from bistable_gripper.params import DEFAULT
from bistable_gripper.sim.contact import direct_solref, effective_mass, solimp

XML = """
<mujoco>
  <option timestep="0.0005" gravity="0 0 0"/>
  <worldbody>
    <geom name="wall" type="box" size="0.01 0.1 0.1" pos="0.02 0 0" priority="1" condim="1"/>
    <body name="base">
      <joint name="base_joint" type="slide" axis="-1 0 0" stiffness="3000" damping="2"/>
      <inertial pos="0 0 0" mass="{mb}" diaginertia="1e-6 1e-6 1e-6"/>
      <body name="pad">
        <joint name="pad_joint" type="slide" axis="1 0 0" damping="2"/>
        <inertial pos="0 0 0" mass="{mp}" diaginertia="1e-6 1e-6 1e-6"/>
        <geom type="sphere" size="0.009" pos="0 0 0" condim="1"/>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="pad_joint"/></actuator>
</mujoco>
"""


@pytest.mark.parametrize(("k", "mb", "mp"), [(100.0, 0.01, 0.005), (2000.0, 0.02, 0.003),
                                              (500.0, 0.0, 0.01)])
def test_static_stiffness_matches_material(k: float, mb: float, mp: float) -> None:
    xml = XML.format(mb=mb or 1e-9, mp=mp)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "wall")
    model.geom_solref[gid] = direct_solref(k, effective_mass(model, "pad"),
                                           DEFAULT.CONTACT_DAMPING_RATIO,
                                           DEFAULT.CONTACT_SOLIMP_D)
    model.geom_solimp[gid] = solimp(DEFAULT.CONTACT_SOLIMP_D)
    force = 0.2  # [N]
    for _ in range(40000):
        data.ctrl[0] = force
        mujoco.mj_step(model, data)
    assert data.ncon == 1
    assert force / -data.contact[0].dist == pytest.approx(k, rel=1e-6)
