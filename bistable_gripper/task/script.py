"""The grasp trial's per-step script, compiled: sensing, guard, state machine, phases.

`after_step` runs once after every ``mujoco.mj_step`` of a trial (the hydraulics ran
inside the step, in the control callback). It reads the contacts MuJoCo computed in that
step, guards against divergence, feeds the bistable state machine
(`kernels.machine_update`), advances the trial's phases (descend, settle, lift, hold),
writes one row of the time series and sets the arm's servo targets for the next step.
Its state is a `TRIAL_STATE` record in ``mjData.userdata`` right after the hydraulic
state, so saving and restoring the data saves and restores the trial with the gripper.
Its parameters are a `TRIAL_PARAMS` record the trial owns (the addresses of its
trajectory and buffers among them), so one argument crosses from Python per step.

The phase logic is written here once; `GraspTrial` (task/trial.py) only plans the
motion (mink IK), steps MuJoCo and reads the results.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from bistable_gripper import codes
from bistable_gripper.codes import (
    ErrorCode,
    Event,
    GripperState,
    Outcome,
    Phase,
    Protocol,
    StepKind,
    StepPolicy,
)
from bistable_gripper.physics import kernels as K
from bistable_gripper.sim import native
from bistable_gripper.task.records import COLS, MAX_ARM, NCOLS, TRIAL_PARAMS, TRIAL_STATE

__all__ = ["COLS", "MAX_ARM", "NCOLS", "TRIAL_PARAMS", "TRIAL_STATE", "after_step",
           "arm_targets", "monitor"]

# The codes (`bistable_gripper.codes`): events of `after_step`, error codes, phases,
# outcomes, gripper states, protocols, step policies and kinds, used as members here; the
# records and the row's columns: `bistable_gripper.task.records`. What returns to Python
# is an event's or a step kind's ``.value`` (a plain integer: a returned IntEnum member
# would be boxed into the enum at every call, 8 us a step, measured).

_f64 = native.as_f64_ptr
_i32 = native.as_i32_ptr
_i64 = native.as_i64_ptr
_as_tstate = native.record_ptr(TRIAL_STATE)
_as_tparams = native.record_ptr(TRIAL_PARAMS)
_as_hstate = native.record_ptr(K.HYD_STATE)
_as_hparams = native.record_ptr(K.HYD_PARAMS)
_LAYOUT = K.layout_number(K.HYD_STATE, K.HYD_PARAMS, TRIAL_STATE, TRIAL_PARAMS,
                          depends=(K.__file__, codes.__file__, native.__file__))


@K.njit
def _compiled_layout() -> float:
    return _LAYOUT  # frozen at compile time: the cached code's layouts


K.purge_stale_cache(__file__, _compiled_layout, _LAYOUT)


@K.njit
def _states(p: Any) -> tuple[Any, Any]:
    """The hydraulic and trial state records, as 1-element arrays over userdata."""
    ud = _i64(p.d_addr + p.o_userdata)[0]
    return (K.numba.carray(_as_hstate(ud), 1),
            K.numba.carray(_as_tstate(ud + 8 * p.hyd_size), 1))


@K.njit
def trial_reset(P: Any) -> None:
    """Zeroes the trial's state: Phase.DESCEND, no outcome, the state machine PRIMED."""
    p = P[0]
    ha, ta = _states(p)
    hs, ts = ha[0], ta[0]
    K.machine_reset(ts)
    ts.phase = Phase.DESCEND
    ts.outcome = Outcome.NONE
    ts.triggered = 0
    ts.steps = 0
    ts.stop_t = math.nan
    ts.lift_start_t = math.nan
    ts.hold_start_t = math.nan
    for k in range(2):
        ts.pad_on_flag[k] = 0
        ts.touch_x[k] = math.nan
    ts.last_push = 0.0
    ts.last_closure = 0.0
    ts.penetration = 0.0
    for k in range(3):
        ts.pad_force[k] = 0.0
    ts.push_force = 0.0
    ts.fixture_touch = 0
    ts.peak_pressure = hs.junction
    ts.hold_arm = 0
    ts.nrows = 0
    ts.onset_t = math.nan
    ts.stroke = 0
    ts.window = 0
    ts.steady_t = math.nan
    for k in range(3):
        ts.prev_force[k] = 0.0
    for k in range(4):
        ts.kind_steps[k] = 0
    ts.step_kind = StepKind.WINDOW.value
    if p.policy == StepPolicy.ADAPTIVE:
        set_step(p, hs, ts, StepKind.APPROACH.value, _f64(p.d_addr + p.o_time)[0])


