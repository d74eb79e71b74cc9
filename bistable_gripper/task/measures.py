"""What a trial measures from its per-step rows: the snap's end, the pressure signal's
response, and the hold's means.

The compiled script writes one row per physics step (`bistable_gripper.task.script.COLS`);
these read the figures off them: `snap_end_time` (a 90 % rise of both gripping membranes),
`response_time` (the pressure signal onto its plateau), and `HoldSums` (the hold's
time-averaged junction pressure and pad force, summed chunk by chunk so a long hold costs
no memory per step).
"""

from __future__ import annotations

import numpy as np

__all__ = ["FIGURE_COLS", "HoldSums", "compact", "response_time", "snap_end_time"]

#: Band around the plateau in which the pressure signal has reached it [-] and its floor [Pa]
#: (`TrialResult.response_time_s`; chosen: 10 % of the plateau, at least 200 Pa, the
#: paper's sensor's resolution scale on a 1-7 kPa signal).
RESPONSE_BAND, RESPONSE_FLOOR = 0.10, 200.0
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


def compact(rows: np.ndarray, settled_s: float | None, lift_start_s: float | None
            ) -> np.ndarray:
    """The rows of a full chunk that the figures still need (`FIGURE_COLS`): every row
    until both ends the figures read have passed, the snap's settle (its track,
    `snap_end_time`) and the lift's start (the pressure signal's plateau is the 50 ms
    before it, `response_time`). A settle timeout starts the lift before the membranes
    settle, so either may come first. The hold's rows are summed at the flush
    (`HoldSums`)."""
    if lift_start_s is None or settled_s is None:  # an end still ahead: keep every row
        return rows[:, FIGURE_COLS]
    return rows[rows[:, 0] <= max(settled_s, lift_start_s)][:, FIGURE_COLS]


class HoldSums:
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
