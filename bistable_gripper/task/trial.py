"""One grasp trial: approach, descend onto the object, snap, lift 100 mm, hold 2 s.

`run_trial` is a pure function of its `TrialConfig` (picklable in, picklable out), so any
executor can run it; `GraspTrial` is the same trial as steppable phases. A `GraspScene`
can be passed in to reuse a compiled model across trials (`suite` does, one per worker).

The per-step work is compiled and written once: the hydraulics run inside ``mj_step`` as
MuJoCo's control callback (`bistable_gripper.sim.callback`), and the script below runs as
`bistable_gripper.task.script.after_step` after each step; their state lives in
``mjData.userdata``. This module plans the motion, steps MuJoCo through its bindings (so
a MuJoCo error is a Python exception) and reads the results. An observer gets a read-only
`TrialState` after every step.

Phases, all decided from physical quantities measured after each physics step:

* ``descend``: from a pre-grasp pose (fixture tips above the object) the TCP moves down,
  fast until the contact pad is near the object's top, then at the approach speed. It
  stops when the contact membrane has been pushed through its own snap
  (``contact_push >= TRIGGER_PUSH``), when the gripper pushes the object harder than
  the force limit (``too_large`` if the fixtures or palm carry it), or at the depth limit
  (``not_triggered``).
* ``settle``: the arm holds still while the gripping chambers snap; ends when the state
  machine reports GRIPPING or after ``settle_timeout_s``. No pad on the object: ``too_small``.
* ``lift`` and ``hold``: the TCP rises ``lift_height_m`` and holds ``hold_time_s``; the
  object must stay between the pads and rise at least 90 % of the lift (else ``slipped``).
"""

from __future__ import annotations

import dataclasses
import enum
import math
import platform
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import mujoco
import numpy as np

from bistable_gripper.choices import ENGINES, PROTOCOLS
from bistable_gripper.exceptions import (
    ConfigError,
    DivergenceError,
    InvalidNameError,
    ModelError,
    check_finite,
)
from bistable_gripper.params import DEFAULT, GripperParams
from bistable_gripper.physics import kernels as K
from bistable_gripper.physics.chamber import TabulatedChamberLaw, TemplateChamberLaw
from bistable_gripper.physics.circuit import CircuitConfig
from bistable_gripper.physics.statemachine import (
    GripperState,
    StateThresholds,
    machine_params,
)
from bistable_gripper.physics.tables import chamber_law
from bistable_gripper.sim import callback, native
from bistable_gripper.sim.scene import (
    DEFAULT_ARM,
    GRIPPER_PREFIX,
    OBJECT_XY,
    PANDA_HOME,
    GraspScene,
    gripper_layout,
    panda_spec,
    scene_key,
)
from bistable_gripper.sim.settings import (
    OTHER_STEP_FACTOR,
    POLICY_INTEGRATORS,
    PhysicsSettings,
)
from bistable_gripper.sim.stability import assess, check_stability
from bistable_gripper.task import script as S
from bistable_gripper.task.motion import ArmIK, JointTrajectory
from bistable_gripper.task.objects import GraspObject, get_object

__all__ = [
    "ENGINES",
    "OUTCOMES",
    "PROTOCOLS",
    "GraspTrial",
    "TrialConfig",
    "TrialResult",
    "TrialSeries",
    "TrialSnapshot",
    "TrialState",
    "clear_caches",
    "response_time",
    "run_trial",
    "warm_caches",
]

OUTCOMES = ("grasped", "too_small", "too_large", "slipped", "not_triggered")

# The constants below are the defaults of the `TrialConfig` fields of the same meaning
# (see its docstring for their sources); a trial can vary each.
#: Contact push fraction at which the membrane protocol stops [-] (TrialConfig.trigger_push).
TRIGGER_PUSH = 0.90


def push_depth(params: GripperParams = DEFAULT) -> float:
    """Planned push of the depth protocol [m] (TrialConfig.push_depth_m): the primed
    contact pad's face is driven this far below the object's top. chosen: the contact
    chamber's travel (press it home) plus 5 mm for a top that gives (the biscuit pack's
    wrapper has 4.5 mm of slack); on a firm top the arm's force limit ends the push once it
    is home."""
    return params.CONTACT_TRAVEL + 0.005


#: Circuit pressure that says the object is pushing the contact chamber [Pa]
#: (TrialConfig.onset_pressure_pa; chosen: above the primed circuit's and the approach's
#: few pascals, below the 6-7 kPa snap onset). The pressure protocol's stroke starts here,
#: and the pressure-signal timings (`TrialResult.pressure_trigger_time_s`) count from it.
ONSET_PRESSURE = 1500.0


def push_stroke(params: GripperParams = DEFAULT) -> float:
    """How far the pressure protocol descends after the onset [m]
    (TrialConfig.push_stroke_m): the contact chamber's travel (by construction: the program
    presses it home; the arm's force limit ends the push once it is, and a shorter stroke
    leaves it short of its latch, so near the gap it snaps back out at the lift and the
    object slips)."""
    return params.CONTACT_TRAVEL


#: Band around the plateau in which the pressure signal has reached it [-] and its floor [Pa]
#: (`TrialResult.response_time_s`; chosen: 10 % of the plateau, at least 200 Pa, the
#: paper's sensor's resolution scale on a 1-7 kPa signal).
RESPONSE_BAND, RESPONSE_FLOOR = 0.10, 200.0
#: How far the palm may go below the object's top before the descent gives up [m]
#: (chosen: a soft object's top gives way before it presses the contact chamber home).
DEPTH_LIMIT = 0.025
#: Time the arm gets to catch up with the end of the descent trajectory [s] (chosen: the
#: Panda's position servos lag ~0.1 s).
TRACKING_LAG = 0.3
#: Kinetic energy of the whole scene above which a trial has diverged [J] (chosen: the
#: arm moving at its trial speeds carries ~0.02 J; 1 J is a 100 g object at 4.5 m/s).
KINETIC_ENERGY_LIMIT = 1.0


def pad_speed_limit(params: GripperParams = DEFAULT) -> float:
    """Fastest a membrane pad may move [m/s] (TrialConfig.pad_speed_limit_m_s).

    A chamber's snap releases at most the energy between its law's peak and valley: 0.8 mJ
    for a gripping chamber, ~2.5 mJ for the larger contact chamber snapping home on its own
    (1.5 x the pressure over 1.75 x the area, 1.2 x the travel); twice that, 5 mJ, on the
    lightest pad (2.9 g) is 1.9 m/s, energy no snap can supply: a contact or the hydraulics
    made it up (an over-stiff contact rings the pads with no NaN and no MuJoCo warning).
    Trials measure <= 1.5 m/s.
    """
    return math.sqrt(2.0 * 5.0e-3 / min(params.PAD_MASS, params.CONTACT_PAD_MASS))


#: Deepest contact penetration a trial accepts [m] (chosen: a soft object's legitimate
#: dent under the contact pad stays below 15 mm in the suite).
PENETRATION_LIMIT = 0.030
#: Pad normal force above which a pad counts as on the object, and below which it has
#: left it [N] (hysteresis, chosen well below any grip force and above solver noise).
PAD_CONTACT_ON = 0.05
PAD_CONTACT_OFF = 0.01
#: The adaptive policy's kinds of step (script.STEP_*: their indices).
STEP_KINDS = S.STEP_KINDS
#: The adaptive policy's thresholds (TrialConfig fields of the same meaning; measured with
#: its steps, `bistable_gripper.sim.settings.APPROACH_STEP`).
APPROACH_MARGIN = 0.5e-3
STEADY_FORCE_REL, STEADY_FORCE_ABS, STEADY_TIME = 0.02, 2e-3, 0.05


#: The snap is complete when both gripping membranes have made this fraction of their
#: stroke from the trigger to where they settled [-] (chosen: a 90 % rise time; a band
#: the membranes must stay in for good depended on the beam's 19 Hz ringing after the
#: arrival: 14 % apart between two timesteps on the fish-oil bottle).
SNAP_RISE = 0.90
#: Smallest stroke that counts as a snap's [m] (2 % of the 10 mm travel; a membrane that
#: moved less than this ends its snap at the trigger).
SNAP_BAND = 0.2e-3