@K.njit
def set_step(p: Any, hs: Any, ts: Any, kind: int, t: float) -> None:
    """Switches the physics step to the policy's step of ``kind`` (`codes.StepKind`) after a step.

    The one place the step changes: MuJoCo's ``opt.timestep``, the hydraulics' ``h`` (its
    advance test and its implicit stiffness) and the script's ``h`` change together, so
    no caller can take half a switch. The hydraulics advance at the start of a step by
    the step just taken (implicit integrators) or already did at its end (RK4's last
    stage); an advance still due waits for the old step, not the new one.
    """
    ts.step_kind = kind
    _switch(p, hs, p.step_h[kind], t)


@K.njit
def _switch(p: Any, hs: Any, h: float, t: float) -> None:
    if h == p.h:
        return
    if hs.has_last and t - hs.last_time >= 0.5 * p.h:
        hs.advance_after = t - hs.last_time
    else:
        hs.advance_after = 0.0
    _apply_step(p, h)


@K.njit
def _apply_step(p: Any, h: float) -> None:
    hp = K.numba.carray(_as_hparams(p.a_hyd), 1)[0]
    hp.h = h
    p.h = h
    _f64(p.m_addr + p.o_opt_timestep)[0] = h


@K.njit
def sync_step(P: Any) -> None:
    """Sets the model's and both records' step to the step of the state's kind.

    The kind is trial state (in ``userdata``), the step lives in the model and the
    parameter records: after the data's state was restored (``mj_setState``) the
    script's step differs from its kind's, and this makes them agree. Otherwise it
    changes nothing (a step the caller set on the model itself stays, e.g. a test's).
    """
    p = P[0]
    h = p.step_h[_states(p)[1][0].step_kind]
    if h != p.h:
        _apply_step(p, h)


@K.njit
def _box(p: Any, g: int, lo: Any, hi: Any) -> None:
    """Geom ``g``'s bounding box in world axes [m] (its pose at the step's start)."""
    aabb = K.numba.carray(_f64(_i64(p.m_addr + p.o_geom_aabb)[0] + 8 * 6 * g), 6)
    pos = K.numba.carray(_f64(_i64(p.d_addr + p.o_geom_xpos)[0] + 8 * 3 * g), 3)
    mat = K.numba.carray(_f64(_i64(p.d_addr + p.o_geom_xmat)[0] + 8 * 9 * g), 9)
    for a in range(3):
        c = pos[a] + mat[3 * a] * aabb[0] + mat[3 * a + 1] * aabb[1] + mat[3 * a + 2] * aabb[2]
        e = (abs(mat[3 * a]) * aabb[3] + abs(mat[3 * a + 1]) * aabb[4]
             + abs(mat[3 * a + 2]) * aabb[5])
        lo[a] = c - e
        hi[a] = c + e


@K.njit
def _separation(p: Any) -> float:
    """A lower bound of the distance from the gripper to the object [m].

    Per pair of a gripper part and an object geom, the largest gap between their world
    bounding boxes along an axis (a gap along any axis bounds every distance between the
    two from below); the smallest over the pairs. While it exceeds the approach margin
    no part can touch. A flex object has no geoms: 0 (the window's step from the start).
    """
    if p.n_object_geoms == 0:
        return 0.0
    parts = K.numba.carray(_i64(p.a_parts), p.n_parts)
    objs = K.numba.carray(_i64(p.a_object_geoms), p.n_object_geoms)
    olo = np.empty((objs.shape[0], 3))
    ohi = np.empty((objs.shape[0], 3))
    for j in range(objs.shape[0]):
        _box(p, objs[j], olo[j], ohi[j])
    lo = np.empty(3)
    hi = np.empty(3)
    best = math.inf
    for g in parts:
        _box(p, g, lo, hi)
        for j in range(objs.shape[0]):
            sep = -math.inf
            for a in range(3):
                gap = max(olo[j, a] - hi[a], lo[a] - ohi[j, a])
                if gap > sep:
                    sep = gap
            if sep < best:
                best = sep
    return best


