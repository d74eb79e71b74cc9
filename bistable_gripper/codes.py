"""Every integer code that crosses the compiled boundary, declared once.

The compiled per-step code (`bistable_gripper.physics.kernels`, `bistable_gripper.task.script`)
uses these members directly (numba compiles an `IntEnum` member as its integer: a
comparison, an assignment to an integer field or an index), and Python reads the same
members back from the state records. The names the command line and the JSON use
(`choices.PROTOCOLS`, `choices.STEP_POLICIES`, `task.trial.OUTCOMES`, ...) are these
members' names in lower case, and one table (`ERROR_MESSAGES`) turns an error code into
its message. This module imports nothing but `enum`.
"""

from __future__ import annotations

import enum

__all__ = [
    "ERROR_MESSAGES",
    "ErrorCode",
    "Event",
    "GripperState",
    "Outcome",
    "Phase",
    "Protocol",
    "StepKind",
    "StepPolicy",
    "error_message",
    "names",
]


class Phase(enum.IntEnum):
    """Phase of a trial's script (the state machine tracks the gripper separately)."""

    DESCEND = 0
    SETTLE = 1
    LIFT = 2
    HOLD = 3
    DONE = 4


class GripperState(enum.IntEnum):
    """Discrete state of the gripper, derived from physical quantities."""

    PRIMED = 0
    """Contact chamber snapped (primed), gripping chambers open."""
    PRESSED = 1
    """An object is pushing the contact membrane back."""
    SNAPPING = 2
    """Gripping membranes are past their snap-through onset and moving."""
    GRIPPING = 3
    """Gripping membranes have settled in their snapped (closed) state."""
    HOLD = 4
    """The object is held off its support."""
    SLIPPED = 5
    """The object was lost after gripping (terminal)."""


class Outcome(enum.IntEnum):
    """How a trial ended (``NONE`` while it runs); the others' lower-case names are the
    contract's outcomes (`task.trial.OUTCOMES`)."""

    NONE = 0
    GRASPED = 1
    TOO_SMALL = 2
    TOO_LARGE = 3
    SLIPPED = 4
    NOT_TRIGGERED = 5


class Protocol(enum.IntEnum):
    """How a trial's descent ends (`choices.PROTOCOLS`: the names in lower case): ``depth``
    (the robot's program: to a depth planned from the object's known height), ``pressure``
    (until the circuit's pressure sensor reads the onset, then a planned stroke) or
    ``membrane`` (when the contact membrane's position, read from the simulation, passes
    ``trial.TRIGGER_PUSH``: an oracle no robot has, kept to compare with earlier results)."""

    DEPTH = 0
    PRESSURE = 1
    MEMBRANE = 2


class StepPolicy(enum.IntEnum):
    """Step policies (`choices.STEP_POLICIES`): ``adaptive`` (the step follows the trial's
    phase, decided in the compiled script, ``task.script.set_step``) or ``fixed`` (every
    step is ``timestep_s``)."""

    ADAPTIVE = 0
    FIXED = 1


class StepKind(enum.IntEnum):
    """The adaptive policy's kinds of step (`task.trial.STEP_KINDS`: the names in lower
    case): far from the object, the contact window, the gripping pads' lift-off, the
    steady hold."""

    APPROACH = 0
    WINDOW = 1
    LIFTOFF = 2
    HOLD = 3


class Event(enum.IntEnum):
    """What the compiled script asks Python to do after a step."""

    NONE = 0  # go on
    DONE = 1  # the trial's phase is DONE
    LIFT = 2  # plan the lift (Python), then go on
    FULL = 3  # the row buffer is full: keep the rows, go on
    TIMEOUT = 4  # simulated time past the budget
    ERROR = 5  # divergence: the record's `err_code` and `err_val` say what
    STROKE = 6  # the sensor saw the onset: plan the descent's final stroke (Python), go on


class ErrorCode(enum.IntEnum):
    """Why the compiled code stopped a run (``err_code`` of the hydraulic, machine and
    script records; ``err_val`` holds the values its message names)."""

    NONE = 0
    FORCE = 1  # a chamber force is not finite: err_val = (chamber, force, x)
    NO_ROOT = 2  # the circuit pressure has no solution
    PRESSURE_NAN = 3  # the circuit pressure became NaN
    NOT_FINITE = 4  # err_val = (0 qpos, 1 qvel, 2 act)
    WARNING = 5  # err_val = (warning index,)
    PAD_SPEED = 6  # err_val = (speed,)
    KINETIC = 7  # err_val = (kinetic energy,)
    PENETRATION = 8  # err_val = (penetration,)
    SCHMITT = 9  # a state-machine input is not finite: err_val = (input, value)
    TIME = 10  # the state machine's time is not finite
    TIME_BACK = 11  # the state machine's time decreased: err_val = (time, previous)
    CHATTER = 12  # more transitions than the buffer holds
    HYDRAULICS = 13  # the control callback flagged an error (its own code says which)


#: The message of each error code; `error_message` fills in the fields.
ERROR_MESSAGES: dict[ErrorCode, str] = {
    ErrorCode.FORCE: "chamber {chamber!r} force is {force} at t={t:.6g} s (x={x:.6g} m); "
                     "reduce the timestep",
    ErrorCode.NO_ROOT: "circuit pressure has no solution (state not finite); reduce the "
                       "timestep",
    ErrorCode.PRESSURE_NAN: "circuit pressure became NaN; reduce the timestep",
    ErrorCode.NOT_FINITE: "{what} is not finite {tail}",
    ErrorCode.WARNING: "MuJoCo warning {warning} {tail}",
    ErrorCode.PAD_SPEED: "membrane pad speed {value:.3g} m/s exceeds {limit:g} m/s (energy no "
                         "snap can supply) {tail}",
    ErrorCode.KINETIC: "kinetic energy {value:.3g} J exceeds {limit:g} J (a contact or "
                       "membrane is gaining energy) {tail}",
    ErrorCode.PENETRATION: "a contact penetrates {value_mm:.3g} mm, more than {limit_mm:g} "
                           "mm, {at}: the object is too soft for the force on it (raise its "
                           "stiffness) or the timestep too large",
    ErrorCode.SCHMITT: "{name}={value!r} is not finite",
    ErrorCode.TIME: "time_s={time!r} is not finite",
    ErrorCode.TIME_BACK: "time_s={time!r} decreased (previous step at {previous!r} s)",
    ErrorCode.CHATTER: "the state machine took more than {limit} transitions (chatter)",
    ErrorCode.HYDRAULICS: "{hydraulics}",
}


def error_message(code: int, **fields: object) -> str:
    """The message of an error code with its fields (an unknown code says so)."""
    try:
        template = ERROR_MESSAGES[ErrorCode(code)]
    except (ValueError, KeyError):
        return f"compiled code error {code}" + (f" {fields['at']}" if "at" in fields else "")
    return template.format(**fields)


def names(codes: type[enum.IntEnum], skip: tuple[enum.IntEnum, ...] = ()) -> tuple[str, ...]:
    """The members' names in lower case, in value order (the contract's spelling)."""
    return tuple(m.name.lower() for m in sorted(codes) if m not in skip)
