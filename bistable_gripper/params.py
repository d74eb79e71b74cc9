"""Every physical constant of the reduced model, in SI units, with its source.

Sources are written beside each constant: ``paper §...`` (the source paper,
cited in ``docs/facts.md``), ``docs/facts.md``, ``datasheet`` (Smooth-On or Bambu Lab technical
data sheets), ``fitted`` (set by ``bistable-gripper calibrate`` from a named paper figure;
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

# --- Chamber geometry (paper §II-A; docs/facts.md "The device") ------------------------------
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
# coordinate sits here. docs/facts.md: "about 1 cm (max deformation during snap-through)".
GRIPPING_TRAVEL = 10.0e-3  # [m]
# Swept volume per unit membrane travel (dV/dx) of the gripping chamber. fitted by hand
# (part of the template's construction) to the bench's end of phase II at about 3500 mm^3
# (docs/facts.md); bistable-gripper calibrate checks it and does not refit it.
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
# The peak value is TEMPLATE_PEAK.
# The bistable template's peak, p / C10 at the snap-through onset [-]. fitted by hand when
# the template was built (no script): 6 kPa / C10(Dragon Skin 30), docs/facts.md's ~6 kPa
# critical pressure. The strict calibration (STRICT_CALIBRATION below) takes it from the
# axisymmetric solver instead (predicted).
TEMPLATE_PEAK = 0.060  # [-] fitted by hand (above): 6 kPa / C10(Dragon Skin 30).
TEMPLATE_BISTABLE = (
    (0.00, 0.000, 0.55),
    (0.16, TEMPLATE_PEAK, 0.00),  # snap-through onset (peak).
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
# What moves with each membrane coordinate, from the geometry: the membrane's silicone
# weighted by how far each part moves (kinetic-energy equivalent), the pad on its cap, and
# the water that must move with the membrane face (the added mass of a disc of the swept
# area's radius a moving broadside with water on one side, 4/3 rho a^3, the classical
# potential-flow value). The water in the tubes is not here: it is the tubes' inertance
# (circuit.tube_inertance), referred to a membrane 2.0 kg (gripping) and 3.8 kg (contact).
CHAMBER_SILICONE_DENSITY = 1080.0  # [kg/m^3] datasheet: Dragon Skin 30, 1.08 g/cc.
_GRIP_CAP_R = 0.5 * GRIPPING_r  # [m] cap radius (diameter reading, see GRIPPING_w).
_GRIP_RIM_R = 0.5 * GRIPPING_R  # [m] outer radius.
_GRIP_SLANT = GRIPPING_w / math.cos(math.radians(DESIGN_TILT_DEG))  # [m] conical wall.
# Cap and pad move with x; the cone's displacement falls linearly from cap to rim, so it
# carries 1/3 of its mass (integral of (s/L)^2 over its length).
GRIPPING_MEMBRANE_MASS = CHAMBER_SILICONE_DENSITY * WALL_THICKNESS * (
    math.pi * _GRIP_CAP_R**2
    + math.pi * (_GRIP_CAP_R + _GRIP_RIM_R) * _GRIP_SLANT / 3.0)  # [kg], 0.87 g
GRIPPING_PAD_BLOCK_MASS = (CHAMBER_SILICONE_DENSITY * math.pi * _GRIP_CAP_R**2
                           * GRIPPING_z)  # [kg] the z = 7.5 mm pad on the cap, 1.07 g
PAD_RADIUS = math.sqrt(GRIPPING_SWEPT_AREA / math.pi)  # [m] disc of the swept area, 9.44 mm
PAD_ADDED_WATER = 4.0 / 3.0 * WATER_DENSITY * PAD_RADIUS**3  # [kg], 1.12 g
PAD_MASS = GRIPPING_MEMBRANE_MASS + GRIPPING_PAD_BLOCK_MASS + PAD_ADDED_WATER  # [kg], 3.1 g
# Contact chamber: an a x b membrane of wall 2 mm snapping as a plate, weighted by its
# mean squared displacement over the peak's, 1/5 (a clamped plate's (1 - r^2/R^2)^2 mode),
# plus the added water on a disc of its swept area.
CONTACT_MEMBRANE_MASS = (CHAMBER_SILICONE_DENSITY * WALL_THICKNESS * CONTACT_a * CONTACT_b
                         / 5.0)  # [kg], 0.30 g
CONTACT_PAD_MASS = (CONTACT_MEMBRANE_MASS + 4.0 / 3.0 * WATER_DENSITY
                    * math.sqrt(CONTACT_SWEPT_AREA / math.pi)**3)  # [kg], 2.9 g
PAD_DAMPING = 3.0  # [N s/m] chosen: viscous losses of the snapping membrane, about 0.6 of
# critical damping against the hydraulic spring A^2 / C_w at Dragon Skin 30.

# --- Clamping-fixture beam (paper §III-C; docs/facts.md "Beam") ---------------------------------
# Three-segment orange beam, FDM-printed PLA. Dimensions chosen (the paper gives none):
# a Z-shaped flexure 18 / 12 / 18 mm at 0° / 60° / 0°, 8 mm wide; thickness fitted.
BEAM_YOUNGS_MODULUS = 2.75e9  # [Pa] datasheet: Bambu Lab PLA Basic, tensile modulus 2750 MPa.
BEAM_SEGMENT_LENGTHS = (18.0e-3, 12.0e-3, 18.0e-3)  # [m] chosen (see above).
BEAM_SEGMENT_ANGLES_DEG = (0.0, 60.0, 0.0)  # [deg] chosen (see above).
BEAM_WIDTH = 8.0e-3  # [m] chosen.
BEAM_THICKNESS = 2.04e-3  # [m] fitted: bistable-gripper calibrate, to the 14 kPa of stiff blocks.
# [kg] what moves with the beam tip: the gripping chamber's silicone and base plate
# (~12 g, chosen) and the 28 g of water in its cavity (GRIPPING_CAVITY_VOLUME); on the
# fitted 569 N/m beam it rings at 19 Hz.
BEAM_BODY_MASS = 40.0e-3
BEAM_DAMPING = 1.0  # [N s/m] chosen: structural damping of the printed beam.

# --- Contact of a pad with an object or block (physics/indentation.py) ------------------
# One law for every pad contact: the object indented by the pad's contact disc (a flat
# punch on a layer: physics.indentation.punch_stiffness) in series with the pad's own
# silicone (the same punch law on the z = 7.5 mm Dragon Skin 30 pad bonded to the cap).
# The contact disc is the pad's face: the paper's cap r = 13 mm read as a diameter.
PAD_CONTACT_RADIUS = 0.5 * GRIPPING_r  # [m] paper §II-A (r), 6.5 mm
PAD_SILICONE_MODULUS = 86.0 * 6894.757  # [Pa] datasheet: Dragon Skin 30, 100 % modulus 86 psi
# Packaging walls (task/objects.py derives their stiffness from these).
# The biscuit pack's wrapper: a film around the stack, bent like a ring of the pack's
# half-width under a pad's face (its slack, 4.5 mm a side, carries no tension). chosen:
# BOPP film 30 um (typical biscuit flow-wrap 20-40 um), E = 2.0 GPa (BOPP, 1.7-2.5 GPa).
BISCUIT_FILM_MODULUS = 2.0e9  # [Pa] chosen (see above).
BISCUIT_FILM_THICKNESS = 30e-6  # [m] chosen (see above).
# The paper cup's wall: a shell closed by its bottom and its rolled rim, pinched by the
# pads (the pinched-cylinder benchmark's coefficient; the cup's R/t = 108, L/R = 2.2).
# Cup stock 0.4 mm; dry paperboard ~4 GPa, and soaked paper keeps about 5 % of its dry
# modulus (its hydrogen bonds give way: Zauscher et al., TAPPI J. 80, 1997), so 0.2 GPa,
# uncertain by a factor of 2.
PAPER_CUP_WALL = 0.4e-3  # [m] chosen: paper cup stock (see above).
PAPER_CUP_WET_MODULUS = 0.2e9  # [Pa] chosen: estimated (see above).
BENCH_BLOCK_SIZE = (40.0e-3, 40.0e-3, 20.0e-3)  # [m] chosen: "blocks of identical size".
BENCH_GAP = 2.0e-3  # [m] paper §III-B: chamber–block gap 2 mm.
BENCH_FLOW = 129.385e-9  # [m^3/s] paper §III-B: 0.2 mm/s piston, 28.7 mm syringe.
BENCH_VOLUME = 5000.0e-9  # [m^3] chosen: beyond the paper's 3500 mm^3 reading point.
# solimp d for every soft contact: constant impedance makes the contact a linear spring.
CONTACT_SOLIMP_D = 0.95  # [-] chosen.
CONTACT_DAMPING_RATIO = 1.0  # [-] chosen: critically damped contact rows.

# --- Simulation ----------------------------------------------------------------------------
# [s] chosen; see the work-precision benchmark. With the membranes' masses from their
# geometry (3 g) on the pads' stiff silicone contacts and the 569 N/m beam, 1 ms does not
# resolve the pads on the object (they chatter: the black box comes out too_small, snap
# durations run 6-500 % long); 0.5 ms keeps hold pressures within 0.2 % of a 1/16-step
# reference but misses the biscuit pack's peak (8 %, its contact membrane slamming home)
# and the snap (2.03 %); 0.25 ms keeps every figure of the six paper objects within 1 %
# (pressures) and 2 % (snap), the accuracy target, at twice the cost.
TIMESTEP = 0.25e-3
BENCH_TIMESTEP = 2.5e-4  # [s] chosen: the pad on a stiff block rings at k/m ~ (1e3 rad/s)^2;
# at 1 ms the soft contact gains energy (limit cycle), at 0.25 ms it settles (measured).

# --- Grasp trials (arm-mounted module) ------------------------------------------------------
# Trapped air per chamber cavity in the arm-mounted module [-]. The paper (§III-D) reports
# lower pressures than on the bench because air could not be fully purged. fitted:
# bistable-gripper calibrate-grasp, to ~6 kPa hold pressure on the stiff paper objects; the fit
# sits on its bound: with the bench-fitted beam and every contact derived, even a purged
# circuit holds the stiff objects at 4.3 kPa on average (the pushed-home contact chamber's
# volume sets it), so the figure is missed and no air is left to fit.
TRIAL_AIR_FRACTION = 0.0

# --- The strict calibration (issue 13: at most two fitted parameters) ----------------------
# The default above carries four values set to paper figures: BEAM_THICKNESS and
# TRIAL_AIR_FRACTION by scripts, TEMPLATE_PEAK and GRIPPING_SWEPT_AREA by hand. The strict
# calibration has two: TEMPLATE_PEAK predicted (the axisymmetric solver's onset of the
# paper's gripping chamber, 5.364 kPa in Dragon Skin 30, over C10), GRIPPING_SWEPT_AREA and
# BEAM_THICKNESS fitted together on the bench's Dragon Skin 30 curve (its phase II ends at
# 3500 mm^3 and it reads 14 kPa there); no air. bistable-gripper strict-calibration --fit prints
# this string; tests/test_strict_calibration.py checks it against the solver and the bench.
# Select it in a fresh process with BISTABLE_GRIPPER_PARAMS=strict (see CALIBRATIONS).
STRICT_CALIBRATION = ("TEMPLATE_PEAK=0.053641,GRIPPING_SWEPT_AREA=0.00026757,"
                      "BEAM_THICKNESS=0.0019403")
#: Named calibrations an override string may name instead of NAME=VALUE items.
CALIBRATIONS = {"strict": STRICT_CALIBRATION}

# --- Overrides (sensitivity studies) ------------------------------------------------------
# Not a constant: a hook. If the environment variable below is set when this module is
# imported, it holds ``NAME=VALUE[,NAME=VALUE...]`` (a float constant set to VALUE) or
# ``NAME*=FACTOR`` (a float constant, or every element of a tuple of floats, times FACTOR),
# so a fresh process sees the perturbed model everywhere (`bistable-gripper sensitivity`).
# Module-level ``from bistable_gripper.params import X`` elsewhere still sees the overridden
# value, because the overrides are applied before any other module reads this one.
import difflib  # noqa: E402 (this block is appended to keep merges of the file simple)
import os  # noqa: E402

PARAMS_ENV = "BISTABLE_GRIPPER_PARAMS"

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
    # A calibration's name stands for its items, in its place (later items win).
    items = [s.strip() for s in text.split(",")]
    items = [e for it in items
             for e in (CALIBRATIONS[it].split(",") if it in CALIBRATIONS else [it])]
    for item in items:
        if not item:
            continue
        op = "*=" if "*=" in item else "="
        name, sep, value = (s.strip() for s in item.partition(op))
        if not sep or not name:
            raise ConfigError(f"{PARAMS_ENV}: {item!r} is not NAME=VALUE, NAME*=FACTOR or a "
                              f"calibration ({', '.join(CALIBRATIONS)})")
        if name not in valid:
            close = difflib.get_close_matches(name, valid, n=5, cutoff=0.5)
            names = close + sorted(n for n in valid if n not in close)
            raise ConfigError(f"{PARAMS_ENV}: unknown constant {name!r} in {item!r}; valid "
                              f"calibrations: {', '.join(CALIBRATIONS)}; valid names "
                              f"(closest first): {', '.join(names)}")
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
    """Applies an override string to this module; every constant computed from an
    overridden one follows.

    The module's own source (up to this hook) runs again with each overridden assignment
    followed by its override, so the derived constants are recomputed by the very lines
    that define them (no second copy of any formula).

    Items apply in order: ``NAME=V`` sets, ``NAME*=F`` scales what the items before it
    left (``strict,BEAM_THICKNESS*=1.2`` is 1.2 times the strict thickness; two factors
    multiply).

    Returns:
        The overridden constants' new values by name.

    Raises:
        ConfigError: See `parse_overrides`; also if a constant computed from an override
            cannot be (a negative area under a square root, a zero divisor).
    """
    import ast
    from pathlib import Path

    from bistable_gripper.exceptions import ConfigError

    g = globals()
    items: dict[str, tuple[str, float]] = {}
    for name, op, number in parse_overrides(text):
        before = items.get(name)
        if op == "*=" and before is not None:
            op, number = before[0], before[1] * number  # a value or a factor, scaled
        items[name] = (op, number)

    def override(name: str, old: float | tuple[float, ...]) -> float | tuple[float, ...]:
        op, number = items[name]
        if op == "=":
            return number
        if isinstance(old, tuple):
            return tuple(e * number for e in old)
        return old * number

    tree = ast.parse(Path(__file__).read_text(encoding="utf-8"))
    body: list[ast.stmt] = []
    for node in tree.body:
        targets = (node.targets if isinstance(node, ast.Assign) else
                   [node.target] if isinstance(node, ast.AnnAssign) else [])
        names = [t.id for t in targets if isinstance(t, ast.Name)]
        if "PARAMS_ENV" in names:
            break  # the hook itself starts here
        body.append(node)
        body += [ast.parse(f"{n} = _override({n!r}, {n})").body[0] for n in names if n in items]
    g["_override"] = override
    try:
        exec(compile(ast.Module(body=body, type_ignores=[]), __file__, "exec"), g)
    except (ArithmeticError, ValueError) as exc:
        raise ConfigError(f"{PARAMS_ENV}={text!r} makes a constant computed from it "
                          f"invalid ({exc})") from None
    finally:
        del g["_override"]
    return {name: g[name] for name in sorted(items)}


#: The override string applied at import ("" without `PARAMS_ENV`): what workers get.
OVERRIDE_TEXT = os.environ.get(PARAMS_ENV, "").strip()
#: The overrides applied at import (empty without `PARAMS_ENV`).
OVERRIDES: dict[str, float | tuple[float, ...]] = {}


def calibration(name: str) -> dict[str, float]:
    """A named calibration's constants (`CALIBRATIONS`), as `OVERRIDES` holds them once
    applied.

    Raises:
        ConfigError: If the name is not a calibration.
    """
    if name not in CALIBRATIONS:
        from bistable_gripper.exceptions import ConfigError

        raise ConfigError(f"unknown calibration {name!r}; valid: {', '.join(CALIBRATIONS)}")
    return {n: v for n, _, v in parse_overrides(CALIBRATIONS[name])}


def overrides_json() -> dict[str, float | list[float]]:
    """`OVERRIDES` as JSON (tuples as lists): the ``params_overrides`` field of every
    command's JSON, ``{}`` for the default model."""
    return {k: list(v) if isinstance(v, tuple) else v for k, v in OVERRIDES.items()}