@K.njit
def _policy(p: Any, hs: Any, ts: Any, t: float) -> None:
    """The adaptive step policy after a step: which step the next one takes.

    The approach step until a gripper part may be within the approach margin of the
    object (`_separation`); then the base step through the contact, trigger and snap
    until the state machine reports gripping; then the lift-off step, and once the lift
    began the hold step when all three pad forces have changed by at most ``steady_rel``
    of their value plus ``steady_abs`` per step for ``steady_time``. Thresholds and steps:
    `bistable_gripper.sim.settings.PhysicsSettings` (their sources there).
    """
    ts.kind_steps[ts.step_kind] += 1
    if p.policy != StepPolicy.ADAPTIVE:
        return
    _track_steadiness(p, ts, t)
    if not ts.window and _separation(p) <= p.approach_margin:
        ts.window = 1
    if not ts.window:
        kind = StepKind.APPROACH.value
    elif ts.state < GripperState.GRIPPING or ts.phase == Phase.SETTLE:
        kind = StepKind.WINDOW.value
    elif ts.phase == Phase.DESCEND:
        # Gripping while the descent still pushes (the snap can end before the stroke
        # does): with both gripping pads in contact the lift-off's step, never the hold's,
        # and the steadiness clock starts at the lift (measured: a 19.5 mm sphere at 40 mm
        # slips at 0.25 and 0.5 ms, as in the reference, and falls out at the 1 ms hold
        # step of that time). A pad not in contact keeps the base step: whether it reaches
        # the object decides the outcome at the settle's end (a 79.5 mm sphere at 100 mm
        # touches at the contact threshold there: too small at 0.25 ms and in the
        # reference, lifted at 0.5 ms).
        both = ts.pad_on_flag[0] != 0 and ts.pad_on_flag[1] != 0
        kind = StepKind.LIFTOFF.value if both else StepKind.WINDOW.value
        ts.steady_t = t
    else:
        if ts.step_kind == StepKind.WINDOW.value:
            ts.steady_t = t  # the lift-off starts at its own step, steady or not before
        kind = _gripping_kind(p, ts, t)
    set_step(p, hs, ts, kind, t)


@K.njit
def _track_steadiness(p: Any, ts: Any, t: float) -> None:
    """After a step: since when all three pad forces have been steady (`steady_t`)."""
    steady = True
    for k in range(3):
        f, f0 = ts.pad_force[k], ts.prev_force[k]
        if abs(f - f0) > p.steady_rel * abs(f0) + p.steady_abs:
            steady = False
        ts.prev_force[k] = f
    if not steady or ts.steady_t != ts.steady_t:
        ts.steady_t = t


@K.njit
def _gripping_kind(p: Any, ts: Any, t: float) -> int:
    """The gripping pads' kind of step: the hold's once steady for ``steady_time``."""
    return StepKind.HOLD.value if t - ts.steady_t >= p.steady_time else StepKind.LIFTOFF.value


@K.njit
def _trajectory(p: Any, t: float, out: Any) -> None:
    """Piecewise-linear joint target at ``t`` (task.motion.JointTrajectory's arithmetic)."""
    n = p.n_times
    times = K.numba.carray(_f64(p.a_times), n)
    knots = K.numba.carray(_f64(p.a_knots), (n, p.n_arm))
    if t <= times[0]:
        out[:] = knots[0]
        return
    if t >= times[n - 1]:
        out[:] = knots[n - 1]
        return
    i = np.searchsorted(times, t, side="right") - 1
    u = (t - times[i]) / (times[i + 1] - times[i])
    for j in range(out.shape[0]):
        out[j] = knots[i, j] + u * (knots[i + 1, j] - knots[i, j])


@K.njit
def arm_targets(P: Any) -> None:
    """Writes the arm's servo targets for the coming step into ``ctrl``."""
    p = P[0]
    ts = _states(p)[1][0]
    ctrl = K.numba.carray(_f64(_i64(p.d_addr + p.o_ctrl)[0]), p.nu)
    if ts.hold_arm:
        for j in range(p.n_arm):
            ctrl[p.arm_act[j]] = ts.hold_q[j]
        return
    target = np.empty(p.n_arm)
    _trajectory(p, _f64(p.d_addr + p.o_time)[0], target)
    for j in range(p.n_arm):
        ctrl[p.arm_act[j]] = target[j]