def snap_end_time(track: np.ndarray, trigger_s: float | None, settled_s: float) -> float | None:
    """When the snap completed: both gripping membranes past `SNAP_RISE` of their stroke.

    ``snap_duration_s`` is the trigger to this time. The state machine's GRIPPING (speed
    below 5 mm/s for 50 ms) says *that* the membranes settled; *when* they did is taken
    from their positions: the first time each has made 90 % of its stroke from the
    trigger to where it settled (a rise time, crossed once during the fast arrival),
    the later of the two.

    Args:
        track: Rows (time [s], left x [m], right x [m]), one per step, up to ``settled_s``.
        trigger_s: The snap's trigger time [s] (None: no snap).
        settled_s: The time GRIPPING was entered [s].
    """
    if trigger_s is None or len(track) == 0:
        return None
    t = track[:, 0]
    rows = (t >= trigger_s) & (t <= settled_s)
    if not rows.any():
        return None
    seg = track[rows]
    start, final = seg[0, 1:], seg[-1, 1:]
    end = float(seg[0, 0])
    for k in range(2):
        stroke = final[k] - start[k]
        if abs(stroke) < SNAP_BAND:
            continue
        made = (seg[:, 1 + k] - start[k]) / stroke
        end = max(end, float(seg[int(np.argmax(made >= SNAP_RISE)), 0]))
    return end


def response_time(signal: np.ndarray, onset_s: float | None,
                  end_s: float | None) -> float | None:
    """How long the pressure signal takes from its onset to reach its plateau [s].

    The plateau is the signal's mean over the last 50 ms before ``end_s`` (the lift's
    start); the signal has reached it at the first sample after its peak within
    `RESPONSE_BAND` of the plateau (at least `RESPONSE_FLOOR`): the snap's pressure
    response, then its fall (the transient drop) onto the holding level.

    Args:
        signal: Rows (time [s], circuit pressure [Pa]), one per step.
        onset_s: When the signal first read the onset pressure [s] (None: never).
        end_s: The lift's start [s] (None: no lift, no plateau to settle on).
    """
    if onset_s is None or end_s is None:
        return None
    t = signal[:, 0]
    seg = signal[(t >= onset_s) & (t <= end_s)]
    if len(seg) == 0:
        return None
    tail = seg[seg[:, 0] >= end_s - 0.05, 1]
    plateau = float(np.mean(list(tail))) if len(tail) else float(seg[-1, 1])
    band = max(RESPONSE_BAND * abs(plateau), RESPONSE_FLOOR)
    top = int(np.argmax(seg[:, 1]))
    # After an overshoot, from the peak (the snap's response, then the fall onto the
    # hold); a signal that rises onto its plateau without one, from the onset.
    after = seg[top:] if seg[top, 1] > plateau + band else seg
    inside = np.flatnonzero(np.abs(after[:, 1] - plateau) <= band)
    reached = after[inside[0], 0] if inside.size else after[-1, 0]
    return float(reached - onset_s)


class Phase(enum.IntEnum):
    """Phase of a trial's script (the state machine tracks the gripper separately)."""

    DESCEND = 0
    SETTLE = 1
    LIFT = 2
    HOLD = 3
    DONE = 4


@dataclass(frozen=True)
class TrialConfig(PhysicsSettings):
    """Everything a trial depends on (SI units): the physics settings (`PhysicsSettings`:
    ``params``, ``timestep_s``, ``integrator``, ``circuit_variant``, ``air_fraction``,
    ``chamber_material``, ``tilt_deg``, ``law``, ``arm`` and the step policy) and the
    trial's own.

    A field left None takes the model's value when the config is made (``obj``: the
    centrifuge tube against the model's pads; ``push_depth_m``, ``push_stroke_m``,
    ``pad_speed_limit_m_s``: `push_depth`, `push_stroke`, `pad_speed_limit`).

    Attributes:
        obj: The object (`bistable_gripper.task.objects`).
        gap_m: Fixture gap [m].
        seed: Seeds the placement jitter.
        placement_jitter_m: Uniform placement error of the object, each axis [m].
        approach_speed_m_s: TCP speed of the final descent onto the object [m/s].
        fast_speed_m_s: TCP speed of the pre-grasp descent and of the lift [m/s].
        lift_height_m: How far the TCP rises after the grasp [m].
        hold_time_s: How long the object is held at the top [s].
        force_limit_n: Push on the object that stops the descent [N].
        settle_timeout_s: Longest wait for the snap after the descent stopped [s].
        record: Keep the per-step time series on the result.
        force_unstable: Run even past the measured stable limit (stability.py); the
            result then carries the pre-check's warning.
        engine: ``auto`` or ``compiled``: both run the one compiled implementation
            (kept so existing calls and ``--engine`` stay valid).
        protocol: How the descent ends (`PROTOCOLS`): ``depth`` (the default: to a depth
            planned from the object's height, `push_depth_m`), ``pressure`` (on the
            circuit pressure's onset, then `push_stroke_m`) or ``membrane`` (on the
            contact membrane's position: the simulation's internals, for comparisons).
        push_depth_m: Planned push of the contact pad's face below the object's top
            (depth protocol) [m].
        onset_pressure_pa: Circuit pressure the sensor reads when the object pushes the
            contact chamber [Pa]: the pressure protocol's stroke and the pressure-signal
            timings start there.
        push_stroke_m: Descent after the onset (pressure protocol) [m].
        trigger_push: Contact push fraction at which the membrane protocol stops [-]: the contact
            membrane is then past its own reverse snap (the template's valley at 27 % of
            travel from the snapped side is passed at push 0.73), so it completes the
            stroke by itself (chosen).
        depth_limit_m: How far the palm may go below the object's top before the
            descent gives up [m] (chosen: a soft object's top gives way before it
            presses the contact chamber home).
        tracking_lag_s: Time the arm gets to catch up with the end of the descent [s]
            (chosen: the Panda's position servos lag ~0.1 s).
        pad_contact_on_n, pad_contact_off_n: Pad normal force above which a pad counts
            as on the object, and below which it has left it [N] (hysteresis, chosen
            well below any grip force and above solver noise).
        kinetic_energy_limit_j: Kinetic energy of the whole scene above which a trial
            has diverged [J] (chosen: the arm at its trial speeds carries ~0.02 J; 1 J is
            a 100 g object at 4.5 m/s).
        pad_speed_limit_m_s: Fastest a membrane pad may move [m/s]. A snap releases at
            most ~1 mJ per chamber (the 45° P-V loop encloses 0.81 mJ) and trials
            measure at most 0.38 m/s; 1 m/s on the pad is energy no snap can supply: a
            contact or the hydraulics made it up.
        penetration_limit_m: Deepest contact penetration a trial accepts [m] (chosen: a
            soft object's legitimate dent under the contact pad stays below 15 mm).
        thresholds: The bistable state machine's hysteresis bands.
        arm_collisions: Let the arm's links collide with the table and the object
            (off by default: a trial's motion keeps them clear, and off makes a step
            cheaper; `GraspScene.set_arm_collisions`).
        approach_margin_m: How near a gripper part may come to the object before the
            contact window's step starts [m] (`APPROACH_MARGIN`).
        steady_force_rel, steady_force_abs_n: A pad force is steady while it changes by
            at most ``rel`` of its value plus ``abs`` per step [-], [N].
        steady_time_s: How long all three pad forces must be steady before the hold's
            step [s].
    """

    obj: GraspObject = None  # type: ignore[assignment]  # None: the centrifuge tube
    gap_m: float = 0.040
    seed: int = 0
    placement_jitter_m: float = 0.0
    approach_speed_m_s: float = 0.020
    fast_speed_m_s: float = 0.050
    lift_height_m: float = 0.100
    hold_time_s: float = 2.0
    force_limit_n: float = 20.0
    settle_timeout_s: float = 1.0
    record: bool = True
    force_unstable: bool = False
    engine: str = "auto"
    protocol: str = "pressure"
    push_depth_m: float = None  # type: ignore[assignment]  # None: push_depth(params)
    onset_pressure_pa: float = ONSET_PRESSURE
    push_stroke_m: float = None  # type: ignore[assignment]  # None: push_stroke(params)
    trigger_push: float = TRIGGER_PUSH
    depth_limit_m: float = DEPTH_LIMIT
    tracking_lag_s: float = TRACKING_LAG
    pad_contact_on_n: float = PAD_CONTACT_ON
    pad_contact_off_n: float = PAD_CONTACT_OFF
    kinetic_energy_limit_j: float = KINETIC_ENERGY_LIMIT
    pad_speed_limit_m_s: float = None  # type: ignore[assignment]  # None: pad_speed_limit
    penetration_limit_m: float = PENETRATION_LIMIT
    thresholds: StateThresholds = field(default_factory=StateThresholds)
    arm_collisions: bool = False
    approach_margin_m: float = APPROACH_MARGIN
    steady_force_rel: float = STEADY_FORCE_REL
    steady_force_abs_n: float = STEADY_FORCE_ABS
    steady_time_s: float = STEADY_TIME

    def __post_init__(self) -> None:
        super().__post_init__()
        p = self.params
        for name, default in (("obj", lambda: get_object("centrifuge-tube", p)),
                              ("push_depth_m", lambda: push_depth(p)),
                              ("push_stroke_m", lambda: push_stroke(p)),
                              ("pad_speed_limit_m_s", lambda: pad_speed_limit(p))):
            if getattr(self, name) is None:
                object.__setattr__(self, name, default())
        if not isinstance(self.obj, GraspObject):
            raise ConfigError(f"obj={self.obj!r} is not a GraspObject")
        gripper_layout(self.gap_m)
        if not isinstance(self.arm_collisions, bool):
            raise ConfigError(f"arm_collisions={self.arm_collisions!r} must be true or false")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"seed={self.seed!r} must be a non-negative integer")
        check_finite("placement_jitter", self.placement_jitter_m, nonnegative=True, unit="m")
        if self.placement_jitter_m > 0.005:
            raise ConfigError(f"placement_jitter={self.placement_jitter_m * 1e3:g} mm must be at "
                              "most 5 mm")
        for name, lo, hi in (("approach_margin_m", 1e-5, 0.01), ("steady_force_rel", 0.0, 1.0),
                             ("steady_force_abs_n", 0.0, 1.0), ("steady_time_s", 0.0, 1.0)):
            v = check_finite(name, getattr(self, name), nonnegative=True)
            if not lo <= v <= hi:
                raise ConfigError(f"{name}={v:g} is outside [{lo:g}, {hi:g}]")
        if self.engine == "python":
            raise ConfigError("engine='python' was removed: every trial runs the one "
                              "compiled implementation (engine 'auto' or 'compiled'; "
                              "NUMBA_DISABLE_JIT=1 runs its kernels as Python)")
        if self.engine not in ENGINES:
            raise InvalidNameError("engine", self.engine, ENGINES)
        if not isinstance(self.thresholds, StateThresholds):
            raise ConfigError(f"thresholds={self.thresholds!r} is not a StateThresholds")
        if self.protocol not in PROTOCOLS:
            raise InvalidNameError("protocol", self.protocol, PROTOCOLS)
        for name, lo, hi in (("trigger_push", 0.05, 1.0), ("depth_limit_m", 0.0, 0.1),
                             ("push_depth_m", 0.0, 0.04), ("push_stroke_m", 0.0, 0.04),
                             ("onset_pressure_pa", 1.0, 1e5),
                             ("tracking_lag_s", 0.0, 5.0), ("pad_contact_on_n", 1e-6, 10.0),
                             ("pad_contact_off_n", 0.0, 10.0),
                             ("kinetic_energy_limit_j", 1e-6, 1e6),
                             ("pad_speed_limit_m_s", 1e-3, 1e3),
                             ("penetration_limit_m", 1e-5, 1.0)):
            v = check_finite(name, getattr(self, name), nonnegative=True)
            if not lo <= v <= hi:
                raise ConfigError(f"{name}={v:g} is outside [{lo:g}, {hi:g}]")
        if not self.pad_contact_off_n < self.pad_contact_on_n:
            raise ConfigError(f"pad_contact_off_n={self.pad_contact_off_n:g} must be below "
                              f"pad_contact_on_n={self.pad_contact_on_n:g} [N]")
        for name, lo, hi in (("approach_speed_m_s", 1e-3, 0.2), ("fast_speed_m_s", 1e-3, 0.5),
                             ("lift_height_m", 0.0, 0.3), ("hold_time_s", 0.0, 600.0),
                             ("force_limit_n", 1.0, 200.0), ("settle_timeout_s", 0.05, 10.0)):
            v = check_finite(name, getattr(self, name), nonnegative=True)
            if not lo <= v <= hi:
                raise ConfigError(f"{name}={v:g} is outside [{lo:g}, {hi:g}]")