def workers_override_text() -> str:
    """The override string for this process's workers: the one it applied at import.

    Raises:
        ConfigError: If `PARAMS_ENV` now says otherwise (set or changed after the package
            was imported): the workers would import another model than the one this
            process keys and labels their results with.
    """
    now = os.environ.get(PARAMS_ENV, "").strip()
    if now != OVERRIDE_TEXT:
        from bistable_gripper.exceptions import ConfigError

        valid = "unset, or ''" if not OVERRIDE_TEXT else repr(OVERRIDE_TEXT)
        raise ConfigError(f"{PARAMS_ENV} is {now!r} but was {OVERRIDE_TEXT!r} when "
                          "bistable_gripper was imported; set it before the first import "
                          f"(valid in this process: {valid})")
    return OVERRIDE_TEXT


def _started_as_cli() -> bool:
    """Whether this process is the command line (``bistable-gripper``, ``python -m
    bistable_gripper``), which is importing the package before it can parse anything."""
    import sys
    from pathlib import Path

    if Path(sys.argv[0]).stem == "bistable-gripper":  # the console script
        return True
    # ``-m``: while Python locates the module (and imports this package on the way),
    # sys.argv[0] is "-m"; the original command line says which module it is.
    argv = list(getattr(sys, "orig_argv", []))
    if sys.argv[:1] != ["-m"]:
        return False
    for i, a in enumerate(argv):
        target = argv[i + 1] if a == "-m" and i + 1 < len(argv) else (
            a[2:] if a.startswith("-m") and len(a) > 2 else None)
        if target is not None:
            return target in ("bistable_gripper", "bistable_gripper.interfaces.cli")
    return False


if OVERRIDE_TEXT:
    from bistable_gripper.exceptions import ConfigError as _ConfigError

    try:
        OVERRIDES = apply_overrides(OVERRIDE_TEXT)
    except _ConfigError as _exc:
        if not _started_as_cli():
            raise
        # The command line's contract for bad input: one line, exit code 2, no traceback.
        import sys
        print(f"bistable-gripper: error: {_exc}", file=sys.stderr)
        raise SystemExit(2) from None