@K.njit
def _contacts(p: Any, ts: Any) -> None:
    """Pad forces on the object and the gripper's push on it along the approach.

    Geom roles: -3 the object, -1 a rigid gripper part (fixture, palm), 0-2 a pad of
    chamber k, anything else -2. A flex object's contacts name the flex (geom -1, flex
    ``object_flex``) on its side.
    """
    role = K.numba.carray(_i64(p.a_role), p.ngeom)
    w = K.numba.carray(_f64(p.a_wrench), 6)
    ts.pad_force[0] = 0.0
    ts.pad_force[1] = 0.0
    ts.pad_force[2] = 0.0
    push = 0.0
    touch = 0
    deepest = 0.0
    ncon = _i32(p.d_addr + p.o_ncon)[0]
    head = _i64(p.d_addr + p.o_contact)[0]
    for i in range(ncon):
        c = head + i * p.contact_size
        dist = _f64(c + p.contact_dist)[0]
        if dist < deepest:
            deepest = dist
        geom = _i32(c + p.contact_geom)
        flex = _i32(c + p.contact_flex)
        g1 = geom[0]
        g2 = geom[1]
        fx = p.object_flex
        if (g1 >= 0 and role[g1] == -3) or (fx >= 0 and flex[0] == fx):
            other, sgn = g2, -1.0
        elif (g2 >= 0 and role[g2] == -3) or (fx >= 0 and flex[1] == fx):
            other, sgn = g1, 1.0
        else:
            continue
        if other < 0:
            continue
        k = role[other]
        if k == -1:
            touch = 1
        elif k < 0:
            continue
        native.call_contact_force(p.fn_contact_force, p.m_addr, p.d_addr, i,  # type: ignore[call-arg]
                                  p.a_wrench)
        if k >= 0:
            ts.pad_force[k] += w[0]
        # Force on the object in world; its -z part is the gripper's push.
        fr = _f64(c + p.contact_frame)
        fz = sgn * (fr[2] * w[0] + fr[5] * w[1] + fr[8] * w[2])
        push -= fz
    ts.push_force = push
    ts.fixture_touch = touch
    ts.penetration = -deepest


@K.njit
def _fail(ts: Any, code: int, v0: float) -> int:
    ts.err_code = code
    ts.err_val[0] = v0
    return Event.ERROR.value


@K.njit
def _guard(p: Any, ts: Any, qpos: Any, qvel: Any) -> int:
    """Per-step divergence guard (0: fine, else Event.ERROR.value with the error recorded).

    MuJoCo's warning counters (autoreset is off, so a bad state is not hidden),
    finiteness of qpos, qvel and act, the membrane pads' speed, the kinetic energy
    (MuJoCo's energy computation, on in trial scenes) and the deepest contact
    penetration.
    """
    for j in range(qpos.shape[0]):
        if not math.isfinite(qpos[j]):
            return _fail(ts, ErrorCode.NOT_FINITE, 0.0)
    for j in range(qvel.shape[0]):
        if not math.isfinite(qvel[j]):
            return _fail(ts, ErrorCode.NOT_FINITE, 1.0)
    if p.na > 0:
        act = K.numba.carray(_f64(_i64(p.d_addr + p.o_act)[0]), p.na)
        for j in range(p.na):
            if not math.isfinite(act[j]):
                return _fail(ts, ErrorCode.NOT_FINITE, 2.0)
    warn0 = K.numba.carray(_i64(p.a_warn0), p.nwarn)
    for k in range(p.nwarn):
        if _i32(p.d_addr + p.o_warning + k * p.warning_size + p.warning_number)[0] != warn0[k]:
            return _fail(ts, ErrorCode.WARNING, float(k))
    speed = max(abs(qvel[p.vadr[0]]), abs(qvel[p.vadr[1]]), abs(qvel[p.vadr[2]]))
    if speed > p.pad_speed_limit:
        return _fail(ts, ErrorCode.PAD_SPEED, speed)
    ke = _f64(p.d_addr + p.o_energy)[1]
    if not ke <= p.ke_limit:
        return _fail(ts, ErrorCode.KINETIC, ke)
    if ts.penetration > p.penetration_limit:
        return _fail(ts, ErrorCode.PENETRATION, ts.penetration)
    return 0