class TrialSeries(NamedTuple):
    """Per-step time series of a trial (SI units; one row per physics step)."""

    time_s: np.ndarray
    circuit_pressure_pa: np.ndarray  # At the T-junction.
    chamber_pressure_pa: np.ndarray  # (n, 3): left, right, contact.
    chamber_volume_m3: np.ndarray  # (n, 3): swept volume of each membrane.
    membrane_x_m: np.ndarray  # (n, 3): membrane coordinates.
    pad_force_n: np.ndarray  # (n, 3): normal force of each pad on the object.
    object_z_m: np.ndarray  # Object centre height.
    state: np.ndarray  # GripperState values.
    phase: np.ndarray  # Phase values.


class TrialResult(NamedTuple):
    """Outcome and figures of one trial (SI units; `to_json` gives the contract's)."""

    config: TrialConfig
    outcome: str
    triggered: bool
    lift_height_m: float
    trigger_time_s: float | None
    snap_duration_s: float | None
    peak_pressure_pa: float
    hold_pressure_pa: float | None
    grip_force_n: float | None  # Mean normal force per gripping pad during the hold.
    hold_duration_s: float  # How long the object was held at the top [s].
    volume_error_rel: float
    sim_time_s: float
    wall_time_s: float
    steps: int
    warnings: tuple[str, ...]
    transitions: tuple[tuple[float, str], ...]  # (time, state entered).
    series: TrialSeries | None
    engine: str = "compiled"  # The implementation that ran it (one since issue 11).
    stop_time_s: float | None = None  # When the descent stopped [s].
    lift_start_s: float | None = None  # When the lift started [s].
    hold_start_s: float | None = None  # When the hold started [s].
    # From the circuit pressure signal, as the paper's sensor sees it: when it first read
    # `TrialConfig.onset_pressure_pa` [s], and how long from then until it settled on its
    # plateau before the lift (`response_time`) [s]; None if it never did.
    pressure_trigger_time_s: float | None = None
    response_time_s: float | None = None
    # The step policy's steps of each kind (`STEP_KINDS`) [s] and how many it took.
    step_sizes_s: tuple[float, ...] = ()
    steps_by_kind: tuple[int, ...] = ()

    @property
    def grasped(self) -> bool:
        """Whether the object was lifted and held."""
        return self.outcome == "grasped"

    def to_json(self) -> dict[str, object]:
        """The ``trial --json`` fields of docs/design.md (mm, kPa), plus provenance."""
        def kpa(v: float | None) -> float | None:
            return None if v is None else round(v / 1e3, 6)
        cfg = self.config
        return {
            "outcome": self.outcome,
            "grasped": self.grasped,
            "triggered": self.triggered,
            "lift_height_mm": round(self.lift_height_m * 1e3, 4),
            "trigger_time_s": (None if self.trigger_time_s is None
                               else round(self.trigger_time_s, 6)),
            "snap_duration_s": (None if self.snap_duration_s is None
                                else round(self.snap_duration_s, 6)),
            "peak_pressure_kpa": kpa(self.peak_pressure_pa),
            "hold_pressure_kpa": kpa(self.hold_pressure_pa),
            "grip_force_n": None if self.grip_force_n is None else round(self.grip_force_n, 6),
            "hold_duration_s": round(self.hold_duration_s, 6),
            "volume_error_rel": self.volume_error_rel,
            "sim_time_s": round(self.sim_time_s, 6),
            "wall_time_s": round(self.wall_time_s, 4),
            "steps": self.steps,
            "gap_mm": round(cfg.gap_m * 1e3, 6),
            "object": cfg.obj.to_json(),
            "seed": cfg.seed,
            "timestep_ms": round(cfg.timestep_s * 1e3, 9),
            "integrator": cfg.integrator,
            "circuit_variant": cfg.circuit_variant,
            "engine": self.engine,
            "protocol": cfg.protocol,
            "law": cfg.law,
            "arm": cfg.arm,
            "step_policy": cfg.step_policy,
            "arm_collisions": cfg.arm_collisions,
            "steps_by_kind": dict(zip(STEP_KINDS, self.steps_by_kind, strict=False)),
            "step_ms": {k: round(h * 1e3, 9)
                        for k, h in zip(STEP_KINDS, self.step_sizes_s, strict=False)},
            "pressure_trigger_time_s": (None if self.pressure_trigger_time_s is None
                                        else round(self.pressure_trigger_time_s, 6)),
            "response_time_s": (None if self.response_time_s is None
                                else round(self.response_time_s, 6)),
            "transitions": [{"time_s": round(t, 6), "state": s} for t, s in self.transitions],
            "warnings": list(self.warnings),
            # The constants that differ from the default model's (--params, --set; the
            # strict calibration's three); {} for the default model.
            "params_overrides": cfg.params.overrides(),
            "mujoco_version": mujoco.__version__,
            "platform": platform.platform(),
        }


