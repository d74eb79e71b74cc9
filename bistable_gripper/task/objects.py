"""Objects to grasp: the paper's six, the five silicone blocks, and parametric shapes.

An object is a rigid body with one collision shape (cylinder, box or sphere) standing on
the table, plus optionally a firm core inside a soft shell (the biscuit pack). Its
softness is the *contact stiffness* of its surface against a gripping pad [N/m], which
the scene turns into a MuJoCo direct solref (contact.py); nothing downstream looks at an
object's name, so the stiffness adaptation comes out of the mechanics only.

Every contact stiffness comes from one law (`bistable_gripper.physics.indentation`, the
same as the bench blocks'): the object under the pad's face in series with the pad's own
silicone (`pad_contact_stiffness`). A silicone object squeezed across its width is a
layer of half its width on its plane of symmetry (`solid_stiffness`, roller bottom); its
top under the contact chamber is a layer of its height on the table; packaging walls
are shells (`pinched_cylinder_stiffness`) or rings (`ring_pinch_stiffness`). A "rigid"
object (printed plastic, glass, hard cardboard edges) meets the pad's silicone alone,
`RIGID_STIFFNESS`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from bistable_gripper.choices import SHAPES
from bistable_gripper.exceptions import ConfigError, InvalidNameError, check_finite
from bistable_gripper.params import DEFAULT, GripperParams
from bistable_gripper.physics.beam import series_stiffness
from bistable_gripper.physics.indentation import (
    MAX_RATIO,
    layer_thickness_for_width,
    pad_contact_stiffness,
    pad_silicone_stiffness,
    pinched_cylinder_stiffness,
    ring_pinch_stiffness,
    solid_stiffness,
)
from bistable_gripper.physics.materials import BLOCK_NAMES, MATERIALS, get_material

if TYPE_CHECKING:
    from bistable_gripper.task.object_files import ObjectSource

__all__ = [
    "FILE_SHAPE",
    "PAPER_GAPS",
    "PAPER_OBJECTS",
    "PAPER_STIFF",
    "RIGID",
    "RIGID_STIFFNESS",
    "SHAPES",
    "GraspObject",
    "axial_stiffness",
    "biscuit_wrapper_stiffness",
    "catalogue",
    "file_object",
    "flex_object",
    "get_object",
    "material_stiffness",
    "object_material",
    "paper_cup_wall_stiffness",
    "paper_objects",
    "parametric_object",
]

#: The material name that means no silicone: an object the pad's own silicone meets
#: (`RIGID_STIFFNESS`), as suites, sweeps, object sets and ``trial --material`` spell it.
RIGID = "rigid"


def object_material(name: str | None, what: str = "material") -> str | None:
    """An object's material from its name: a silicone's, or None for `RIGID` (or None).

    Raises:
        InvalidNameError: For any other name; the message lists ``rigid`` and the silicones.
    """
    if name is None or name == RIGID:
        return None
    if name not in MATERIALS:
        raise InvalidNameError(what, name, (RIGID, *MATERIALS))
    return name

#: How an object's softness is modelled: ``contact`` (a soft contact on a rigid body) or
#: ``flex`` (a MuJoCo deformable, `bistable_gripper.sim.flex`).
SOFT_MODELS = ("contact", "flex")
#: Shapes a flex object takes.
FLEX_SHAPES = ("sphere", "box")
#: Interpolations of a flex object's deformation (`bistable_gripper.sim.flex`).
FLEX_DOFS = ("trilinear", "quadratic")
#: The shape of an object read from a file (its geometry is `GraspObject.source`).
FILE_SHAPE = "file"

#: Contact stiffness of a rigid object against a pad of the default model [N/m]: the pad's
#: own silicone (indentation.pad_silicone_stiffness: the 7.5 mm Dragon Skin 30 pad under its
#: 6.5 mm face). Another model's is ``pad_silicone_stiffness(params)``: the objects below
#: are built for a model (`catalogue`, `get_object`, `parametric_object` take ``params``).
RIGID_STIFFNESS = pad_silicone_stiffness(DEFAULT)
#: Friction of silicone pads on a parametric object unless given (chosen: silicone on
#: plastic, dry, 0.8). The object's geom has contact priority over the pads' (1 against
#: 0, scenes/grasp_scene.xml), so its friction is the contact's, whatever the pads' 1.0.
DEFAULT_FRICTION = 0.8
#: Mass of a parametric object unless given [kg] (chosen: the paper's objects weigh
#: 10–60 g; a fixed mass keeps size sweeps comparable across sizes).
DEFAULT_MASS = 0.030


def biscuit_wrapper_stiffness(params: GripperParams = DEFAULT) -> float:
    """Stiffness of the biscuit pack's slack film wrapper against a pad [N/m] (derived)."""
    return pad_contact_stiffness(ring_pinch_stiffness(
        params.BISCUIT_FILM_MODULUS, params.BISCUIT_FILM_THICKNESS, 0.017,
        2.0 * params.PAD_CONTACT_RADIUS), params)