@K.njit
def _stop(ts: Any, p: Any, t: float, phase: int, qpos: Any) -> None:
    """Hold the arm where it is now: its measured joint positions.

    Not the trajectory's current point: the servos lag it by kv/kp = 0.1 s (2.2 mm at the
    approach speed), so the arm would creep on into the object during the settle and the
    contact chamber's final push, hence the hold pressure, would depend on when the snap
    is detected (measured: 0.3 kPa per 50 ms of settle).
    """
    for j in range(p.n_arm):
        ts.hold_q[j] = qpos[p.arm_qadr[j]]
    ts.hold_arm = 1
    ts.stop_t = t
    ts.phase = phase


@K.njit
def _sense(p: Any, hs: Any, ts: Any, qpos: Any, qvel: Any, t: float) -> int:
    """What every caller of a stepped gripper runs after a step: sensing, guard, state.

    Counts the step, reads the pads' contacts, guards, tracks the circuit's peak
    pressure, the pads' on-object hysteresis and the gripping membranes' closure, and
    feeds the state machine. Returns 0, or Event.ERROR.value with the error in ``ts``.
    """
    ts.steps += 1
    if hs.err_code:
        ts.err_code = ErrorCode.HYDRAULICS
        return Event.ERROR.value
    _contacts(p, ts)
    if _guard(p, ts, qpos, qvel):
        return Event.ERROR.value
    pj = hs.junction
    if pj > ts.peak_pressure:
        ts.peak_pressure = pj
    if ts.onset_t != ts.onset_t and pj >= p.onset_pressure:
        ts.onset_t = t
    for k in range(2):
        f = ts.pad_force[k]
        if ts.pad_on_flag[k]:
            ts.pad_on_flag[k] = 1 if f > p.pad_off else 0
        else:
            ts.pad_on_flag[k] = 1 if f >= p.pad_on else 0
    on0 = ts.pad_on_flag[0] != 0
    on1 = ts.pad_on_flag[1] != 0
    # Closure of each gripping membrane: its travel over the travel it can make, the full
    # snap or, once it has met the object, where it met it (latched, so a pad bouncing on
    # the object's surface does not jump between the two measures). Where a pad met the
    # object right at the face (a too-large object), its reach is taken as a quarter of
    # the travel, so sub-millimetre jitter cannot swing the fraction across the band.
    grip_t = p.grip_travel
    closure = 1.0
    for k in range(2):
        x = qpos[p.qadr[k]]
        if (on0 if k == 0 else on1) and ts.touch_x[k] != ts.touch_x[k]:
            ts.touch_x[k] = x if not 1e-4 > x else 1e-4
        if ts.touch_x[k] != ts.touch_x[k]:
            reach = grip_t
        else:
            q4 = 0.25 * grip_t
            lo = ts.touch_x[k] if not q4 > ts.touch_x[k] else q4
            reach = grip_t if not lo < grip_t else lo
        v = x / reach
        if v < closure:
            closure = v
    # Settled means the whole liquid column is at rest: while the descent still pushes
    # the contact membrane, the gripping pads creep on the object at ~1-8 mm/s, right at
    # the settle threshold, so with their speed alone the settle was found during the
    # descent or after it depending on round-off (snap 0.43 vs 0.51 s).
    speed = max(abs(qvel[p.vadr[0]]), abs(qvel[p.vadr[1]]), abs(qvel[p.vadr[2]]))
    push = (p.contact_travel - qpos[p.qadr[2]]) / p.contact_travel
    lift = qpos[p.object_qadr + 2] - p.obj_z0
    ts.last_push = push
    ts.last_closure = closure
    tr = K.numba.carray(_f64(p.a_tr), (p.tr_cap, 3))
    K.machine_update(p, ts, tr, t, push, closure, speed, lift, True,
                     1 if on0 and on1 else 0)
    if ts.err_code:
        return Event.ERROR.value
    if ts.n_transitions > p.tr_cap:
        ts.err_code = ErrorCode.CHATTER
        return Event.ERROR.value
    return 0