class _Workspace:
    """Compiled scene and IK model that a worker keeps across trials."""

    def __init__(self) -> None:
        self.scenes: dict[tuple[float, str | None, str, GripperParams], GraspScene] = {}
        self.iks: dict[str, ArmIK] = {}

    def scene(self, cfg: TrialConfig) -> GraspScene:
        # One compiled scene per gap and model (a trial sets its timestep and integrator on
        # it); a file or flex object's scene holds its geometry: one per object and gap.
        key = (cfg.gap_m, scene_key(cfg.obj), cfg.arm, cfg.params)
        sc = self.scenes.get(key)
        if sc is None:
            sc = GraspScene(cfg.gap_m, timestep_s=cfg.timestep_s, integrator=cfg.integrator,
                            source=cfg.obj.source,
                            flex=cfg.obj if cfg.obj.soft_model == "flex" else None,
                            arm=cfg.arm, params=cfg.params)
            self.scenes[key] = sc
        return sc

    def arm_ik(self, arm: str = DEFAULT_ARM) -> ArmIK:
        ik = self.iks.get(arm)
        if ik is None:
            ik = self.iks[arm] = ArmIK(panda_spec(visual=False, arm=arm), PANDA_HOME)
        return ik


_WORKSPACE = _Workspace()


def warm_caches(configs: list[TrialConfig]) -> None:
    """Builds this process's scenes and IK model for ``configs`` and loads the compiled code.

    A suite calls it before forking its workers, which then inherit all of it instead of
    each compiling the same scenes and loading the same machine code.
    """
    for cfg in configs:
        _WORKSPACE.scene(cfg)  # cached by gap: built once each
        _WORKSPACE.arm_ik(cfg.arm)
    if configs:
        # One short trial runs every code path once (numba loads the cached code on its
        # first call). It may end in any outcome, and a refusal or divergence is the
        # trial's own business, not the warm-up's.
        try:
            GraspTrial(dataclasses.replace(configs[0], hold_time_s=0.0, record=False)).run()
        except (ConfigError, DivergenceError, ModelError):
            pass


def clear_caches() -> None:
    """Forgets this process's compiled scenes and IK model (the next trial builds anew)."""
    _WORKSPACE.scenes.clear()
    _WORKSPACE.iks.clear()


class TrialSnapshot(NamedTuple):
    """An immutable copy of a `TrialState` (SI units)."""

    time_s: float
    step: int
    phase: Phase
    gripper_state: GripperState
    contact_push: float
    grip_closure: float
    circuit_pressure_pa: float
    chamber_pressure_pa: tuple[float, ...]
    membrane_x_m: tuple[float, ...]
    pad_force_n: tuple[float, ...]
    object_z_m: float
    triggered: bool
    stop_time_s: float | None
    lift_start_s: float | None
    hold_start_s: float | None


def _opt(v: float) -> float | None:
    return None if v != v else float(v)


_PHASES = tuple(Phase)
_GSTATES = tuple(GripperState)


def _index(dtype: np.dtype, name: str, base: int = 0) -> int:
    """Index of a record field in a float64/int64 view of userdata."""
    fields = dtype.fields
    assert fields is not None
    return base + int(fields[name][1]) // 8


class TrialState:
    """What an observer may read after a step: a read-only view of the trial's state.

    The values are read from the hydraulic and trial records in ``mjData.userdata`` when
    asked for (plain array indexing, so the view costs next to nothing per step); it
    changes as the trial steps, `frozen` keeps a copy. ``model`` and ``data`` are
    MuJoCo's, for poses and velocities; an observer must not write to them.
    """

    __slots__ = ("_f", "_i", "_oz", "config", "data", "laws", "model", "scene", "warnings")

    _H = callback.HYD_STATE_SIZE
    _JUNCTION = _index(K.HYD_STATE, "junction")
    _PRESSURE = _index(K.HYD_STATE, "pressure")
    _X = _index(K.HYD_STATE, "x")
    _STEPS = _index(S.TRIAL_STATE, "steps", _H)
    _PHASE = _index(S.TRIAL_STATE, "phase", _H)
    _STATE = _index(S.TRIAL_STATE, "state", _H)
    _PUSH = _index(S.TRIAL_STATE, "last_push", _H)
    _CLOSURE = _index(S.TRIAL_STATE, "last_closure", _H)
    _PAD = _index(S.TRIAL_STATE, "pad_force", _H)
    _TRIGGERED = _index(S.TRIAL_STATE, "triggered", _H)
    _STOP = _index(S.TRIAL_STATE, "stop_t", _H)
    _LIFT = _index(S.TRIAL_STATE, "lift_start_t", _H)
    _HOLD = _index(S.TRIAL_STATE, "hold_start_t", _H)
    _TRIGGER = _index(S.TRIAL_STATE, "trigger_t", _H)
    _SNAP_START = _index(S.TRIAL_STATE, "snap_start_t", _H)
    _SETTLED = _index(S.TRIAL_STATE, "settled_t", _H)

    def __init__(self, trial: GraspTrial) -> None:
        self.config: TrialConfig = trial.config
        self.laws = trial.laws  # the chambers' laws (left, right, contact)
        self.warnings = trial.warnings  # the stability pre-check's, if any
        self.scene: GraspScene = trial.scene
        self.model: mujoco.MjModel = trial.scene.model
        self.data: mujoco.MjData = trial.scene.data
        self._f = self.data.userdata
        self._i = self.data.userdata.view(np.int64)
        self._oz = trial.scene.object_qadr + 2

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    @property
    def step(self) -> int:
        """Physics steps taken [-]."""
        return int(self._i[self._STEPS])

    @property
    def phase(self) -> Phase:
        return _PHASES[self._i[self._PHASE]]

    @property
    def gripper_state(self) -> GripperState:
        return _GSTATES[self._i[self._STATE]]

    @property
    def contact_push(self) -> float:
        """Contact-membrane push fraction fed to the state machine [-]."""
        return float(self._f[self._PUSH])

    @property
    def grip_closure(self) -> float:
        """Gripping-membrane closure fraction fed to the state machine [-]."""
        return float(self._f[self._CLOSURE])

    @property
    def circuit_pressure_pa(self) -> float:
        """Pressure at the T-junction, where the paper's sensor sat [Pa]."""
        return float(self._f[self._JUNCTION])

    @property
    def chamber_pressure_pa(self) -> tuple[float, ...]:
        """Left, right and contact chamber pressure [Pa]."""
        return tuple(self._f[self._PRESSURE:self._PRESSURE + 3].tolist())

    @property
    def membrane_x_m(self) -> tuple[float, ...]:
        """Left, right and contact membrane coordinate [m]."""
        return tuple(self._f[self._X:self._X + 3].tolist())

    @property
    def pad_force_n(self) -> tuple[float, ...]:
        """Normal force of each pad (left, right, contact) on the object [N]."""
        return tuple(self._f[self._PAD:self._PAD + 3].tolist())

    @property
    def object_z_m(self) -> float:
        return float(self.data.qpos[self._oz])

    @property
    def triggered(self) -> bool:
        return bool(self._i[self._TRIGGERED])

    @property
    def stop_time_s(self) -> float | None:
        return _opt(self._f[self._STOP])

    @property
    def lift_start_s(self) -> float | None:
        return _opt(self._f[self._LIFT])

    @property
    def hold_start_s(self) -> float | None:
        return _opt(self._f[self._HOLD])

    @property
    def trigger_time_s(self) -> float | None:
        """The state machine's trigger (PRIMED -> PRESSED of the current snap) [s]."""
        return _opt(self._f[self._TRIGGER])

    @property
    def snap_start_s(self) -> float | None:
        """When SNAPPING was entered for the current snap [s]."""
        return _opt(self._f[self._SNAP_START])

    @property
    def settled_time_s(self) -> float | None:
        """When GRIPPING was entered [s]."""
        return _opt(self._f[self._SETTLED])

    def frozen(self) -> TrialSnapshot:
        """An immutable copy of every field."""
        return TrialSnapshot(*(getattr(self, f) for f in TrialSnapshot._fields))