def paper_cup_wall_stiffness(params: GripperParams = DEFAULT) -> float:
    """Radial stiffness of the water-soaked paper cup's wall against a pad [N/m] (derived)."""
    return pad_contact_stiffness(pinched_cylinder_stiffness(
        params.PAPER_CUP_WET_MODULUS, params.PAPER_CUP_WALL, 0.043, 0.095), params)

#: Height of parametric cylinders and boxes: twice their width, within these bounds [m]
#: (chosen: like the paper's tubes and bottles, and a soft column short enough that its
#: top can press the contact chamber home).
DEFAULT_HEIGHT_RANGE = (0.040, 0.080)
#: Largest object the scene places [m] (width, height) and heaviest [kg].
MAX_SIZE = 0.200
MAX_MASS = 2.0


def material_stiffness(material: str, size_m: float, params: GripperParams = DEFAULT) -> float:
    """Contact stiffness of an object of ``material`` and width ``size_m`` on a pad [N/m].

    Each pad compresses half the object, down to its plane of symmetry (a roller base).
    """
    mat = get_material(material)
    size = check_finite("size", size_m, positive=True, unit="m")
    return pad_contact_stiffness(solid_stiffness(
        mat.youngs_modulus_pa, layer_thickness_for_width(size), bottom="roller",
        params=params), params)


def axial_stiffness(material: str, shape: str, size_m: float, height_m: float,
                    depth_m: float | None = None, params: GripperParams = DEFAULT) -> float:
    """Stiffness of an object's top under the contact chamber, on the table [N/m].

    The same law as across the width: a layer of the object's height bonded to the table
    under the pad's face, or, for an object narrower than the face, its whole column
    (E A / h), in series with the pad's silicone.
    """
    mat = get_material(material)
    if shape in ("sphere", "cylinder"):
        area = math.pi * size_m**2 / 4.0
    else:
        area = size_m * (size_m if depth_m is None else depth_m)
    half = 0.5 * min(size_m, size_m if depth_m is None else depth_m)
    a = params.PAD_CONTACT_RADIUS
    if half >= a and a / height_m <= MAX_RATIO:
        k = solid_stiffness(mat.youngs_modulus_pa, height_m, bottom="bonded", params=params)
    else:
        k = mat.youngs_modulus_pa * area / height_m
    return pad_contact_stiffness(k, params)


