"""Every physical constant of the reduced model, in SI units, with its source.

Sources are written beside each constant: ``paper §...`` (the source paper,
``../shared/paper``), ``FACTS.md``, ``datasheet`` (Smooth-On or Bambu Lab technical
data sheets), ``fitted`` (set by ``scripts/calibrate.py`` from a named paper figure;
the script prints the fit and its residuals) or ``chosen: <reason>`` where the paper
is silent.
"""

from __future__ import annotations

import math

# --- Fluid -----------------------------------------------------------------------------
WATER_DENSITY = 1000.0  # [kg/m^3] paper §II-B (FE fluid).
WATER_BULK_MODULUS = 2.0e9  # [Pa] paper §II-B (FE fluid, 2000 MPa).
WATER_VISCOSITY = 1.0e-3  # [Pa s] chosen: water at 20 °C (paper is silent).
ATMOSPHERIC_PRESSURE = 101_325.0  # [Pa] chosen: standard atmosphere (air-fraction gas law).

# --- Tubes -----------------------------------------------------------------------------
TUBE_INNER_DIAMETER = 2.0e-3  # [m] paper §III-A: silicone tube OD 3 mm, ID 2 mm.
TUBE_LENGTH_CONTACT = 0.05  # [m] chosen: contact chamber to the T-junction on the palm.
TUBE_LENGTH_GRIPPING = 0.08  # [m] chosen: T-junction along a fixture to its chamber.

# --- Chamber geometry (paper §II-A; FACTS.md "The device") ------------------------------
WALL_THICKNESS = 2.0e-3  # [m] paper §II-A, both chambers.
GRIPPING_R = 30.0e-3  # [m] paper §II-A, gripping chamber R.
GRIPPING_r = 13.0e-3  # [m] paper §II-A, gripping chamber r.
# axisym.gripping_profile reads R and r as the outer and cap *diameters*, so w = (R - r)/2
# is the membrane's radial width (its "slant" reading takes w as the slant instead).
GRIPPING_w = 8.5e-3  # [m] paper §II-A, gripping chamber w.
GRIPPING_m = 8.0e-3  # [m] paper §II-A, gripping chamber m (read as the cavity height).
GRIPPING_z = 7.5e-3  # [m] paper §II-A, gripping chamber z (read as the pad on the cap; not meshed).
CONTACT_a = 35.0e-3  # [m] paper §II-A, contact chamber a.
CONTACT_b = 20.0e-3  # [m] paper §II-A, contact chamber b.
CONTACT_c = 12.0e-3  # [m] paper §II-A, contact chamber c.
DESIGN_TILT_DEG = 45.0  # [deg] paper §II-C: the chosen tilt of both chambers.

# Snap travel of the gripping membrane: the stable snapped state of the reduced
# coordinate sits here. FACTS.md: "about 1 cm (max deformation during snap-through)".
GRIPPING_TRAVEL = 10.0e-3  # [m]
# Swept volume per unit membrane travel (dV/dx) of the gripping chamber. fitted:
# scripts/calibrate.py, to the bench's end of phase II at about 3500 mm^3 (FACTS.md).
GRIPPING_SWEPT_AREA = 280.0e-6  # [m^2]
# The contact chamber's travel and swept area. chosen: pushed home, its snapped volume
# closes both gripping chambers through their full travel plus a 5 % margin (the paper's
# device does; a, b, c alone do not give the swept volume), so the grasp window's lower
# edge is gap - 2 x travel. Travel = c (12 mm).
CONTACT_VOLUME_MARGIN = 0.05  # [-] chosen.
CONTACT_TRAVEL = CONTACT_c  # [m]
CONTACT_SWEPT_AREA = (2.0 * GRIPPING_SWEPT_AREA * GRIPPING_TRAVEL * (1.0 + CONTACT_VOLUME_MARGIN)
                      / CONTACT_TRAVEL)  # [m^2], 490 mm^2
# Pressure scale of the contact chamber's law relative to the gripping chamber's [-].
# chosen: the contact membrane spans b = 20 mm against the gripping chamber's R = 30 mm, and
# a shallow shell's snap pressure at fixed wall and rise grows at least as 1 / span, so its
# snap-back threshold is 1.5 x 6 = 9 kPa: above the ~6 kPa a stiff object holds, so a
# pressed-home contact chamber does not re-snap and push the object out.
CONTACT_PRESSURE_SCALE = 1.5
# Cavity volume at rest, used only for the air fraction and the liquid's compressibility.
# chosen: a disc of radius R and height 10 mm (gripping), a x b x c box (contact).
GRIPPING_CAVITY_VOLUME = math.pi * GRIPPING_R**2 * 10.0e-3  # [m^3]
CONTACT_CAVITY_VOLUME = CONTACT_a * CONTACT_b * CONTACT_c  # [m^3]