@K.njit
def monitor(P: Any) -> int:
    """The gripper's sensing, guard and state machine after one ``mj_step`` (no script).

    For callers that drive the arm themselves (the dm_env environment): 0, or Event.ERROR.value.
    """
    p = P[0]
    ha, ta = _states(p)
    d = p.d_addr
    qpos = K.numba.carray(_f64(_i64(d + p.o_qpos)[0]), p.nq)
    qvel = K.numba.carray(_f64(_i64(d + p.o_qvel)[0]), p.nv)
    t = _f64(d + p.o_time)[0]
    if _sense(p, ha[0], ta[0], qpos, qvel, t):
        return Event.ERROR.value
    _track_steadiness(p, ta[0], t)
    return 0


@K.njit
def after_step(P: Any) -> int:
    """The trial script's step after one ``mj_step``; returns an event (`codes.Event`'s
    value)."""
    p = P[0]
    ha, ta = _states(p)
    hs, ts = ha[0], ta[0]
    d = p.d_addr
    qpos = K.numba.carray(_f64(_i64(d + p.o_qpos)[0]), p.nq)
    qvel = K.numba.carray(_f64(_i64(d + p.o_qvel)[0]), p.nv)
    t = _f64(d + p.o_time)[0]
    if _sense(p, hs, ts, qpos, qvel, t):
        return Event.ERROR.value
    state = ts.state
    on0 = ts.pad_on_flag[0] != 0
    on1 = ts.pad_on_flag[1] != 0
    both = on0 and on1
    push = ts.last_push
    lift = qpos[p.object_qadr + 2] - p.obj_z0
    hold_sample = 0.0
    event = Event.NONE.value
    ph = ts.phase
    if ph == Phase.DESCEND:
        # The membrane protocol stops on the contact membrane's position (the simulation's
        # internals); the others only on what the robot knows: its own program (the depth
        # planned from the object's height) and the circuit's pressure sensor.
        sensed = ts.onset_t == ts.onset_t
        if p.protocol == Protocol.MEMBRANE and push >= p.trigger_push:
            ts.triggered = 1
            _stop(ts, p, t, Phase.SETTLE, qpos)
        elif ts.push_force >= p.force_limit:
            if ts.fixture_touch or p.protocol == Protocol.MEMBRANE or not sensed:
                _stop(ts, p, t, Phase.DONE, qpos)
                ts.outcome = Outcome.TOO_LARGE if ts.fixture_touch else Outcome.NOT_TRIGGERED
            else:
                # The arm's force limit ends the program's push early (the contact chamber
                # is home); whether the snap was triggered is decided at the settle's end.
                _stop(ts, p, t, Phase.SETTLE, qpos)
        elif p.protocol == Protocol.PRESSURE and sensed and not ts.stroke:
            ts.stroke = 1
            event = Event.STROKE.value  # Python plans the stroke from here; descent_end follows it
        elif t >= p.descent_end + p.tracking_lag:
            if p.protocol == Protocol.MEMBRANE or (p.protocol == Protocol.PRESSURE
                                                and not ts.stroke):
                _stop(ts, p, t, Phase.DONE, qpos)
                ts.outcome = Outcome.NOT_TRIGGERED
            else:
                # The program's end (triggered or not: decided at the settle's end).
                _stop(ts, p, t, Phase.SETTLE, qpos)
    elif ph == Phase.SETTLE:
        if state >= GripperState.GRIPPING or t - ts.stop_t >= p.settle_timeout:
            if p.protocol != Protocol.MEMBRANE:
                # Whether the snap was triggered is the gripper's state (the outcome's
                # label), not what the program stopped on.
                ts.triggered = 0 if math.isnan(ts.snap_start_t) else 1  # a snap started
            if not both:
                # A pad that cannot reach the object after the snap: nothing to lift; no
                # snap at all: it was never triggered.
                ts.phase = Phase.DONE
                ts.outcome = Outcome.TOO_SMALL if ts.triggered else Outcome.NOT_TRIGGERED
            else:
                ts.lift_start_t = t
                ts.phase = Phase.LIFT
                event = Event.LIFT.value  # Python plans the lift before the next step
    elif ph == Phase.LIFT:
        times = K.numba.carray(_f64(p.a_times), p.n_times)
        if t >= times[p.n_times - 1]:
            ts.phase = Phase.HOLD
            ts.hold_start_t = t
    elif ph == Phase.HOLD:
        hold_sample = 1.0
        # The hold lasts at least hold_time (up to the times' round-off): under the
        # adaptive policy its steps need not divide it.
        if t - ts.hold_start_t >= p.hold_time - 1e-6 * p.step_h[StepKind.WINDOW.value]:
            ts.phase = Phase.DONE
            ok = lift >= 0.9 * p.lift_height and on0 and on1
            ts.outcome = Outcome.GRASPED if ok else Outcome.SLIPPED
    if (ts.phase == Phase.LIFT or ts.phase == Phase.HOLD) and state == GripperState.SLIPPED:
        ts.phase = Phase.DONE
        ts.outcome = Outcome.SLIPPED
    rows = K.numba.carray(_f64(p.a_rows), (p.rows_cap, NCOLS))
    r = ts.nrows
    rows[r, 0] = t
    rows[r, 1] = hs.junction
    for i in range(3):
        rows[r, 2 + i] = hs.pressure[i]
        rows[r, 5 + i] = hs.x[i]
        rows[r, 8 + i] = ts.pad_force[i]
    rows[r, 11] = qpos[p.object_qadr + 2]
    rows[r, 12] = ts.state
    rows[r, 13] = ts.phase
    # The hold's rows are weighted by their step (1 for the base step) so that the hold's
    # means are time averages under any step policy.
    rows[r, 14] = hold_sample * (p.h / p.step_h[StepKind.WINDOW.value])
    rows[r, 15] = qpos[p.qadr[0]]  # gripping membranes after the step (snap_end_time)
    rows[r, 16] = qpos[p.qadr[1]]
    ts.nrows = r + 1
    if ts.phase == Phase.DONE:
        ts.kind_steps[ts.step_kind] += 1
        return Event.DONE.value
    _policy(p, hs, ts, t)
    if t > p.max_sim_time:
        return Event.TIMEOUT.value
    if event != Event.NONE.value:
        return event
    arm_targets(P)
    if ts.nrows >= p.rows_cap:
        return Event.FULL.value
    return Event.NONE.value