@dataclass(frozen=True)
class GraspObject:
    """An object on the table (SI units).

    Attributes:
        name: Catalogue name, or a generated one for parametric objects.
        shape: ``cylinder``, ``box`` or ``sphere``.
        size_m: Width across the grasp axis (diameter, or box width) [m].
        height_m: Extent along the vertical [m] (a sphere's is its diameter).
        depth_m: Box extent along the fixtures' faces [m] (cylinders and spheres: size).
        mass_kg: Mass [kg].
        friction: Sliding friction coefficient against silicone [-].
        stiffness_n_per_m: Contact stiffness of the surface against a pad [N/m].
        material: Material name the stiffness came from, or None (rigid or given).
        core_size_m: Width of a firm core inside a soft shell [m], or None.
        core_stiffness_n_per_m: Contact stiffness of the core [N/m] (with a core).
        core_height_m: Height of the core [m]; None: the shell is as thick on top as on the
            sides (height - (size - core_size)).
        axial_stiffness_n_per_m: Stiffness of the object's top against the contact pad, the
            fixtures' edges and the table [N/m], or None for `stiffness_n_per_m`. A soft
            object gives far more to two pads squeezing it across its width than to a
            push along its whole column.
        description: Why these numbers.
        source: The collision geometry and mass distribution of an object read from a
            file (`bistable_gripper.task.object_files`), or None for the built-in shapes;
            its shape is then ``file``.
        soft_model: ``contact`` or ``flex``: a silicone sphere or box as a MuJoCo
            deformable (flexcomp) whose elasticity is the material's.
        flex_dof: ``trilinear`` (8 nodes) or ``quadratic`` (27 nodes) for a flex object.
    """

    name: str
    shape: str
    size_m: float
    height_m: float
    depth_m: float
    mass_kg: float
    friction: float = DEFAULT_FRICTION
    stiffness_n_per_m: float = RIGID_STIFFNESS
    material: str | None = None
    core_size_m: float | None = None
    core_stiffness_n_per_m: float | None = None
    core_height_m: float | None = None
    axial_stiffness_n_per_m: float | None = None
    description: str = ""
    source: ObjectSource | None = None
    soft_model: str = "contact"
    flex_dof: str = "trilinear"

    def __post_init__(self) -> None:
        if self.flex_dof not in FLEX_DOFS:
            raise InvalidNameError("flex dof", self.flex_dof, FLEX_DOFS)
        if self.soft_model not in SOFT_MODELS:
            raise InvalidNameError("soft model", self.soft_model, SOFT_MODELS)
        if self.soft_model == "flex":
            if self.shape not in FLEX_SHAPES or self.core_size_m is not None:
                raise ConfigError(f"soft model 'flex' takes a parametric sphere or box of a "
                                  f"silicone, not {self.name!r} ({self.shape})")
            if self.material is None:
                raise ConfigError(f"soft model 'flex' needs a material for {self.name!r} (its "
                                  "modulus is the flex's elasticity)")
        if self.source is not None:
            if self.shape != FILE_SHAPE:
                raise ConfigError(f"an object from a file has shape {FILE_SHAPE!r}, not "
                                  f"{self.shape!r}")
            if self.core_size_m is not None:
                raise ConfigError("an object from a file has no core")
        elif self.shape not in SHAPES:
            raise InvalidNameError("shape", self.shape, SHAPES)
        for field, lo, hi, unit in (("size_m", 0.005, MAX_SIZE, "m"),
                                    ("height_m", 0.005, MAX_SIZE, "m"),
                                    ("depth_m", 0.005, MAX_SIZE, "m")):
            v = check_finite(field, getattr(self, field), positive=True, unit=unit)
            if not lo <= v <= hi:
                raise ConfigError(f"{field}={v * 1e3:g} mm is outside the placeable range "
                                  f"[{lo * 1e3:g}, {hi * 1e3:g}] mm")
        mass = check_finite("mass", self.mass_kg, positive=True, unit="kg")
        if mass > MAX_MASS:
            raise ConfigError(f"mass={mass * 1e3:g} g is too heavy to place; at most "
                              f"{MAX_MASS * 1e3:g} g")
        check_finite("friction", self.friction, positive=True)
        k = check_finite("stiffness_n_per_m", self.stiffness_n_per_m, positive=True, unit="N/m")
        if k > 1e6:
            raise ConfigError(f"stiffness={k:g} N/m is beyond 1e6 N/m (rigid is "
                              f"{RIGID_STIFFNESS:.0f})")
        if self.material is not None and self.material not in MATERIALS:
            raise InvalidNameError("material", self.material, MATERIALS)
        if (self.core_size_m is None) != (self.core_stiffness_n_per_m is None):
            raise ConfigError("core_size_m and core_stiffness_n_per_m go together")
        if self.core_size_m is not None:
            core = check_finite("core_size_m", self.core_size_m, positive=True, unit="m")
            if core >= self.size_m:
                raise ConfigError(f"core_size_m={core * 1e3:g} mm must be smaller than "
                                  f"size_m={self.size_m * 1e3:g} mm")
            assert self.core_stiffness_n_per_m is not None
            check_finite("core_stiffness_n_per_m", self.core_stiffness_n_per_m, positive=True)
        if self.axial_stiffness_n_per_m is not None:
            if self.core_size_m is not None:
                raise ConfigError("an object has a core or an axial stiffness, not both")
            check_finite("axial_stiffness_n_per_m", self.axial_stiffness_n_per_m,
                         positive=True, unit="N/m")
        if self.core_height_m is not None:
            ch = check_finite("core_height_m", self.core_height_m, positive=True, unit="m")
            if ch > self.height_m:
                raise ConfigError(f"core_height_m={ch * 1e3:g} mm must not exceed height_m="
                                  f"{self.height_m * 1e3:g} mm")

    @property
    def shape_key(self) -> str:
        """Geom set this object uses in the scene (shape, with or without a core)."""
        return self.shape + ("_core" if self.core_size_m is not None else "")

    def with_stiffness(self, stiffness_n_per_m: float) -> GraspObject:
        """The same object (same name) with another surface stiffness (top and sides)."""
        return replace(self, stiffness_n_per_m=stiffness_n_per_m, material=None,
                       axial_stiffness_n_per_m=None)

    def to_json(self) -> dict[str, object]:
        """The contract's ``object`` field (mm, g, N/m)."""
        return {
            "name": self.name,
            "shape": self.shape,
            "size_mm": round(self.size_m * 1e3, 6),
            "height_mm": round(self.height_m * 1e3, 6),
            "stiffness_n_per_m": round(self.stiffness_n_per_m, 6),
            "mass_g": round(self.mass_kg * 1e3, 6),
            "friction": self.friction,
            "material": self.material,
            "core_size_mm": None if self.core_size_m is None else round(self.core_size_m * 1e3, 6),
            "core_stiffness_n_per_m": self.core_stiffness_n_per_m,
            "axial_stiffness_n_per_m": (None if self.axial_stiffness_n_per_m is None
                                        else round(self.axial_stiffness_n_per_m, 6)),
            **({} if self.soft_model == "contact" else {"soft_model": self.soft_model,
                                                        "flex_dof": self.flex_dof}),
            **({} if self.source is None else {
                "file": self.source.path,
                "sha256": self.source.sha256,
                "quat": list(self.source.quat),
                "depth_mm": round(self.depth_m * 1e3, 6),
                "footprint_mm2": round(self.source.footprint_m2 * 1e6, 3),
                "geoms": len(self.source.geoms),
                "convex_parts": self.source.convex_parts}),
        }


