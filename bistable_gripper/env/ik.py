"""Differential IK once per control step: a TCP velocity becomes Panda joint targets.

Two mappings, one interface (`TcpVelocityMapper`):

* ``dls`` (default): damped least squares on the TCP site's Jacobian (``mj_jacSite`` on
  the arm-only kinematic model), a weak posture pull in the Jacobian's null space, the
  Panda's joint velocity limits (the whole step scaled down, so the direction is kept)
  and joint range (clipped, with a margin).
* ``mink``: one warm-started `mink.solve_ik` iteration per control step (FrameTask +
  PostureTask, `ConfigurationLimit` and `VelocityLimit`), the same tasks the trial's
  planner iterates to convergence.

Both integrate a *reference*: the commanded TCP pose ``p_ref`` (and yaw) moves with the
action, and the joint reference ``q_ref`` follows it; the error between the two is
corrected at the next step, so the TCP stays on the commanded path instead of drifting
with the linearisation. ``bistable-gripper bench-env`` measures the cost and the path error
of both.

The Panda's position servos lag their target by ``kv/kp`` = 0.1 s; the joint target sent
is ``q_ref + (kv/kp) qdot_ref`` (velocity feed-forward), so the arm tracks the reference
without that lag and stops where the reference stops. The reference is kept within
`MAX_LEAD` of the measured TCP, so a blocked arm does not wind up its push.
"""

from __future__ import annotations

from typing import NamedTuple

import mink
import mujoco
import numpy as np

from bistable_gripper.exceptions import InvalidNameError
from bistable_gripper.task.motion import GRASP_ROTATION

__all__ = ["IK_METHODS", "MAX_LEAD", "PANDA_VELOCITY_LIMITS", "TcpVelocityMapper"]

IK_METHODS = ("dls", "mink")
#: Franka's joint velocity limits [rad/s] (Franka Control Interface datasheet).
PANDA_VELOCITY_LIMITS = np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61])
#: Farthest the commanded TCP may run ahead of the measured one [m] (chosen: 10 mm is a
#: push of a few tens of newtons through the servos, and twice the lag at 50 mm/s).
MAX_LEAD = 0.010
#: Joint-range margin the reference keeps [rad] (chosen).
JOINT_MARGIN = 0.02
#: DLS damping [-] (chosen: far below the Jacobian's singular values over the table).
DAMPING = 1e-3
#: Posture pull per control step in the null space [-] (chosen: weak, as the planner's).
POSTURE_GAIN = 0.02


def yaw_rotation(yaw_rad: float) -> np.ndarray:
    """The top-down grasp rotation turned by ``yaw_rad`` about world z."""
    c, s = np.cos(yaw_rad), np.sin(yaw_rad)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return rz @ GRASP_ROTATION


def tcp_yaw(rotation: np.ndarray) -> float:
    """Yaw of a TCP rotation about world z relative to `GRASP_ROTATION` [rad]."""
    x = rotation[:, 0]  # gripper x is (sin yaw, -cos yaw, 0) for a top-down grasp
    return float(np.arctan2(x[0], -x[1]))


class Mapping(NamedTuple):
    """One control step's joint command."""

    ctrl: np.ndarray  # Position-servo targets [rad] (with the velocity feed-forward).
    q_ref: np.ndarray  # Joint reference [rad].
    position_error_m: float  # |p_ref - p(q_ref)| after the step.