# --- Chamber law (reduced, see chamber.py) -------------------------------------------
# The dimensionless pressure template f(xi) = p / C10 of the membrane coordinate
# xi = x / travel is a blend of a bistable 45° template and a monostable (bending-
# dominated, shallow cone) template, with weight lam(beta) = (sin beta / sin 45°)^n.
# Knots are (xi, f, df/dxi). chosen: shapes read qualitatively off the paper's Fig. 3
# (peak, sharp drop, shallow negative valley, stiffening after inversion) and Fig. 4a.
# The peak value (0.06 C10 = 6 kPa in Dragon Skin 30) is fitted to FACTS.md's ~6 kPa
# critical pressure.
TEMPLATE_BISTABLE = (
    (0.00, 0.000, 0.55),
    (0.16, 0.060, 0.00),  # snap-through onset (peak), fitted: 6 kPa / C10(DS30).
    (0.27, -0.018, 0.00),  # negative valley: the bistability criterion (2).
    (0.70, -0.010, 0.02),
    (1.00, 0.000, 0.05),  # second stable state (snapped): p = 0 at x = travel.
    (1.25, 0.020, 0.15),
)
TEMPLATE_MONOSTABLE = (
    (0.00, 0.000, 0.30),
    (0.16, 0.036, 0.09),
    (0.27, 0.044, 0.04),
    (0.70, 0.054, 0.02),
    (1.00, 0.062, 0.06),
    (1.25, 0.095, 0.20),
)
# Curvature d2f/dxi2 of the stiffening continuation beyond the last knot. chosen: the
# inverted membrane stretches; keeps the law monotone and finite for any travel.
TEMPLATE_TAIL_CURVATURE = 1.0
# Exponent of the tilt weight. chosen: the bistable (stretching) energy of a shallow
# conical shell grows with a high power of its rise; n = 6 places the paper's
# thresholds (area from 40°, negative pressure only at 45°) between the grid angles.
TILT_EXPONENT = 6.0
# Wall compliance of a chamber, dimensionless: C_w = WALL_COMPLIANCE_FACTOR * V_ref / C10,
# V_ref = swept_area * travel. Scales with 1/C10 because the wall is the same silicone,
# so p / C10 curves coincide across materials. chosen within the window that gives the
# paper's enclosed-area criterion (area at 40°, none at 35°): 1.8 < factor < 4.
WALL_COMPLIANCE_FACTOR = 2.2
# The P–V equilibrium path is traced until p = 1.5 p_s after the snap. paper §II-B eq. (3).
PV_STOP_FACTOR = 1.5

# --- Membrane pad dynamics (MuJoCo) ----------------------------------------------------
PAD_MASS = 5.0e-3  # [kg] chosen: membrane (~0.6 g) plus the water moving with it.
# [kg] chosen: the contact membrane (~1 g) plus the water moving with it. Its stroke sweeps
# 70 % of its 8.4 cm^3 cavity, so most of that water moves with it, and the water of its
# 2 mm tube moves 156x faster than the membrane (fully coupled it would weigh kilograms;
# the trapped air decouples it above ~5 Hz). Within that range, 20 g is the smallest value
# at which the 1 ms default resolves the membrane's bounce on an object's top (work-
# precision benchmark: with 10 g the biscuit pack's peak pressure is 1.5 % off, with 20 g
# 0.4 %; with 5 g, 5 %).
CONTACT_PAD_MASS = 20.0e-3
PAD_DAMPING = 3.0  # [N s/m] chosen: viscous losses of the snapping membrane, about 0.6 of
# critical damping against the hydraulic spring A^2 / C_w at Dragon Skin 30.
PAD_RADIUS = 9.5e-3  # [m] chosen: sqrt(GRIPPING_SWEPT_AREA / pi), the pad's contact disc.