def parametric_object(shape: str, size_m: float, *, material: str | None = None,
                      stiffness_n_per_m: float | None = None, mass_kg: float | None = None,
                      height_m: float | None = None, friction: float | None = None,
                      params: GripperParams = DEFAULT) -> GraspObject:
    """A cylinder, box or sphere of any size, rigid unless a material or stiffness is given.

    Its contact stiffness is against the pads of ``params``.

    Raises:
        ConfigError: If both a material and a stiffness are given, or a value is bad.
        InvalidNameError: If the shape or material is unknown.
    """
    if shape not in SHAPES:
        raise InvalidNameError("shape", shape, SHAPES)
    if material is not None and stiffness_n_per_m is not None:
        raise ConfigError("give a material or a stiffness, not both")
    size = check_finite("size", size_m, positive=True, unit="m")
    lo, hi = DEFAULT_HEIGHT_RANGE
    height = (size if shape == "sphere" else
              min(max(2.0 * size, lo), hi) if height_m is None else height_m)
    axial = None
    if material is not None:
        k = material_stiffness(material, size, params)
        axial = axial_stiffness(material, shape, size, height, params=params)
    elif stiffness_n_per_m is not None:
        k = stiffness_n_per_m
    else:
        k = pad_silicone_stiffness(params)
    label = material or ("rigid" if stiffness_n_per_m is None else f"k{stiffness_n_per_m:g}")
    return GraspObject(
        name=f"{shape}-{size * 1e3:g}mm-{label}", shape=shape, size_m=size, height_m=height,
        depth_m=size, mass_kg=DEFAULT_MASS if mass_kg is None else mass_kg,
        friction=DEFAULT_FRICTION if friction is None else friction, stiffness_n_per_m=k,
        material=material, axial_stiffness_n_per_m=axial, description="parametric")