def _fatal(exc: Exception, t: float) -> DivergenceError:
    return DivergenceError(f"MuJoCo error at t={t:.6g} s: {exc}")


#: Rows of the time series a trial buffers before it keeps them (8192 x 17 doubles).
CHUNK_ROWS = 8192
#: Transitions of the state machine a trial records at most (more is chatter; a stiff
#: object at a coarse step can legitimately toggle PRIMED/PRESSED a hundred times).
MAX_TRANSITIONS = 1024


GripperLaw = TemplateChamberLaw | TabulatedChamberLaw


#: Largest elastic force at the contact membrane's primed position, as a fraction of its
#: law's largest force over the travel, for the primed gripper to count as at rest [-]
#: (chosen: a bistable law's snapped state is a zero of F, to interpolation error).
PRIMED_FORCE_TOLERANCE = 0.01


def primed_force_warning(contact: GripperLaw, law_name: str,
                         params: GripperParams = DEFAULT) -> str | None:
    """A warning if the contact chamber's law has no rest state where the scene primes it.

    The scene primes the contact membrane at the model's ``CONTACT_TRAVEL`` (snapped). A
    bistable law has a zero of its elastic force there; a monostable one (the derived law
    today) pushes its liquid into the gripping chambers at once, so the pressure
    protocol's onset fires before any contact and the gripper never latches.
    """
    x = params.CONTACT_TRAVEL
    f = float(contact.force(x))
    scale = max(abs(float(contact.force(xi)))
                for xi in np.linspace(0.0, max(x, contact.travel), 201))
    if abs(f) <= PRIMED_FORCE_TOLERANCE * scale:
        return None
    return (f"the contact chamber's {law_name} law has no rest state at its primed position "
            f"(elastic force {f:.3g} N at {x * 1e3:.1f} mm, {abs(f) / scale:.0%} of its "
            f"largest; the law's travel {contact.travel * 1e3:.1f} mm): it is monostable, "
            "so the primed membrane pushes liquid into the gripping chambers at once")


def gripper_chambers(laws: tuple[GripperLaw, GripperLaw, GripperLaw],
                     params: GripperParams = DEFAULT) -> tuple[callback.Chamber, ...]:
    """The gripper's three chambers (left, right, contact) as the callback maps them, on
    the model's tubes."""
    grip, _, contact = laws
    g = GRIPPER_PREFIX
    return (
        callback.Chamber("left", grip, g + "left_pad_joint", g + "left_membrane",
                         grip.geometry.cavity_volume_m3, params.TUBE_LENGTH_GRIPPING),
        callback.Chamber("right", laws[1], g + "right_pad_joint", g + "right_membrane",
                         laws[1].geometry.cavity_volume_m3, params.TUBE_LENGTH_GRIPPING),
        callback.Chamber("contact", contact, g + "contact_pad_joint", g + "contact_membrane",
                         contact.geometry.cavity_volume_m3, params.TUBE_LENGTH_CONTACT,
                         fill_x_m=contact.travel))