class TcpVelocityMapper:
    """Maps a TCP velocity to Panda joint targets, once per control step.

    Args:
        arm_model: The arm-only model with a ``tcp`` site (`bistable_gripper.task.motion.
            ArmIK.model`); not modified.
        posture: Joint angles the posture pull aims at [rad].
        servo_lag_s: ``kv/kp`` of each arm actuator [s].
        ctrl_range: (7, 2) actuator control range [rad].
        method: ``dls`` or ``mink``.
        workspace: (3, 2) box the commanded TCP stays in [m].
    """

    def __init__(self, arm_model: mujoco.MjModel, posture: np.ndarray,
                 servo_lag_s: np.ndarray, ctrl_range: np.ndarray, method: str = "dls",
                 workspace: np.ndarray | None = None) -> None:
        if method not in IK_METHODS:
            raise InvalidNameError("ik method", method, IK_METHODS)
        self.method = method
        self.model = arm_model
        self.data = mujoco.MjData(arm_model)
        self.site = mujoco.mj_name2id(arm_model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
        rng = arm_model.jnt_range[:7]
        self.lo = rng[:, 0] + JOINT_MARGIN
        self.hi = rng[:, 1] - JOINT_MARGIN
        self.posture = np.asarray(posture, dtype=float).copy()
        self.lag = np.asarray(servo_lag_s, dtype=float)
        self.ctrl_lo, self.ctrl_hi = ctrl_range[:, 0], ctrl_range[:, 1]
        self.workspace = (np.array([[-np.inf, np.inf]] * 3) if workspace is None
                          else np.asarray(workspace, dtype=float))
        self._jac = np.zeros((6, 7))
        self._eye6 = np.eye(6)
        self.q_ref = self.posture.copy()
        self.p_ref = np.zeros(3)
        self.yaw_ref = 0.0
        if method == "mink":
            self._cfg = mink.Configuration(arm_model)
            self._frame = mink.FrameTask("tcp", "site", position_cost=1.0, orientation_cost=1.0)
            self._post = mink.PostureTask(arm_model, cost=1e-4)
            self._post.set_target(self.posture)
            names = [mujoco.mj_id2name(arm_model, mujoco.mjtObj.mjOBJ_JOINT, j)
                     for j in range(7)]
            self._limits = [mink.ConfigurationLimit(arm_model),
                            mink.VelocityLimit(arm_model, dict(zip(names,
                                                                   PANDA_VELOCITY_LIMITS,
                                                                   strict=True)))]

    def tcp_pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """TCP position [m] and rotation matrix of the kinematic model at ``q``."""
        d = self.data
        d.qpos[:7] = q
        mujoco.mj_kinematics(self.model, d)
        return d.site_xpos[self.site].copy(), d.site_xmat[self.site].reshape(3, 3).copy()

    def reset(self, q: np.ndarray) -> None:
        """References at the joint angles ``q`` (the arm standing there)."""
        self.q_ref = np.asarray(q, dtype=float).copy()
        p, r = self.tcp_pose(self.q_ref)
        self.p_ref = p
        self.yaw_ref = tcp_yaw(r)

    def step(self, velocity_m_s: np.ndarray, yaw_rate_rad_s: float, dt_s: float,
             measured_tcp_m: np.ndarray) -> Mapping:
        """Advances the references by one control step and returns the joint command.

        Args:
            velocity_m_s: Commanded TCP velocity in world (x, y, z) [m/s].
            yaw_rate_rad_s: Commanded yaw rate about world z [rad/s].
            dt_s: The control step [s].
            measured_tcp_m: Where the TCP is now [m] (bounds the reference's lead).
        """
        p_ref = self.p_ref + np.asarray(velocity_m_s, dtype=float) * dt_s
        np.clip(p_ref, self.workspace[:, 0], self.workspace[:, 1], out=p_ref)
        lead = p_ref - measured_tcp_m
        n = float(np.linalg.norm(lead))
        if n > MAX_LEAD:
            p_ref = measured_tcp_m + lead * (MAX_LEAD / n)
        self.p_ref = p_ref
        self.yaw_ref = float(np.clip(self.yaw_ref + yaw_rate_rad_s * dt_s, -np.pi, np.pi))
        r_ref = yaw_rotation(self.yaw_ref)
        q0 = self.q_ref
        q1 = self._dls(q0, p_ref, r_ref, dt_s) if self.method == "dls" else self._mink(
            q0, p_ref, r_ref, dt_s)
        qd = (q1 - q0) / dt_s
        self.q_ref = q1
        ctrl = np.clip(q1 + self.lag * qd, self.ctrl_lo, self.ctrl_hi)
        p1, _ = self.tcp_pose(q1)
        return Mapping(ctrl, q1, float(np.linalg.norm(p_ref - p1)))

    def _dls(self, q: np.ndarray, p_ref: np.ndarray, r_ref: np.ndarray, dt: float
             ) -> np.ndarray:
        m, d = self.model, self.data
        d.qpos[:7] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        p = d.site_xpos[self.site]
        r = d.site_xmat[self.site].reshape(3, 3)
        err = np.empty(6)
        err[:3] = p_ref - p
        # Small-angle rotation error in world: the axial vector of R_ref R^T's skew part
        # (= half the sum of the column cross products r_i x r_ref_i).
        e = r_ref @ r.T
        err[3] = 0.5 * (e[2, 1] - e[1, 2])
        err[4] = 0.5 * (e[0, 2] - e[2, 0])
        err[5] = 0.5 * (e[1, 0] - e[0, 1])
        jac = self._jac
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], self.site)
        jjt = jac @ jac.T + DAMPING**2 * self._eye6
        # Task step, then the posture pull projected into the Jacobian's null space.
        dq = jac.T @ np.linalg.solve(jjt, err)
        post = POSTURE_GAIN * (self.posture - q)
        dq += post - jac.T @ np.linalg.solve(jjt, jac @ post)
        # Joint speed limits: scale the whole step, so the TCP keeps its direction.
        s = float(np.max(np.abs(dq) / (PANDA_VELOCITY_LIMITS * dt)))
        if s > 1.0:
            dq /= s
        return np.clip(q + dq, self.lo, self.hi)

    def _mink(self, q: np.ndarray, p_ref: np.ndarray, r_ref: np.ndarray, dt: float
              ) -> np.ndarray:
        cfg = self._cfg
        cfg.update(q)
        self._frame.set_target(mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(r_ref), p_ref))
        vel = mink.solve_ik(cfg, [self._frame, self._post], dt, "daqp", damping=1e-6,
                            limits=self._limits)
        return np.clip(cfg.integrate(vel, dt)[:7], self.lo, self.hi)