def file_object(source: ObjectSource, *, name: str | None = None, material: str | None = None,
                stiffness_n_per_m: float | None = None, mass_kg: float | None = None,
                friction: float | None = None, description: str = "",
                params: GripperParams = DEFAULT) -> GraspObject:
    """An object read from a file (`object_files.load_object_file`), measured on its geometry.

    Its width across the grasp axis, depth and height are its collision geometry's box;
    its contact stiffness comes from a material as for the parametric objects (across
    the width; along the height over its footprint), or is given, or rigid.

    Args:
        source: The loaded file.
        name: Name; None: the file's stem.
        material: Material name (stiffness from its modulus), or None.
        stiffness_n_per_m: Contact stiffness instead of a material [N/m].
        mass_kg: Mass; None: the file's (an MJCF body's), required for a bare mesh.
        friction: Friction against silicone; None: `DEFAULT_FRICTION`.
        description: Why these numbers.
        params: The model whose pads the contact stiffness is against.

    Raises:
        ConfigError: On a bad value, a missing mass, or an object too big or small to place.
    """
    from pathlib import Path

    from bistable_gripper.task.object_files import source_extents

    if material is not None and stiffness_n_per_m is not None:
        raise ConfigError("give a material or a stiffness, not both")
    if mass_kg is None:
        if source.file_mass_kg is None:
            raise ConfigError(f"the bare mesh {source.path!r} needs a mass (--mass-g M)")
        mass_kg = source.file_mass_kg
    depth, width, height = (float(v) for v in source_extents(source))
    for what, v in (("width across the grasp axis", width), ("depth", depth),
                    ("height", height)):
        if not 0.005 <= v <= MAX_SIZE:
            raise ConfigError(
                f"object file {source.path!r}: its {what} is {v * 1e3:.4g} mm, outside the "
                f"placeable range [5, {MAX_SIZE * 1e3:g}] mm (bare meshes are read in mm)")
    axial = None
    if material is not None:
        k = material_stiffness(material, width, params)
        area = source.footprint_m2 if source.footprint_m2 > 0 else width * depth
        axial = series_stiffness(get_material(material).youngs_modulus_pa * area / height,
                                 pad_silicone_stiffness(params))
    elif stiffness_n_per_m is not None:
        k = stiffness_n_per_m
    else:
        k = pad_silicone_stiffness(params)
    return GraspObject(
        name=name or Path(source.path).stem, shape=FILE_SHAPE, size_m=width, height_m=height,
        depth_m=depth, mass_kg=mass_kg,
        friction=DEFAULT_FRICTION if friction is None else friction, stiffness_n_per_m=k,
        material=material, axial_stiffness_n_per_m=axial,
        description=description or f"from {source.path}", source=source)


def flex_object(obj: GraspObject, dof: str = "trilinear") -> GraspObject:
    """The same silicone sphere or box as a MuJoCo deformable (``soft_model='flex'``)."""
    return replace(obj, soft_model="flex", flex_dof=dof, name=obj.name + "-flex")


def _paper_objects(params: GripperParams) -> dict[str, GraspObject]:
    rigid = pad_silicone_stiffness(params)
    objs = (
        GraspObject(
            "centrifuge-tube", "cylinder", 0.029, 0.115, 0.029, 0.020, friction=0.6,
            stiffness_n_per_m=rigid,
            description="50 mL conical centrifuge tube (polypropylene): 29 mm diameter, "
                        "115 mm tall, ~14 g empty plus a cap and a little content; rigid "
                        "wall, PP on silicone ~0.6."),
        GraspObject(
            "effervescent-tube", "cylinder", 0.028, 0.100, 0.028, 0.035, friction=0.6,
            stiffness_n_per_m=rigid,
            description="effervescent-tablet tube (PP with 10 tablets): 28 mm diameter, "
                        "100 mm tall, ~35 g; rigid."),
        GraspObject(
            "biscuit-pack", "box", 0.034, 0.060, 0.060, 0.040, friction=0.9,
            stiffness_n_per_m=biscuit_wrapper_stiffness(params), core_size_m=0.025,
            core_stiffness_n_per_m=rigid,
            description="biscuit pack: thin flexible film wrapper (34 mm across) loosely "
                        "around a firm stack of biscuits (25 mm): the 30 um BOPP wrapper's "
                        "4.5 mm of slack per side bends like a film ring (next to no "
                        "stiffness, biscuit_wrapper_stiffness), then the pad meets the "
                        "stack (rigid against silicone); 40 g; film on silicone ~0.9."),
        GraspObject(
            "black-box", "box", 0.088, 0.090, 0.060, 0.040, friction=0.6,
            stiffness_n_per_m=rigid,
            description="empty black cardboard box, 88 x 60 x 90 mm, ~40 g; its folded "
                        "edges make it stiff at the pads (rigid)."),
        GraspObject(
            "paper-cup", "cylinder", 0.086, 0.095, 0.086, 0.020, friction=1.0,
            stiffness_n_per_m=paper_cup_wall_stiffness(params), core_size_m=0.070,
            core_stiffness_n_per_m=rigid, core_height_m=0.095,
            description="water-soaked paper cup, 86 mm diameter, 95 mm tall, ~20 g wet. Its "
                        "soaked 0.4 mm wall (0.2 GPa wet, estimated) is a shell held round "
                        "by its bottom and rim, pinched by the pads "
                        "(paper_cup_wall_stiffness, the pinched-cylinder formula); a pad "
                        "dents it at most 3 mm, far from its 70 mm core, which stands for "
                        "the rim's stiffness along the cup's axis (what presses the contact "
                        "chamber); wet paper on silicone ~1.0."),
        GraspObject(
            "fish-oil-bottle", "cylinder", 0.086, 0.120, 0.086, 0.060, friction=0.6,
            stiffness_n_per_m=rigid,
            description="fish-oil capsule bottle (HDPE), 86 mm diameter, 120 mm tall, "
                        "~60 g partly filled; rigid."),
    )
    return {o.name: o for o in objs}