class GripperBinding:
    """The gripper's hydraulics and the script's record bound to a placed scene.

    Writes the hydraulics into the model (`callback.configure`), fills the circuit in
    ``userdata``, builds the script's `script.TRIAL_PARAMS` record and the buffers it
    points at (kept alive here), and resets the script's state. A trial and the dm_env
    environment both use it, so both run the same compiled sensing, guard and state
    machine (`script.monitor`, `script.after_step`).

    Args:
        scene: A scene with its object placed and its state set.
        cfg: The settings (chamber silicone, circuit, limits, thresholds).
        obj_z0: The object's height the lift is measured from [m].
        descent_end_s: End of the descent trajectory [s] (a trial's; else 0).
        max_sim_time_s: Simulated-time budget [s].
    """

    def __init__(self, scene: GraspScene, cfg: TrialConfig, obj_z0: float, *,
                 descent_end_s: float = 0.0, max_sim_time_s: float = math.inf) -> None:
        self.scene = sc = scene
        m, d = sc.model, sc.data
        gp = cfg.params
        grip = chamber_law(cfg.law, "gripping", cfg.chamber_material, cfg.tilt_deg, gp)
        contact = chamber_law(cfg.law, "contact", cfg.chamber_material, cfg.tilt_deg, gp)
        self.laws = (grip, grip, contact)
        self.chambers = gripper_chambers(self.laws, gp)
        callback.configure(m, self.chambers, CircuitConfig(variant=cfg.circuit_variant,
                                                           air_fraction=cfg.air_fraction,
                                                           params=gp))
        # Refuse (or, forced, warn about) a setting past the measured stable limit.
        warning = check_stability(m, self.laws, force=cfg.force_unstable, params=gp)
        self.warnings: list[str] = [] if warning is None else [warning]
        primed = primed_force_warning(contact, cfg.law, gp)
        if primed is not None:
            self.warnings.append(primed)
        self.hydraulics = callback.hydraulic_state(d)
        n_user = callback.HYD_STATE_SIZE + S.TRIAL_STATE.itemsize // 8
        if n_user > d.userdata.shape[0]:
            raise ModelError(f"the scene reserves {d.userdata.shape[0]} userdata entries, "
                             f"the gripper needs {n_user}")
        self.record = d.userdata[callback.HYD_STATE_SIZE:n_user].view(S.TRIAL_STATE)
        self.rows = np.zeros((CHUNK_ROWS, S.NCOLS))
        self.transitions = np.zeros((MAX_TRANSITIONS, 3))
        self._warn0 = np.zeros(len(d.warning.number), dtype=np.int64)
        self._wrench = np.zeros(6)
        role = np.full(m.ngeom, -2, dtype=np.int64)
        assert sc.object is not None
        role[sorted(sc.object_geom_ids(sc.object))] = -3  # a flex object has none
        gg = sc.gripper_geoms
        for k, side in enumerate(("left", "right")):
            for part in ("", "_upper", "_lower"):
                role[gg[f"{side}_pad{part}"]] = k
        role[gg["contact_pad"]] = 2
        role[[gg["left_fixture"], gg["right_fixture"], gg["palm"]]] = -1
        self._role = role
        # The largest step every stability limit allows (any caller's coarser step).
        self.safe_step_s = assess(m, self.laws, gp).safe_timestep_s
        if cfg.integrator not in POLICY_INTEGRATORS:
            self.safe_step_s = min(self.safe_step_s, OTHER_STEP_FACTOR * float(m.opt.timestep))
        self._parts = np.flatnonzero(role >= -1).astype(np.int64)
        # The object's geoms that collide (an unused core slot is the object's too).
        collides = (m.geom_contype != 0) | (m.geom_conaffinity != 0)
        self._object_geoms = np.flatnonzero((role == -3) & collides).astype(np.int64)
        adaptive = cfg.step_policy == "adaptive"
        base = float(m.opt.timestep)
        if adaptive:
            # Every step the policy can take is within the measured stable limit.
            safe = self.safe_step_s
            steps = [max(base, min(h, safe)) for h in (cfg.approach_step_s, base,
                                                        cfg.liftoff_step_s, cfg.hold_step_s)]
        else:
            steps = [base] * 4
        self.steps_s = tuple(steps)
        o = native.offsets()
        self.params = P = np.zeros(1, S.TRIAL_PARAMS)
        p = P[0]
        p["m_addr"], p["d_addr"] = native.struct_address(m), native.struct_address(d)
        p["o_time"], p["o_qpos"], p["o_qvel"] = o.d_time, o.d_qpos, o.d_qvel
        p["o_act"], p["o_ctrl"], p["o_userdata"] = o.d_act, o.d_ctrl, o.d_userdata
        p["o_ncon"], p["o_energy"], p["o_warning"] = o.d_ncon, o.d_energy, o.d_warning
        p["o_contact"] = o.d_contact
        p["warning_size"], p["warning_number"] = o.warning_size, o.warning_number
        p["contact_size"], p["contact_dist"] = o.contact_size, o.contact_dist
        p["contact_frame"], p["contact_geom"] = o.contact_frame, o.contact_geom
        p["contact_flex"] = o.contact_flex
        p["o_opt_timestep"], p["o_geom_aabb"] = o.m_opt_timestep, o.m_geom_aabb
        p["o_geom_xpos"], p["o_geom_xmat"] = o.d_geom_xpos, o.d_geom_xmat
        p["a_parts"], p["n_parts"] = self._parts.ctypes.data, len(self._parts)
        p["a_object_geoms"] = self._object_geoms.ctypes.data
        p["n_object_geoms"] = len(self._object_geoms)
        p["approach_margin"] = cfg.approach_margin_m
        p["a_hyd"] = callback.hydraulic_params(m).ctypes.data
        p["nq"], p["nv"], p["na"], p["nu"] = m.nq, m.nv, m.na, m.nu
        p["nwarn"] = len(self._warn0)
        p["hyd_size"] = callback.HYD_STATE_SIZE
        p["fn_contact_force"] = native.c_address("mj_contactForce")
        n_arm = len(sc.arm_act)
        if n_arm > S.MAX_ARM:
            raise ModelError(f"{n_arm} arm joints: the script drives at most {S.MAX_ARM}")
        p["n_arm"] = n_arm
        p["arm_act"][:n_arm], p["arm_qadr"][:n_arm] = sc.arm_act, sc.arm_qadr
        p["a_rows"], p["rows_cap"] = self.rows.ctypes.data, self.rows.shape[0]
        p["a_tr"], p["tr_cap"] = self.transitions.ctypes.data, self.transitions.shape[0]
        p["a_role"], p["ngeom"] = self._role.ctypes.data, m.ngeom
        p["a_warn0"], p["a_wrench"] = self._warn0.ctypes.data, self._wrench.ctypes.data
        p["qadr"], p["vadr"] = sc.pad_qadr, sc.pad_vadr
        p["object_qadr"] = sc.object_qadr
        p["object_flex"] = sc.object_flex
        p["grip_travel"], p["contact_travel"] = grip.travel, contact.travel
        p["h"] = m.opt.timestep
        p["lift_height"], p["hold_time"] = cfg.lift_height_m, cfg.hold_time_s
        p["force_limit"], p["settle_timeout"] = cfg.force_limit_n, cfg.settle_timeout_s
        p["descent_end"], p["tracking_lag"] = descent_end_s, cfg.tracking_lag_s
        p["trigger_push"] = cfg.trigger_push
        p["protocol"] = PROTOCOLS.index(cfg.protocol)
        p["onset_pressure"] = cfg.onset_pressure_pa
        p["pad_on"], p["pad_off"] = cfg.pad_contact_on_n, cfg.pad_contact_off_n
        p["pad_speed_limit"] = cfg.pad_speed_limit_m_s
        p["ke_limit"] = cfg.kinetic_energy_limit_j
        p["penetration_limit"] = cfg.penetration_limit_m
        p["max_sim_time"] = max_sim_time_s
        p["policy"] = S.POLICY_ADAPTIVE if adaptive else S.POLICY_FIXED
        p["step_h"] = steps
        p["steady_rel"], p["steady_abs"] = cfg.steady_force_rel, cfg.steady_force_abs_n
        p["steady_time"] = cfg.steady_time_s
        mp = machine_params(cfg.thresholds)[0]
        for name in K.MACHINE_PARAMS.names or ():
            p[name] = mp[name]
        self._times = np.zeros(1)
        self._knots = np.zeros((1, n_arm))
        self.limits = cfg
        self.reset(obj_z0)
        callback.bind(m, d)

    def reset(self, obj_z0: float) -> None:
        """A primed gripper at the scene's current state: circuit filled, script reset.

        The data's warning counters now are the guard's reference, ``obj_z0`` the lift's.
        """
        d = self.scene.data
        K.circuit_fill(callback.hydraulic_params(self.scene.model)[0], self.hydraulics[0])
        self._warn0[:] = d.warning.number
        self.params[0]["obj_z0"] = obj_z0
        self.load_trajectory(JointTrajectory([0.0], [d.qpos[self.scene.arm_qadr].copy()]))
        S.trial_reset(self.params)

    def load_trajectory(self, traj: JointTrajectory) -> None:
        """Points the script's arm targets at ``traj`` (the arrays live here)."""
        self._times = np.array(traj.times, dtype=float)
        self._knots = np.ascontiguousarray(np.array(traj.knots, dtype=float).reshape(
            len(traj.times), -1))
        p = self.params[0]
        p["a_times"], p["n_times"] = self._times.ctypes.data, len(self._times)
        p["a_knots"] = self._knots.ctypes.data

    def error_message(self) -> str:
        """The DivergenceError message for the error the script recorded."""
        cfg = self.limits
        t = self.record[0]
        d = self.scene.data
        code = int(t["err_code"])
        v = float(t["err_val"][0])
        h = self.scene.model.opt.timestep
        at = f"at t={d.time:.6g} s (step {int(t['steps'])})"
        tail = f"{at}; reduce the timestep (now {h * 1e3:g} ms) or the contact stiffness"
        if int(self.params[0]["policy"]) == S.POLICY_ADAPTIVE:
            kind = STEP_KINDS[int(t["step_kind"])]
            tail += (f" (the adaptive policy's {kind} step: --step-policy fixed takes "
                     "--timestep-ms everywhere)")
        if code == S.ERR_HYDRAULICS:
            h_rec = self.hydraulics[0]
            return callback.error_message(int(h_rec["err_code"]), h_rec["err_val"],
                                          float(d.time), [c.name for c in self.chambers])
        if code == S.ERR_NOT_FINITE:
            return f"{('qpos', 'qvel', 'act')[int(v)]} is not finite {tail}"
        if code == S.ERR_WARNING:
            return f"MuJoCo warning {mujoco.mjtWarning(int(v)).name} {tail}"
        if code == S.ERR_PAD_SPEED:
            return (f"membrane pad speed {v:.3g} m/s exceeds {cfg.pad_speed_limit_m_s:g} m/s "
                    f"(energy no snap can supply) {tail}")
        if code == S.ERR_KINETIC:
            return (f"kinetic energy {v:.3g} J exceeds {cfg.kinetic_energy_limit_j:g} J "
                    f"(a contact or membrane is gaining energy) {tail}")
        if code == S.ERR_PENETRATION:
            return (f"a contact penetrates {v * 1e3:.3g} mm, more than "
                    f"{cfg.penetration_limit_m * 1e3:g} mm, {at}: the object is too soft "
                    "for the force on it (raise its stiffness) or the timestep too large")
        if code == S.ERR_CHATTER:
            return (f"the state machine took more than {MAX_TRANSITIONS} transitions "
                    "(chatter)")
        if code == K.ERR_SCHMITT:
            name = ("contact_push", "grip_travel", "grip_speed", "object_lift_m")[int(v)]
            return f"{name}={float(t['err_val'][1])!r} is not finite"
        if code == K.ERR_TIME:
            return f"time_s={d.time!r} is not finite"
        return f"trial script error {code} {at}"


def _compact(rows: np.ndarray, settled_s: float | None) -> np.ndarray:
    """The rows of a full chunk that the figures still need (`FIGURE_COLS`): the snap's
    track until it settled. (The hold's rows are summed at the flush, `_HoldSums`.)"""
    if settled_s is None:  # the snap has not settled: every row may still be its track
        return rows[:, FIGURE_COLS]
    return rows[rows[:, 0] <= settled_s][:, FIGURE_COLS]  # the hold starts after the settle


