"""Silicone materials: chamber C10 and block moduli, with their sources."""

from __future__ import annotations

from dataclasses import dataclass

from bistable_gripper.exceptions import InvalidNameError

__all__ = ["MATERIALS", "Material", "get_material"]

_PSI = 6894.757  # [Pa] per psi.


@dataclass(frozen=True)
class Material:
    """A silicone casting material.

    Attributes:
        name: Command-line name.
        c10_pa: Neo-Hookean C10 [Pa] used for chambers made of it.
        youngs_modulus_pa: Small-strain modulus [Pa] used for blocks and objects made of it.
        density_kg_m3: Density [kg/m^3].
        source: Where the numbers come from.
    """

    name: str
    c10_pa: float
    youngs_modulus_pa: float
    density_kg_m3: float
    source: str


# Incompressible neo-Hookean: E = 6 C10 (docs/facts.md "Check"). Where the paper gives C10 it is
# used for chambers; blocks use the datasheet 100 % modulus as E.
MATERIALS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("ecoflex-gel-2", 5.0 * _PSI / 6.0, 5.0 * _PSI, 1040.0,
           "estimated: Shore 000-34 is below Ecoflex 00-10 (8 psi); 5 psi (34 kPa) taken by "
           "scaling the 00-10/00-30 modulus ratio per Shore step; C10 = E/6"),
        Material("ecoflex-00-10", 8.0 * _PSI / 6.0, 8.0 * _PSI, 1040.0,
           "datasheet: Ecoflex 00-10, 100 % modulus 8 psi (55 kPa); C10 = E/6"),
        Material("ecoflex-00-30", 0.0115e6, 10.0 * _PSI, 1070.0,
           "paper §II-B: C10 = 0.0115 MPa; datasheet: 100 % modulus 10 psi (69 kPa)"),
        Material("dragon-skin-20", 49.0 * _PSI / 6.0, 49.0 * _PSI, 1080.0,
           "datasheet: Dragon Skin 20, 100 % modulus 49 psi (338 kPa); C10 = E/6"),
        Material("dragon-skin-30", 0.1e6, 86.0 * _PSI, 1080.0,
           "paper §II-B: C10 = 0.1 MPa ('Dragon Skin 00-30'); datasheet: 86 psi (593 kPa)"),
        Material("sil-950", 0.4e6, 6.0 * 0.4e6, 1250.0,
           "paper §II-B: C10 = 0.4 MPa; E = 6 C10 (derived, no block of it in the paper)"),
    )
}

BLOCK_NAMES = ("ecoflex-gel-2", "ecoflex-00-10", "ecoflex-00-30", "dragon-skin-20",
               "dragon-skin-30")


def get_material(name: str) -> Material:
    """Returns the material called ``name``.

    Raises:
        InvalidNameError: If the name is unknown; the message lists the valid names.
    """
    try:
        return MATERIALS[name]
    except KeyError:
        raise InvalidNameError("material", name, MATERIALS) from None