#: The six paper objects of the default model (`paper_objects` for another's).
PAPER_OBJECTS: dict[str, GraspObject] = _paper_objects(DEFAULT)
#: The gap of each paper object's group [m] (docs/facts.md "Grasping experiments": 4 cm for the
#: tubes and the biscuit pack, 10 cm for the box, the cup and the bottle).
PAPER_GAPS: dict[str, float] = {
    "centrifuge-tube": 0.040, "effervescent-tube": 0.040, "biscuit-pack": 0.040,
    "black-box": 0.100, "paper-cup": 0.100, "fish-oil-bottle": 0.100}
#: The paper objects it calls stiff (docs/facts.md: "about 6 kPa for stiff objects"), the ones
#: whose mean hold is that figure.
PAPER_STIFF = ("centrifuge-tube", "effervescent-tube", "black-box", "fish-oil-bottle")


def _block_objects(params: GripperParams) -> dict[str, GraspObject]:
    sx, sy, sz = params.BENCH_BLOCK_SIZE
    out = {}
    for name in BLOCK_NAMES:
        mat = get_material(name)
        out[name] = GraspObject(
            name, "box", sz, sy, sx, mat.density_kg_m3 * sx * sy * sz,
            friction=1.0, stiffness_n_per_m=material_stiffness(name, sz, params),
            material=name, axial_stiffness_n_per_m=axial_stiffness(name, "box", sz, sy, sx,
                                                                   params=params),
            description=f"the bench's {sx * 1e3:g} x {sy * 1e3:g} x {sz * 1e3:g} mm block of "
                        f"{name}, grasped across its 20 mm side; silicone on silicone ~1.0.")
    return out


#: The five bench blocks as objects, of the default model.
BLOCK_OBJECTS: dict[str, GraspObject] = _block_objects(DEFAULT)


@functools.lru_cache(maxsize=16)
def _catalogue(params: GripperParams) -> dict[str, GraspObject]:
    if params == DEFAULT:
        return {**PAPER_OBJECTS, **BLOCK_OBJECTS}
    return {**_paper_objects(params), **_block_objects(params)}


def paper_objects(params: GripperParams = DEFAULT) -> dict[str, GraspObject]:
    """The six paper objects, their contact stiffnesses against the pads of ``params``."""
    return {n: o for n, o in _catalogue(params).items() if n in PAPER_OBJECTS}


def catalogue(params: GripperParams = DEFAULT) -> dict[str, GraspObject]:
    """Every named object: the six paper objects, then the five silicone blocks, their
    contact stiffnesses against the pads of ``params``."""
    return dict(_catalogue(params))


def get_object(name: str, params: GripperParams = DEFAULT) -> GraspObject:
    """Returns the named object, its contact stiffness against the pads of ``params``.

    Raises:
        InvalidNameError: If the name is unknown; the message lists the valid names.
    """
    cat = _catalogue(params)
    try:
        return cat[name]
    except KeyError:
        raise InvalidNameError("object", name, cat) from None
