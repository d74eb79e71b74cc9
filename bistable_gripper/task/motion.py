"""Arm motion: mink inverse kinematics solved to convergence once per waypoint.

The planner works on an arm-only model (Menagerie's ``panda_nohand`` without meshes and a
``tcp`` site at the gripper's palm), so IK never sees the gripper's slide joints or the
object's free joint. A straight Cartesian segment becomes joint waypoints every few
millimetres; the Panda's position servos track the linear joint interpolation between
them (`JointTrajectory`). Nothing here runs per physics step.
"""

from __future__ import annotations

import bisect
import itertools
from collections.abc import Sequence
from typing import NamedTuple, TypeAlias

import mink
import mujoco
import numpy as np

from bistable_gripper.exceptions import ConfigError, ModelError

__all__ = ["GRASP_ROTATION", "ArmIK", "JointTrajectory"]

Vector: TypeAlias = Sequence[float] | np.ndarray

#: TCP orientation for a top-down grasp: gripper z (approach) along world -z, gripper x
#: (the fixtures' axis) along world -y. Columns are the gripper axes in world.
GRASP_ROTATION = np.array([[0.0, -1.0, 0.0],
                           [-1.0, 0.0, 0.0],
                           [0.0, 0.0, -1.0]])
#: TCP offset from the arm's attachment site along its z [m]: the palm face of
#: models/bistable_gripper.xml (site "tcp").
TCP_OFFSET = 0.010


class IKSolution(NamedTuple):
    """A converged waypoint."""

    q: np.ndarray  # Arm joint angles [rad].
    position_error_m: float
    orientation_error_rad: float
    iterations: int


class ArmIK:
    """Converged IK for the Panda's TCP with mink (FrameTask + PostureTask + limits).

    Args:
        arm_spec: An arm-only spec (`bistable_gripper.sim.scene.panda_spec`).
        posture: Joint angles the posture task regularises towards [rad].
        position_tol_m: Convergence tolerance on position [m].
        orientation_tol_rad: Convergence tolerance on orientation [rad].
        max_iterations: Iteration budget per waypoint.
    """

    def __init__(self, arm_spec: mujoco.MjSpec, posture: Vector,
                 position_tol_m: float = 1e-5, orientation_tol_rad: float = 1e-4,
                 max_iterations: int = 300) -> None:
        body = arm_spec.body("attachment")
        body.add_site(name="tcp", pos=[0.0, 0.0, TCP_OFFSET])
        self.model = arm_spec.compile()
        if self.model.nq != 7:
            raise ModelError(f"the IK model has {self.model.nq} joints, expected the Panda's 7")
        self.configuration = mink.Configuration(self.model)
        self.frame = mink.FrameTask("tcp", "site", position_cost=1.0, orientation_cost=1.0)
        # A weak posture keeps the redundant elbow near home without biting into the
        # frame task: its pull is 1e-4 of the frame's, below the tolerances.
        self.posture = mink.PostureTask(self.model, cost=1e-4)
        self.posture.set_target(np.asarray(posture, dtype=float))
        self.limits = [mink.ConfigurationLimit(self.model)]
        self.position_tol = position_tol_m
        self.orientation_tol = orientation_tol_rad
        self.max_iterations = max_iterations

    def tcp_pose(self, q: Vector) -> tuple[np.ndarray, np.ndarray]:
        """TCP position [m] and rotation matrix at joint angles ``q``."""
        self.configuration.update(np.asarray(q, dtype=float))
        T = self.configuration.get_transform_frame_to_world("tcp", "site")
        return T.translation(), T.rotation().as_matrix()

    def solve(self, position: Vector, q_init: Vector,
              rotation: np.ndarray = GRASP_ROTATION) -> IKSolution:
        """Joint angles putting the TCP at ``position`` with ``rotation``.

        Raises:
            ModelError: If the waypoint is not reached within the tolerances (out of
                reach or against a joint limit).
        """
        cfg = self.configuration
        cfg.update(np.asarray(q_init, dtype=float))
        target = mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(rotation), np.asarray(position, dtype=float))
        self.frame.set_target(target)
        dt = 0.1
        err = np.full(6, np.inf)
        for it in range(1, self.max_iterations + 1):
            vel = mink.solve_ik(cfg, [self.frame, self.posture], dt, "daqp", damping=1e-6,
                                limits=self.limits)
            cfg.integrate_inplace(vel, dt)
            err = self.frame.compute_error(cfg)
            if (np.linalg.norm(err[:3]) < self.position_tol
                    and np.linalg.norm(err[3:]) < self.orientation_tol):
                return IKSolution(cfg.q.copy(), float(np.linalg.norm(err[:3])),
                                  float(np.linalg.norm(err[3:])), it)
        raise ModelError(
            f"IK did not converge to the waypoint {np.round(position, 4).tolist()} m "
            f"(position error {np.linalg.norm(err[:3]) * 1e3:.3g} mm after "
            f"{self.max_iterations} iterations); the target is out of the Panda's reach")

    def line(self, start: Vector, end: Vector, q_init: Vector,
             step_m: float = 0.01) -> list[np.ndarray]:
        """Joint waypoints along the straight TCP segment start → end (end included).

        Each waypoint is solved to the tolerances from the linear extrapolation of the two
        before it (clipped to the joint ranges), the first from ``q_init``: evenly spaced
        points on a straight segment lie on a smooth joint path, so one iteration usually
        converges where a start from the last waypoint takes two (measured: a default
        trial's 27 waypoints take 35 mink solves instead of 57).
        """
        a = np.asarray(start, dtype=float)
        b = np.asarray(end, dtype=float)
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step_m)))
        q = np.asarray(q_init, dtype=float)
        prev = None
        limited = self.model.jnt_limited.astype(bool)  # (7 hinges: joint i is qpos i)
        lo = np.where(limited, self.model.jnt_range[:, 0], -np.inf)
        hi = np.where(limited, self.model.jnt_range[:, 1], np.inf)
        out = []
        for i in range(1, n + 1):
            guess = q if prev is None else np.clip(2.0 * q - prev, lo, hi)
            prev, q = q, self.solve(a + (b - a) * i / n, guess).q
            out.append(q)
        return out


