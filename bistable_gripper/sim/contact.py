"""Material stiffness to MuJoCo contact parameters.

The stiffness itself comes from one law, `bistable_gripper.physics.indentation`
(`pad_contact_stiffness`); this module turns it into MuJoCo's solref and solimp.

Direct ``solref="-K -B"`` is mass-normalised: with a constant impedance ``d``
(``solimp="d d ..."``) a contact row of effective mass ``m_eff`` behaves as a spring of
``k = K m_eff / (1 - d)`` [N/m] (measured in tests/test_contact.py against the static
penetration under a known force). So a material stiffness ``k`` maps to
``K = k (1 - d) / m_eff``. The row's own dynamics are ``r'' + d B r' + d K r = (1 - d) a0``
(MuJoCo's constraint model), so a damping ratio ``zeta`` needs ``B = 2 zeta sqrt(K / d)``
(tests/test_contact.py checks the rebound of a critically damped row).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import mujoco

from bistable_gripper.exceptions import ModelError, check_finite

if TYPE_CHECKING:
    from bistable_gripper.params import GripperParams

__all__ = ["direct_solref", "effective_mass", "model_solref", "resolvable_stiffness", "solimp"]


def solimp(d: float) -> tuple[float, float, float, float, float]:
    """Constant-impedance solimp (d0 = dmax = d) so the contact is a linear spring (d: the
    model's ``CONTACT_SOLIMP_D``)."""
    return (d, d, 0.001, 0.5, 2.0)


def resolvable_stiffness(effective_mass_kg: float, timestep_s: float,
                         d: float) -> float:
    """The stiffest contact a row of mass m_eff resolves at a timestep [N/m].

    MuJoCo's own rule (``refsafe``, applied to its positive solref): a constraint row's
    time constant must be at least two timesteps. The row rings at ``sqrt(d K)``, so the
    rule is ``d K <= 1 / (2 h)^2``; with ``K = k (1 - d) / m_eff`` that is
    ``k <= m_eff / (4 d (1 - d) h^2)`` (16 kN/m for a 3 g pad at 1 ms).
    """
    m = check_finite("effective_mass_kg", effective_mass_kg, positive=True, unit="kg")
    h = check_finite("timestep_s", timestep_s, positive=True, unit="s")
    return m / (4.0 * d * (1.0 - d) * h * h)


def direct_solref(stiffness_n_per_m: float, effective_mass_kg: float,
                  damping_ratio: float, d: float,
                  timestep_s: float | None = None) -> tuple[float, float]:
    """Direct (negative) solref for a physical stiffness [N/m] on a row of mass m_eff [kg].

    ``damping_ratio`` and ``d`` are the model's ``CONTACT_DAMPING_RATIO`` and
    ``CONTACT_SOLIMP_D`` (the constant impedance of `solimp`).

    With ``timestep_s`` a stiffness beyond what the step resolves is limited to
    `resolvable_stiffness` (MuJoCo's refsafe rule, which its direct solref skips): used
    for the membranes' end stops only, an internal part. An object's contact is never
    limited silently: past the stable limit a trial is refused (`sim.stability`).
    """
    k = check_finite("stiffness_n_per_m", stiffness_n_per_m, positive=True, unit="N/m")
    m = check_finite("effective_mass_kg", effective_mass_kg, positive=True, unit="kg")
    if timestep_s is not None:
        k = min(k, resolvable_stiffness(m, timestep_s, d))
    big_k = k * (1.0 - d) / m
    big_b = 2.0 * damping_ratio * math.sqrt(big_k / d)
    return (-big_k, -big_b)


def model_solref(stiffness_n_per_m: float, effective_mass_kg: float, params: GripperParams,
                 timestep_s: float | None = None) -> tuple[float, float]:
    """`direct_solref` with the model's contact damping ratio and impedance."""
    return direct_solref(stiffness_n_per_m, effective_mass_kg, params.CONTACT_DAMPING_RATIO,
                         params.CONTACT_SOLIMP_D, timestep_s)


def effective_mass(model: mujoco.MjModel, body_a: str, body_b: str | None = None) -> float:
    """Effective mass MuJoCo assigns to a contact row between two bodies [kg].

    MuJoCo scales a soft contact's regularisation with an *approximate* inverse mass of
    the row, the sum of the bodies' translational ``body_invweight0`` (computed at
    ``qpos0``), not the exact ``J M^-1 J^T``. The direct solref must use the same number
    for the contact to have the intended stiffness (tests/test_contact.py checks the
    static stiffness).

    Args:
        model: Compiled model.
        body_a: One body of the pair.
        body_b: The other body, or None for a static one (world).
    """
    inv = 0.0
    for name in (body_a, body_b):
        if name is None:
            continue
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid < 0:
            raise ModelError(f"body {name!r} is not in the model")
        inv += float(model.body_invweight0[bid, 0])
    if not inv > 0:
        raise ModelError(f"bodies {body_a!r}, {body_b!r} cannot move: no effective mass")
    return 1.0 / inv