# --- Clamping-fixture beam (paper §III-C; FACTS.md "Beam") ---------------------------------
# Three-segment orange beam, FDM-printed PLA. Dimensions chosen (the paper gives none):
# a Z-shaped flexure 18 / 12 / 18 mm at 0° / 60° / 0°, 8 mm wide; thickness fitted.
BEAM_YOUNGS_MODULUS = 2.75e9  # [Pa] datasheet: Bambu Lab PLA Basic, tensile modulus 2750 MPa.
BEAM_SEGMENT_LENGTHS = (18.0e-3, 12.0e-3, 18.0e-3)  # [m] chosen (see above).
BEAM_SEGMENT_ANGLES_DEG = (0.0, 60.0, 0.0)  # [deg] chosen (see above).
BEAM_WIDTH = 8.0e-3  # [m] chosen.
BEAM_THICKNESS = 4.5e-3  # [m] fitted: scripts/calibrate.py, to the 14 kPa of stiff blocks.
# [kg] what moves with the beam tip: the gripping chamber's silicone and base plate
# (~12 g, chosen) and the 28 g of water in its cavity (GRIPPING_CAVITY_VOLUME). (It was
# 10 g, the plate alone: the chamber then rang on the beam at 125 Hz, which 1 ms steps
# under-resolve; the 40 g mode at 62 Hz they resolve.)
BEAM_BODY_MASS = 40.0e-3
BEAM_DAMPING = 1.0  # [N s/m] chosen: structural damping of the printed beam.

# --- Contact with silicone blocks (bench) ---------------------------------------------------
# Contact stiffness of a block: k_o = E * (A_c / t) * CONTACT_LENGTH_FACTOR, with A_c the
# pad's contact disc and t the block's thickness (uniaxial compression of the loaded
# column). The factor lumps the membrane's local indentation, which the reduced pad does
# not resolve. fitted: scripts/calibrate.py, to FACTS.md's 2–4 kPa for soft blocks.
CONTACT_LENGTH_FACTOR = 0.07
BENCH_BLOCK_SIZE = (40.0e-3, 40.0e-3, 20.0e-3)  # [m] chosen: "blocks of identical size".
BENCH_GAP = 2.0e-3  # [m] paper §III-B: chamber–block gap 2 mm.
BENCH_FLOW = 129.385e-9  # [m^3/s] paper §III-B: 0.2 mm/s piston, 28.7 mm syringe.
BENCH_VOLUME = 5000.0e-9  # [m^3] chosen: beyond the paper's 3500 mm^3 reading point.
# solimp d for every soft contact: constant impedance makes the contact a linear spring.
CONTACT_SOLIMP_D = 0.95  # [-] chosen.
CONTACT_DAMPING_RATIO = 1.0  # [-] chosen: critically damped contact rows.

# --- Simulation ----------------------------------------------------------------------------
TIMESTEP = 1.0e-3  # [s] chosen; see the work-precision benchmark.
BENCH_TIMESTEP = 2.5e-4  # [s] chosen: the pad on a stiff block rings at k/m ~ (1e3 rad/s)^2;
# at 1 ms the soft contact gains energy (limit cycle), at 0.25 ms it settles (measured).

# --- Grasp trials (arm-mounted module) ------------------------------------------------------
# Trapped air per chamber cavity in the arm-mounted module [-]. The paper (§III-D) reports
# lower pressures than on the bench because air could not be fully purged. fitted:
# scripts/calibrate_grasp.py, to ~6 kPa hold pressure on the stiff paper objects.
TRIAL_AIR_FRACTION = 0.088

# --- Overrides (sensitivity studies) ------------------------------------------------------
# Not a constant: a hook. If the environment variable below is set when this module is
# imported, it holds ``NAME=VALUE[,NAME=VALUE...]`` (a float constant set to VALUE) or
# ``NAME*=FACTOR`` (a float constant, or every element of a tuple of floats, times FACTOR),
# so a fresh process sees the perturbed model everywhere (`scripts/sensitivity.py`).
# Module-level ``from bistable_gripper.params import X`` elsewhere still sees the overridden
# value, because the overrides are applied before any other module reads this one.
import difflib  # noqa: E402 (this block is appended to keep merges of the file simple)
import os  # noqa: E402
from collections.abc import Callable  # noqa: E402

PARAMS_ENV = "BISTABLE_GRIPPER_PARAMS"