class JointTrajectory:
    """Piecewise-linear joint trajectory through timed knots.

    Args:
        times_s: Knot times [s], strictly increasing.
        knots: Joint vectors [rad], one per time.
    """

    def __init__(self, times_s: Sequence[float], knots: Sequence[np.ndarray]) -> None:
        if len(times_s) != len(knots) or not times_s:
            raise ConfigError("a trajectory needs one joint vector per knot time")
        if any(b <= a for a, b in itertools.pairwise(times_s)):
            raise ConfigError("trajectory knot times must increase strictly")
        self.times = list(map(float, times_s))
        self.knots = [np.asarray(k, dtype=float) for k in knots]

    @classmethod
    def along(cls, t0_s: float, q0: np.ndarray, waypoints: Sequence[np.ndarray],
              segment_time_s: float) -> JointTrajectory:
        """From q0 at t0 through ``waypoints``, ``segment_time_s`` apart."""
        times = [t0_s + segment_time_s * i for i in range(len(waypoints) + 1)]
        return cls(times, [q0, *waypoints])

    @property
    def end_time_s(self) -> float:
        """Time of the last knot [s]."""
        return self.times[-1]

    def __call__(self, t_s: float) -> np.ndarray:
        """Joint target at time ``t_s`` (held at the ends)."""
        times = self.times
        if t_s <= times[0]:
            return self.knots[0]
        if t_s >= times[-1]:
            return self.knots[-1]
        i = bisect.bisect_right(times, t_s) - 1
        u = (t_s - times[i]) / (times[i + 1] - times[i])
        return self.knots[i] + u * (self.knots[i + 1] - self.knots[i])