class _HoldSums:
    """Running sums of the hold's junction pressure and mean pad force, for their means
    (time averages: each row weighted by its step).

    Summed chunk by chunk at each flush and once over the last, partial chunk, in the same
    order whether or not the trial keeps its series, so both give the same bits; a long
    hold then costs no memory per step.
    """

    __slots__ = ("force", "n", "pressure")

    def __init__(self) -> None:
        self.pressure = 0.0
        self.force = 0.0
        self.n = 0.0

    def add(self, rows: np.ndarray) -> None:
        """Adds a flushed chunk's hold rows."""
        self.pressure, self.force, self.n = self._with(rows)

    def means(self, rows: np.ndarray) -> tuple[float | None, float | None]:
        """The hold's mean pressure [Pa] and pad force [N] with the last ``rows`` added."""
        pressure, force, n = self._with(rows)
        return (pressure / n, force / n) if n else (None, None)

    def _with(self, rows: np.ndarray) -> tuple[float, float, float]:
        # Column 14 is the hold row's weight: its step over the base step (1.0 for every
        # row under the fixed policy, so the means are then the plain ones, bit for bit).
        w = rows[:, 14]
        hold = w > 0.0
        if not hold.any():
            return self.pressure, self.force, self.n
        wh = w[hold]
        return (self.pressure + float(np.sum(rows[hold, 1] * wh)),
                self.force + float(np.sum(0.5 * (rows[hold, 8] + rows[hold, 9]) * wh)),
                self.n + float(np.sum(wh)))


#: Columns of a row the figures need (time, junction pressure, left and right pad force,
#: hold flag, left and right gripping membrane): what a trial without a series keeps.
FIGURE_COLS = [0, 1, 8, 9, 14, 15, 16]