# The constants above that are computed from others, with their formulas repeated here in
# dependency order, so that an override of an input carries through to them
# (`_recompute_derived`). Keep these in step with the assignments above; a test checks that,
# without overrides, each formula gives the value the module defines. (PAD_RADIUS is a
# literal, not computed from GRIPPING_SWEPT_AREA, so it is an independent constant.)
_DERIVED: tuple[tuple[str, Callable[[], float]], ...] = (
    ("CONTACT_TRAVEL", lambda: CONTACT_c),
    ("CONTACT_SWEPT_AREA", lambda: (2.0 * GRIPPING_SWEPT_AREA * GRIPPING_TRAVEL
                                    * (1.0 + CONTACT_VOLUME_MARGIN) / CONTACT_TRAVEL)),
    ("GRIPPING_CAVITY_VOLUME", lambda: math.pi * GRIPPING_R**2 * 10.0e-3),
    ("CONTACT_CAVITY_VOLUME", lambda: CONTACT_a * CONTACT_b * CONTACT_c),
)
#: Names of the derived constants (`_DERIVED`), in evaluation order.
DERIVED_CONSTANTS: tuple[str, ...] = tuple(name for name, _ in _DERIVED)


def derived_values() -> dict[str, float]:
    """Each derived constant as its formula gives it from the current inputs (no side effect).

    Evaluated in order on a scratch copy, so a derived input of a later formula (e.g.
    CONTACT_TRAVEL in CONTACT_SWEPT_AREA) is the freshly derived value.
    """
    g = globals()
    saved = {name: g[name] for name in DERIVED_CONSTANTS}
    try:
        out: dict[str, float] = {}
        for name, formula in _DERIVED:
            g[name] = out[name] = float(formula())
        return out
    finally:
        g.update(saved)


def _recompute_derived(keep: frozenset[str] = frozenset()) -> None:
    """Re-evaluates the derived constants from their (possibly overridden) inputs.

    Args:
        keep: Derived constants that were themselves overridden: they keep that value
            (and later formulas use it).
    """
    g = globals()
    for name, formula in _DERIVED:
        if name not in keep:
            g[name] = float(formula())


def overridable_names() -> tuple[str, ...]:
    """The constants an override may name: module floats and flat tuples of floats."""
    def ok(v: object) -> bool:
        return (isinstance(v, float) or (isinstance(v, tuple) and bool(v)
                                         and all(isinstance(e, float) for e in v)))
    return tuple(n for n, v in globals().items() if n[:1].isupper() and ok(v))


def parse_overrides(text: str) -> list[tuple[str, str, float]]:
    """Parses an override string into (name, op, number), op ``=`` or ``*=``.

    Raises:
        ConfigError: If an item is malformed, names no overridable constant, or its number
            is not finite (or ``=`` is given for a tuple). The message names `PARAMS_ENV`.
    """
    from bistable_gripper.exceptions import ConfigError  # lazily: no package import at the top

    valid = overridable_names()
    out: list[tuple[str, str, float]] = []
    for item in (s.strip() for s in text.split(",")):
        if not item:
            continue
        op = "*=" if "*=" in item else "="
        name, sep, value = (s.strip() for s in item.partition(op))
        if not sep or not name:
            raise ConfigError(f"{PARAMS_ENV}: {item!r} is not NAME=VALUE or NAME*=FACTOR")
        if name not in valid:
            close = difflib.get_close_matches(name, valid, n=5, cutoff=0.5)
            names = close + sorted(n for n in valid if n not in close)
            raise ConfigError(f"{PARAMS_ENV}: unknown constant {name!r} in {item!r}; valid "
                              f"names (closest first): {', '.join(names)}")
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not math.isfinite(number):
            raise ConfigError(f"{PARAMS_ENV}: {item!r}: {value!r} is not a finite number")
        if op == "=" and isinstance(globals()[name], tuple):
            raise ConfigError(f"{PARAMS_ENV}: {item!r}: {name} is a tuple; scale it with "
                              f"{name}*=FACTOR")
        out.append((name, op, number))
    return out


def apply_overrides(text: str) -> dict[str, float | tuple[float, ...]]:
    """Applies an override string to this module, then re-derives the derived constants.

    Returns:
        The overridden constants' new values by name.

    Raises:
        ConfigError: See `parse_overrides`.
    """
    g = globals()
    items = parse_overrides(text)  # all checked before any is applied
    for name, op, number in items:
        old = g[name]
        if op == "=":
            g[name] = number
        elif isinstance(old, tuple):
            g[name] = tuple(e * number for e in old)
        else:
            g[name] = old * number
    done = {name for name, _, _ in items}
    _recompute_derived(keep=frozenset(done))
    return {name: g[name] for name in sorted(done)}


#: The overrides applied at import (empty without `PARAMS_ENV`).
OVERRIDES: dict[str, float | tuple[float, ...]] = {}
if _env_overrides := os.environ.get(PARAMS_ENV, "").strip():
    OVERRIDES = apply_overrides(_env_overrides)
