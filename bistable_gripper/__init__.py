"""MuJoCo simulation of a source-free bistable fluidic gripper (reduced model)."""

from bistable_gripper.beam import (
    BeamSegment,
    FixtureBeam,
    default_fixture_beam,
    rectangular_second_moment,
    series_stiffness,
)
from bistable_gripper.bench import BenchConfig, BenchResult, run_bench
from bistable_gripper.chamber import (
    ChamberGeometry,
    ChamberLaw,
    TemplateChamberLaw,
    chamber_geometry,
    make_law,
)
from bistable_gripper.circuit import CircuitConfig, LiquidCircuit, hagen_poiseuille
from bistable_gripper.contact import block_stiffness, direct_solref, effective_mass
from bistable_gripper.exceptions import (
    BistableGripperError,
    ConfigError,
    DivergenceError,
    InvalidNameError,
    ModelError,
)
from bistable_gripper.materials import MATERIALS, Material, get_material
from bistable_gripper.plugin import ChamberBinding, ControlDispatcher, HydraulicPlugin
from bistable_gripper.pvcurve import PVCurve, pv_curve
from bistable_gripper.statemachine import (
    BistableStateMachine,
    GripperState,
    Schmitt,
    StateThresholds,
)

__all__ = [
    "MATERIALS",
    "BeamSegment",
    "BenchConfig",
    "BenchResult",
    "BistableGripperError",
    "BistableStateMachine",
    "ChamberBinding",
    "ChamberGeometry",
    "ChamberLaw",
    "CircuitConfig",
    "ConfigError",
    "ControlDispatcher",
    "DivergenceError",
    "FixtureBeam",
    "GripperState",
    "HydraulicPlugin",
    "InvalidNameError",
    "LiquidCircuit",
    "Material",
    "ModelError",
    "PVCurve",
    "Schmitt",
    "StateThresholds",
    "TemplateChamberLaw",
    "block_stiffness",
    "chamber_geometry",
    "default_fixture_beam",
    "direct_solref",
    "effective_mass",
    "get_material",
    "hagen_poiseuille",
    "make_law",
    "pv_curve",
    "rectangular_second_moment",
    "run_bench",
    "series_stiffness",
]