class GraspTrial:
    """A trial as steppable phases: `step` advances one physics step.

    Args:
        config: The trial.
        scene: A compiled scene for ``config.gap_m`` to reuse, or None to take the
            process's cached one.
        ik: An IK solver to reuse, or None for the process's cached one.
        observer: Called as ``observer(state)`` with the trial's `TrialState` after every
            physics step (and once after construction), e.g. a recorder; it must not
            change the simulation's state.
    """

    def __init__(self, config: TrialConfig, scene: GraspScene | None = None,
                 ik: ArmIK | None = None,
                 observer: Callable[[TrialState], None] | None = None) -> None:
        self.config = cfg = config
        self.scene = scene if scene is not None else _WORKSPACE.scene(cfg)
        if self.scene.arm != cfg.arm:
            raise ConfigError(f"the scene carries the {self.scene.arm!r} arm, the config "
                              f"asks for arm={cfg.arm!r}")
        self.ik = ik if ik is not None else _WORKSPACE.arm_ik(cfg.arm)
        self.engine = "compiled"
        sc = self.scene
        m, d = sc.model, sc.data
        sc.set_integration(cfg.timestep_s, cfg.integrator)
        sc.set_arm_collisions(cfg.arm_collisions)
        rng = np.random.default_rng(cfg.seed)
        jitter = rng.uniform(-1.0, 1.0, 2) * cfg.placement_jitter_m
        sc.place(cfg.obj, (float(jitter[0]), float(jitter[1])))  # mj_resetData: userdata too
        self.obj_z0 = float(d.qpos[sc.object_qadr + 2])
        self.obj_top = self.obj_z0 + 0.5 * cfg.obj.height_m
        layout = sc.layout
        self.layout = layout
        # -- Plan (IK per waypoint, before any physics step) ------------------------------
        x, y = OBJECT_XY
        pre = np.array([x, y, self.obj_top + layout.fixture_depth_m + 0.010])
        travel = cfg.params.CONTACT_TRAVEL
        near = np.array([x, y, self.obj_top + travel + 0.005])
        if cfg.protocol == "depth":
            # The program: the primed pad's face (CONTACT_TRAVEL below the palm, where the
            # TCP is) to push_depth below the object's known top.
            deep = np.array([x, y, self.obj_top + travel - cfg.push_depth_m])
        else:
            deep = np.array([x, y, self.obj_top - cfg.depth_limit_m])
        ik = self.ik
        q_pre = ik.solve(pre, PANDA_HOME).q
        fast = ik.line(pre, near, q_pre, step_m=0.01)
        slow = ik.line(near, deep, fast[-1], step_m=0.005)
        t0 = 0.2  # [s] let the arm settle at the pre-grasp pose first
        fast_seg = float(np.linalg.norm(near - pre)) / len(fast) / cfg.fast_speed_m_s
        slow_seg = float(np.linalg.norm(deep - near)) / len(slow) / cfg.approach_speed_m_s
        times = [0.0, t0] + [t0 + fast_seg * (i + 1) for i in range(len(fast))]
        t_near = times[-1]
        times += [t_near + slow_seg * (i + 1) for i in range(len(slow))]
        self.descent = JointTrajectory(times, [q_pre, q_pre, *fast, *slow])
        # -- Initial state: arm at pre-grasp, gripper primed ------------------------------
        d.qpos[sc.arm_qadr] = q_pre
        d.ctrl[sc.arm_act] = q_pre
        mujoco.mj_forward(m, d)
        # -- Hydraulics (model numeric, userdata) and the script's record -----------------
        self.binding = GripperBinding(sc, cfg, self.obj_z0, descent_end_s=self.descent.end_time_s,
                                      max_sim_time_s=cfg.hold_time_s + 30.0)
        self.laws, self.chambers = self.binding.laws, self.binding.chambers
        self.warnings: list[str] = self.binding.warnings
        self.hydraulics, self.record = self.binding.hydraulics, self.binding.record
        self.params = self.binding.params
        self._rows, self._tr = self.binding.rows, self.binding.transitions
        self._chunks: list[np.ndarray] = []
        self._hold_sums = _HoldSums()
        self._load_trajectory(self.descent)
        self.observer = observer
        self.state = TrialState(self)
        self._first = self._initial_row()
        self._snap_end: float | None = None
        self._done = False
        S.arm_targets(self.params)  # the servo targets of the first step
        if observer is not None:
            observer(self.state)

    def _load_trajectory(self, traj: JointTrajectory) -> None:
        """Points the script at ``traj``."""
        self.trajectory = traj
        self.binding.load_trajectory(traj)

    def _initial_row(self) -> np.ndarray:
        """The series' first row: the state before any step."""
        d = self.scene.data
        h, t = self.hydraulics[0], self.record[0]
        return np.array([[d.time, h["junction"], *h["pressure"], *h["x"], *t["pad_force"],
                          d.qpos[self.scene.object_qadr + 2], t["state"], t["phase"], 0.0,
                          d.qpos[self.scene.pad_qadr[0]], d.qpos[self.scene.pad_qadr[1]]]])

    # -- What the trial's state says ----------------------------------------------------
    @property
    def phase(self) -> Phase:
        return Phase(int(self.record[0]["phase"]))

    @property
    def outcome(self) -> str | None:
        k = int(self.record[0]["outcome"])
        return None if k == S.OUT_NONE else OUTCOMES[k - 1]

    @property
    def steps(self) -> int:
        return int(self.record[0]["steps"])

    @property
    def max_volume_error_rel(self) -> float:
        """Largest liquid volume error over the steps so far [-]."""
        return float(self.hydraulics[0]["max_volume_error"])

    def volume_error_rel(self) -> float:
        """|liquid recomputed from the state - (initial + injected)| / initial [-].

        Independent of the bookkeeping of the liquid amounts: it agrees with them only if
        the pressure solve honours every chamber's volume constraint.
        """
        return float(K.volume_error(callback.hydraulic_params(self.scene.model)[0],
                                    self.hydraulics[0]))

    @property
    def snap_end_s(self) -> float | None:
        """When the snap completed (`snap_end_time`) [s]; None until it has settled."""
        return self._snap_end

    # -- Stepping -----------------------------------------------------------------------
    def _event(self, code: int) -> bool:
        """Handles an event of the script; returns True when the trial is done."""
        if code == S.EV_DONE:
            return True
        if code == S.EV_LIFT:
            self._plan_lift(float(self.record[0]["lift_start_t"]))
            self.record[0]["hold_arm"] = 0
            S.arm_targets(self.params)
            self._flush_if_full()
            return False
        if code == S.EV_STROKE:
            self._plan_stroke(float(self.scene.data.time))
            S.arm_targets(self.params)
            self._flush_if_full()
            return False
        if code == S.EV_FULL:
            # Without a series only what the figures need is kept: the gripping
            # membranes until the snap settled; the hold's pressure and pad forces are
            # summed (a long hold then costs no memory per step, not a whole row).
            self._hold_sums.add(self._rows)
            self._chunks.append(self._rows.copy() if self.config.record
                                else _compact(self._rows, _opt(self.record[0]["settled_t"])))
            self.record[0]["nrows"] = 0
            return False
        if code == S.EV_TIMEOUT:
            raise DivergenceError(f"the trial did not finish in "
                                  f"{float(self.params[0]['max_sim_time'])} s of simulated time")
        raise DivergenceError(self.binding.error_message())

    def _flush_if_full(self) -> None:
        # An event step returns before the script's buffer check: do it here.
        if int(self.record[0]["nrows"]) >= self._rows.shape[0]:
            self._event(S.EV_FULL)

    def _plan_stroke(self, t: float) -> None:
        """The pressure protocol's final stroke: `push_stroke_m` below where the arm is.

        From the arm's measured pose when the sensor read the onset (what the robot knows;
        the environment's scripted policy stops the same way), straight down at the
        approach speed.
        """
        cfg = self.config
        q_now = self.scene.data.qpos[self.scene.arm_qadr].copy()
        traj = self._vertical_move(t, q_now, -cfg.push_stroke_m, cfg.approach_speed_m_s, 0.005)
        self._load_trajectory(traj)
        self.params[0]["descent_end"] = traj.end_time_s

    def _vertical_move(self, t: float, q0: np.ndarray, dz_m: float, speed_m_s: float,
                       step_m: float) -> JointTrajectory:
        """A straight vertical TCP move of ``dz_m`` from joint pose ``q0`` at ``t`` (IK per
        waypoint, ``step_m`` apart), at ``speed_m_s``; a hold at ``q0`` if ``dz_m`` is 0."""
        if dz_m == 0:
            return JointTrajectory([t, t + 1e-3], [q0, q0])
        pos, _ = self.ik.tcp_pose(q0)
        way = self.ik.line(pos, pos + np.array([0.0, 0.0, dz_m]), q0, step_m=step_m)
        return JointTrajectory.along(t, q0, way, abs(dz_m) / len(way) / speed_m_s)

    def step(self) -> Phase:
        """Advances one physics step (installs the callback for the step)."""
        if self._done or self.phase is Phase.DONE:
            return Phase.DONE
        S.sync_step(self.params)  # the step of the data's state (it may have been restored)
        with callback.installed():
            self._step_once()
        return self.phase

    def _step_once(self) -> None:
        m, d = self.scene.model, self.scene.data
        try:
            mujoco.mj_step(m, d)
        except mujoco.FatalError as exc:
            raise _fatal(exc, float(d.time)) from None
        code = S.after_step(self.params)
        if code:
            self._done = self._event(code)
        if self.observer is not None:
            self.observer(self.state)

    def run(self, max_sim_time_s: float | None = None) -> TrialResult:
        """Runs to the end and returns the result.

        Args:
            max_sim_time_s: Simulated-time budget [s]; None: the hold plus 30 s (every
                phase but the hold is bounded by a few seconds).
        """
        if max_sim_time_s is not None:
            self.params[0]["max_sim_time"] = max_sim_time_s
        start = time.perf_counter()
        m, d = self.scene.model, self.scene.data
        observer = self.observer
        state = self.state
        step, after = mujoco.mj_step, S.after_step_at
        addr = self.params.ctypes.data
        S.sync_step(self.params)  # the step of the data's state (it may have been restored)
        with callback.installed():
            try:
                done = self._done or self.phase is Phase.DONE
                if observer is None:
                    while not done:
                        step(m, d)
                        code = after(addr)
                        if code:
                            done = self._event(code)
                while not done:
                    step(m, d)
                    code = after(addr)
                    if code:
                        done = self._event(code)
                    assert observer is not None
                    observer(state)
            except mujoco.FatalError as exc:
                raise _fatal(exc, float(d.time)) from None
        self._done = True
        return self._result(time.perf_counter() - start)

    def _plan_lift(self, t: float) -> None:
        """The lift's joint trajectory from where the arm is held at ``t``."""
        cfg = self.config
        q_now = self.record[0]["hold_q"][: len(self.scene.arm_act)].copy()
        self._load_trajectory(self._vertical_move(t, q_now, cfg.lift_height_m,
                                                  cfg.fast_speed_m_s, 0.01))

    def rows(self) -> np.ndarray:
        """Every row of the time series so far, the initial state first (see script.COLS).

        Without ``TrialConfig.record`` the full chunks keep only the rows and columns the
        figures need (`FIGURE_COLS`: the snap's track until it settled; the hold's rows are
        summed as chunks fill, `_HoldSums`), and this returns those columns.
        """
        n = int(self.record[0]["nrows"])
        if self.config.record:
            return np.concatenate([self._first, *self._chunks, self._rows[:n]])
        return np.concatenate([self._first[:, FIGURE_COLS], *self._chunks,
                               self._rows[:n, FIGURE_COLS]])

    def _result(self, wall: float) -> TrialResult:
        d = self.scene.data
        t = self.record[0]
        cfg = self.config
        outcome = self.outcome
        assert outcome is not None
        rows = self.rows()
        # The figures' columns, whether the trial kept its series or not.
        fig = rows[:, FIGURE_COLS] if cfg.record else rows
        n_tr = int(t["n_transitions"])
        transitions = tuple((float(tt), GripperState(int(b)).name.lower())
                            for tt, _, b in self._tr[:n_tr])
        trig = _opt(t["trigger_t"])
        settled = _opt(t["settled_t"])
        if settled is not None:  # snap_end_time takes the rows up to the settle itself
            self._snap_end = snap_end_time(fig[1:, [0, 5, 6]], trig, settled)
        snap = None if trig is None or self._snap_end is None else self._snap_end - trig
        lift = float(d.qpos[self.scene.object_qadr + 2] - self.obj_z0)
        hold_p, hold_f = self._hold_sums.means(self._rows[:int(t["nrows"])])
        series = None
        if cfg.record:
            x = rows[:, 5:8]
            if all(law.kernel_table()["linvol"] for law in self.laws):
                vol = x * np.array([law.volume(1.0) for law in self.laws])  # V = area x
            else:
                vol = np.column_stack([np.vectorize(law.volume)(x[:, j])
                                       for j, law in enumerate(self.laws)])
            series = TrialSeries(
                time_s=rows[:, 0], circuit_pressure_pa=rows[:, 1],
                chamber_pressure_pa=rows[:, 2:5], chamber_volume_m3=vol, membrane_x_m=x,
                pad_force_n=rows[:, 8:11], object_z_m=rows[:, 11],
                state=rows[:, 12].astype(np.int64), phase=rows[:, 13].astype(np.int64))
        hold_start = _opt(t["hold_start_t"])
        onset = _opt(t["onset_t"])
        response = response_time(fig[:, :2], onset, _opt(t["lift_start_t"]))
        return TrialResult(
            cfg, outcome, bool(t["triggered"]), max(lift, 0.0),
            trig if trig is not None else (transitions[0][0] if transitions else None),
            snap, float(t["peak_pressure"]), hold_p, hold_f,
            0.0 if hold_start is None else float(d.time) - hold_start,
            float(self.hydraulics[0]["max_volume_error"]),
            float(d.time), wall, self.steps, tuple(self.warnings), transitions, series,
            self.engine, _opt(t["stop_t"]), _opt(t["lift_start_t"]), hold_start, onset,
            response, self.binding.steps_s, tuple(int(n) for n in t["kind_steps"]))


def run_trial(config: TrialConfig, scene: GraspScene | None = None,
              observer: Callable[[TrialState], None] | None = None) -> TrialResult:
    """Runs one grasp trial; a pure function of ``config`` (the scene is only a cache).

    Raises:
        ConfigError, InvalidNameError: On bad settings.
        ModelError: If the scene cannot be built or a waypoint is out of reach.
        DivergenceError: If the simulation diverges, MuJoCo warns or errs.
    """
    return GraspTrial(config, scene, observer=observer).run()