@K.njit
def after_step_at(addr: int) -> int:
    """`after_step` for the parameter record at ``addr`` (an int crosses from Python in
    half the time a record array does: the trial's per-step call)."""
    return after_step(K.numba.carray(_as_tparams(addr), 1))


@K.njit
def switch_step_at(addr: int, h: float) -> None:
    """Switches to step ``h`` [s] between two steps, for a caller that chooses its own
    steps (the environment's control step); the same one place as the policy's."""
    P = K.numba.carray(_as_tparams(addr), 1)
    p = P[0]
    _switch(p, _states(p)[0][0], h, _f64(p.d_addr + p.o_time)[0])


@K.njit
def kind_at(addr: int, guard: float) -> int:
    """The adaptive policy's kind of step for the next control step of a caller that
    drives the arm itself (the environment; `codes.StepKind`), from the state after the last step.

    The approach's while the gripper is PRIMED and no part of it can be within ``guard``
    [m] of the object (the arm may move anywhere in a control step: the caller's guard
    covers its reach); the gripping pads' (`_gripping_kind`) while the state machine
    reports the object held off the table (its lift, as the trial's lift phase); else the
    base step.
    """
    p = K.numba.carray(_as_tparams(addr), 1)[0]
    ts = _states(p)[1][0]
    t = _f64(p.d_addr + p.o_time)[0]
    if ts.state == GripperState.PRIMED:
        return StepKind.APPROACH.value if _separation(p) > guard else StepKind.WINDOW.value
    if ts.state == GripperState.HOLD:  # gripped and lifted
        return _gripping_kind(p, ts, t)
    return StepKind.WINDOW.value


@K.njit
def monitor_at(addr: int) -> int:
    """`monitor` for the parameter record at ``addr`` (the environment's per-step call)."""
    return monitor(K.numba.carray(_as_tparams(addr), 1))
