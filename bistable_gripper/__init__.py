"""MuJoCo simulation of a source-free bistable fluidic gripper (reduced model)."""

from bistable_gripper.exceptions import (
    BistableGripperError,
    ConfigError,
    DivergenceError,
    InvalidNameError,
    ModelError,
)
from bistable_gripper.physics.axisym import EquilibriumPath, Profile, trace_path
from bistable_gripper.physics.beam import (
    BeamSegment,
    FixtureBeam,
    default_fixture_beam,
    rectangular_second_moment,
    series_stiffness,
)
from bistable_gripper.physics.chamber import (
    ChamberGeometry,
    ChamberLaw,
    HermiteTable,
    TabulatedChamberLaw,
    TemplateChamberLaw,
    chamber_geometry,
    make_law,
)
from bistable_gripper.physics.circuit import CircuitConfig, LiquidCircuit, hagen_poiseuille
from bistable_gripper.physics.design import DesignRow, design_study
from bistable_gripper.physics.materials import MATERIALS, Material, get_material
from bistable_gripper.physics.pvcurve import PVCurve, path_pv_curve, pv_curve
from bistable_gripper.physics.statemachine import (
    BistableStateMachine,
    GripperState,
    Schmitt,
    StateThresholds,
)
from bistable_gripper.physics.tables import DerivedCurve, chamber_law, derived_curve, derived_law
from bistable_gripper.runs.backends import make_backend
from bistable_gripper.runs.store import ResultStore, config_hash, read_rows
from bistable_gripper.runs.suite import SuiteConfig, SuiteResult, WindowEdges, run_suite
from bistable_gripper.runs.sweep import SweepResult, SweepSpec, load_spec, run_sweep
from bistable_gripper.sim.callback import Chamber, installed
from bistable_gripper.sim.contact import direct_solref, effective_mass
from bistable_gripper.sim.scene import GraspScene, assemble, gripper_layout
from bistable_gripper.task.motion import ArmIK, JointTrajectory
from bistable_gripper.task.object_files import ObjectFileError, ObjectSource, load_object_file
from bistable_gripper.task.object_sets import ObjectSet, load_object_set
from bistable_gripper.task.objects import (
    PAPER_OBJECTS,
    GraspObject,
    catalogue,
    file_object,
    flex_object,
    get_object,
    parametric_object,
)
from bistable_gripper.task.payload import PayloadLimit, payload_limit
from bistable_gripper.task.syringe_bench import BenchConfig, BenchResult, run_bench
from bistable_gripper.task.trial import (
    ENGINES,
    OUTCOMES,
    GraspTrial,
    GripperBinding,
    Phase,
    TrialConfig,
    TrialResult,
    TrialSeries,
    TrialSnapshot,
    TrialState,
    clear_caches,
    run_trial,
    warm_caches,
)

__all__ = [
    "ENGINES",
    "MATERIALS",
    "OUTCOMES",
    "PAPER_OBJECTS",
    "ArmIK",
    "BeamSegment",
    "BenchConfig",
    "BenchResult",
    "BistableGripperError",
    "BistableStateMachine",
    "Chamber",
    "ChamberGeometry",
    "ChamberLaw",
    "CircuitConfig",
    "ConfigError",
    "DerivedCurve",
    "DesignRow",
    "DivergenceError",
    "EquilibriumPath",
    "FixtureBeam",
    "GraspObject",
    "GraspScene",
    "GraspTrial",
    "GripperBinding",
    "GripperState",
    "HermiteTable",
    "InvalidNameError",
    "JointTrajectory",
    "LiquidCircuit",
    "Material",
    "ModelError",
    "ObjectFileError",
    "ObjectSet",
    "ObjectSource",
    "PVCurve",
    "PayloadLimit",
    "Phase",
    "Profile",
    "ResultStore",
    "Schmitt",
    "StateThresholds",
    "SuiteConfig",
    "SuiteResult",
    "SweepResult",
    "SweepSpec",
    "TabulatedChamberLaw",
    "TemplateChamberLaw",
    "TrialConfig",
    "TrialResult",
    "TrialSeries",
    "TrialSnapshot",
    "TrialState",
    "WindowEdges",
    "assemble",
    "catalogue",
    "chamber_geometry",
    "chamber_law",
    "clear_caches",
    "config_hash",
    "default_fixture_beam",
    "derived_curve",
    "derived_law",
    "design_study",
    "direct_solref",
    "effective_mass",
    "file_object",
    "flex_object",
    "get_material",
    "get_object",
    "gripper_layout",
    "hagen_poiseuille",
    "installed",
    "load_object_file",
    "load_object_set",
    "load_spec",
    "make_backend",
    "make_law",
    "parametric_object",
    "path_pv_curve",
    "payload_limit",
    "pv_curve",
    "read_rows",
    "rectangular_second_moment",
    "run_bench",
    "run_suite",
    "run_sweep",
    "run_trial",
    "series_stiffness",
    "trace_path",
    "warm_caches",
]
