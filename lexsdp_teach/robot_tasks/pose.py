r"""Pose tracking: end effector (95)-(100), platform (101)-(102), planar orientation.

:math:`\sigma_p = [p;\ \theta]` (95): position :math:`p(q)` and orientation, each optional.

* Position rows: :math:`J = J_v` (linear rows of the geometric Jacobian), :math:`e = p_d - p`.
* ``orientation="rpy"`` (as the thesis, (95)): :math:`\theta` are roll-pitch-yaw angles,
  :math:`e = \mathrm{wrap}(\theta_d - \theta)`. The geometric Jacobian gives the angular velocity
  :math:`\omega = J_\omega\dot q`, not :math:`\dot\theta`; with :math:`\omega = T(\theta)
  \dot\theta` the analytic rows are :math:`J_\theta = T^{-1}J_\omega` and
  :math:`\dot J_\theta = -T^{-1}\dot T T^{-1}J_\omega + T^{-1}\dot J_\omega`. The thesis leaves
  this map implicit ("computed from homogeneous transformations", (98)). Singular at pitch
  :math:`\pm 90°`.
* ``orientation="so3"`` (the thesis's future work): :math:`e_o = \log(R_d R^\top)^\vee`, rows
  :math:`J_\omega`, references :math:`\omega_d, \dot\omega_d`. For small errors
  :math:`\dot e_o = \omega_d - \omega + O(\|e_o\|\,\|\omega_d - \omega\|)`, so (61) imposes the
  same dynamics to first order, with no singularity and no wrap-around.

The UAM split (100)-(102): the end-effector task uses only the arm joints in manipulation
(``columns``), the platform task :math:`\sigma_p = [p_{pl};\ \psi]` only the platform's.

Erratum (102): the left-hand side is printed :math:`\ddot\sigma_p`, but the expression is the
right-hand side :math:`\widetilde{\ddot\sigma}_p` of :math:`J_p\ddot q =
\widetilde{\ddot\sigma}_p` (61); and the sentence after it says :math:`\sigma_p^d` "has been
offset from :math:`\sigma_p^d`": the second one is the end-effector target. Certain.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Real

import numpy as np
from numpy.typing import ArrayLike

from ..errors import TaskError
from ..paths import TrapezoidalPath
from ..robots.base import Robot
from ..rotations import _rpy, _so3_log, check_rotation, rpy_to_matrix
from ..state import State
from .base import RobotTask, check_vector_of, wrap_angle

__all__ = [
    "PoseTracking",
    "PlatformPoseTracking",
    "PlanarOrientationTracking",
    "platform_target_from_ee",
    "planar_angle",
]

Frame = int | str


def _rpy_rate_matrix_inverse(cp: float, sp: float, cy: float, sy: float) -> np.ndarray:
    r""":math:`T^{-1}` (3, 3) of :func:`~lexsdp_teach.rotations.rpy_rate_matrix`.

    From the cosines and sines of pitch and yaw:
    :math:`T = \begin{bmatrix} c_\psi c_\theta & -s_\psi & 0 \\ s_\psi c_\theta & c_\psi & 0
    \\ -s_\theta & 0 & 1 \end{bmatrix}` has :math:`\det T = c_\theta` and
    :math:`T^{-1} = \begin{bmatrix} c_\psi/c_\theta & s_\psi/c_\theta & 0 \\ -s_\psi & c_\psi & 0
    \\ c_\psi t_\theta & s_\psi t_\theta & 1 \end{bmatrix}`, :math:`t_\theta = s_\theta/c_\theta`.
    """
    tp = sp / cp
    return np.array([[cy / cp, sy / cp, 0.0], [-sy, cy, 0.0], [cy * tp, sy * tp, 1.0]])


def _rpy_rate_matrix_dot(
    cp: float, sp: float, cy: float, sy: float, dpitch: float, dyaw: float
) -> np.ndarray:
    r""":math:`\dot T` (3, 3) of :func:`~lexsdp_teach.rotations.rpy_rate_matrix` (T has no roll)."""
    return np.array(
        [
            [-cy * sp * dpitch - sy * cp * dyaw, -cy * dyaw, 0.0],
            [-sy * sp * dpitch + cy * cp * dyaw, -sy * dyaw, 0.0],
            [-cp * dpitch, 0.0, 0.0],
        ]
    )


def _as_rotation(target: ArrayLike, name: str) -> np.ndarray:
    target = np.asarray(target, dtype=float)
    if target.shape == (4, 4):
        target = target[:3, :3]
    if target.shape == (3, 3):
        try:
            return check_rotation(target, "the target rotation")
        except ValueError as exc:
            raise TaskError(str(exc), task=name, hint="or give the target as RPY angles") from exc
    if target.size == 3:
        return rpy_to_matrix(target.reshape(3))
    raise TaskError(
        f"rotation target must be a (3, 3) matrix or 3 RPY angles, got shape {target.shape}",
        task=name,
    )


def _planar_yaw(rotation: np.ndarray) -> float:
    return math.atan2(rotation[1, 0], rotation[0, 0])


def planar_angle(state: State, frame: Frame = -1) -> float:
    r"""Absolute angle :math:`\phi = \operatorname{atan2}(R_{21}, R_{11})` of a frame (rad).

    For a planar arm with the base at angle 0, :math:`\phi = \sum_i q_i` (mod :math:`2\pi`).
    """
    return _planar_yaw(state.pose(frame))


class PoseTracking(RobotTask):
    r"""Track a frame's position and/or orientation with the CLIK law (61), (95)-(100).

    Parameters
    ----------
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)`, scalars or one value per row.
    position : array_like (len(axes),) or path, optional
        :math:`p_d`, or an object with ``sample(t) -> (p, v, a)`` (e.g.
        :class:`~lexsdp_teach.paths.TrapezoidalPath`) for a moving reference.
    velocity, acceleration : array_like, optional
        :math:`\dot p_d, \ddot p_d` of a fixed target (default zero).
    rotation : array_like, shape (3, 3) or (3,), optional
        Target orientation: a rotation matrix or RPY angles.
    rotation_rate, rotation_acceleration : array_like, shape (3,), optional
        RPY rates (``"rpy"``) or angular velocity/acceleration (``"so3"``) of the reference.
    orientation : {"rpy", "so3"}
        Orientation error.
    axes : sequence of int, optional
        Position coordinates to track (default all three; ``(0, 1)`` for a planar arm).
    frame, point
        The tracked frame and, for the position rows, a point in it.
    columns : sequence of int or bool mask, optional
        Joints the task may use, e.g. the arm joints for (100).
    name, weight, jdot
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    Shape (r, n), r = len(axes) + 3 (or either part alone). Records ``"value"``, ``"error"``,
    ``"position_error"``, ``"orientation_error"`` (norms of the two parts of :math:`e`) and
    ``"orientation_angle"``, the angle :math:`\|\log(R_d R^\top)\|` between the orientations
    whatever the error used. :meth:`set_target` changes the target.
    """

    def __init__(
        self,
        *,
        poles: Sequence,
        position: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
        rotation: ArrayLike | None = None,
        rotation_rate: ArrayLike | None = None,
        rotation_acceleration: ArrayLike | None = None,
        orientation: str = "rpy",
        axes: Sequence[int] | None = None,
        frame: Frame = -1,
        point: ArrayLike | None = None,
        columns: ArrayLike | None = None,
        name: str = "pose",
        weight: float | None = None,
        jdot: str = "analytic",
    ) -> None:
        if orientation not in ("rpy", "so3"):
            raise TaskError(f"orientation must be 'rpy' or 'so3', got {orientation!r}", task=name)
        self.orientation = orientation
        self.axes = np.arange(3) if axes is None else np.asarray(axes).reshape(-1)
        if (
            self.axes.dtype.kind not in "iu"
            or not 1 <= self.axes.size == np.unique(self.axes).size
            or np.any((self.axes < 0) | (self.axes > 2))
        ):
            raise TaskError(
                f"axes must be distinct position coordinates 0, 1, 2 (x, y, z), got {axes!r}",
                task=name,
                hint="e.g. axes=(0, 1) for a planar arm",
            )
        self.frame = frame
        self.point = None if point is None else tuple(np.asarray(point, dtype=float).ravel())
        super().__init__(name, poles=poles, columns=columns, weight=weight, jdot=jdot)
        self.set_target(
            position=position,
            velocity=velocity,
            acceleration=acceleration,
            rotation=rotation,
            rotation_rate=rotation_rate,
            rotation_acceleration=rotation_acceleration,
        )

    def set_target(
        self,
        *,
        position: ArrayLike | None = None,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
        rotation: ArrayLike | None = None,
        rotation_rate: ArrayLike | None = None,
        rotation_acceleration: ArrayLike | None = None,
    ) -> None:
        """Set the position and/or orientation target (the parts given; see the class)."""
        name, size = self.name, self.axes.size
        if position is None and rotation is None:
            raise TaskError("give a position target, a rotation target, or both", task=name)
        self.path = position if hasattr(position, "sample") else None
        self.position = None
        if position is not None and self.path is None:
            self.position = check_vector_of(position, size, "position", name)
            self.velocity = check_vector_of(velocity, size, "velocity", name)
            self.acceleration = check_vector_of(acceleration, size, "acceleration", name)
        self.has_position = position is not None
        self.rotation = None if rotation is None else _as_rotation(rotation, name)
        self.rotation_rate = check_vector_of(rotation_rate, 3, "rotation rate", name)
        self.rotation_acceleration = check_vector_of(
            rotation_acceleration, 3, "rotation acceleration", name
        )
        self._gain_rows = -1
        self._prepared: dict = {}
        # what the steps read again and again: the RPY of the target, a fixed reference
        k = size if self.has_position else 0
        self._fixed_reference = None
        if self.path is None:
            self._fixed_reference = self._reference_of(
                *(
                    (self.position, self.velocity, self.acceleration)
                    if self.has_position
                    else (None, None, None)
                )
            )
            for part in self._fixed_reference:
                part.flags.writeable = False
        # rows of the 6-row geometric Jacobian the task keeps: axes, then omega
        self._rows = np.concatenate(
            [self.axes if self.has_position else [], [3, 4, 5] if self.rotation is not None else []]
        ).astype(int)
        self._orientation_rows = slice(k, None)
        self._position_rows = self._rows[:k].tolist()
        self._target_angles = None if self.rotation is None else _rpy(self.rotation).tolist()
        # [J_v rows; T^-1 J_omega] = select @ J_6, with T^-1 put in the omega block each step
        self._select = np.zeros((self._rows.size, 6))
        self._select[np.arange(k), self._rows[:k]] = 1.0

    def _reference_of(
        self, p: np.ndarray | None, v: np.ndarray | None, a: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        sigma_d, rate, acc = [], [], []
        if self.has_position:
            sigma_d.append(p)
            rate.append(v)
            acc.append(a)
        if self.rotation is not None:
            sigma_d.append(np.full(3, np.nan))
            rate.append(self.rotation_rate)
            acc.append(self.rotation_acceleration)
        return np.concatenate(sigma_d), np.concatenate(rate), np.concatenate(acc)

    def reset(self) -> None:
        """Also forget the path samples of :meth:`prepare`."""
        super().reset()
        self._prepared = {}

    def prepare(self, times: Sequence[float]) -> None:
        """Sample a moving reference at all the run's step times in one vectorised call.

        Only a :class:`~lexsdp_teach.paths.TrapezoidalPath`, whose ``sample`` takes an array of
        times (element by element the same floats as one time at a time); another path object
        is sampled step by step.
        """
        self._prepared = {}
        if not isinstance(self.path, TrapezoidalPath) or not len(times):
            return
        m = len(times)
        blocks = [
            np.asarray(x, dtype=float).reshape(m, -1)
            for x in self.path.sample(np.asarray(times, dtype=float))
        ]
        if self.rotation is not None:  # as reference(): NaN, then the fixed RPY rates
            orientation = (np.nan, self.rotation_rate, self.rotation_acceleration)
            blocks = [
                np.concatenate([block, np.broadcast_to(part, (m, 3))], axis=1)
                for block, part in zip(blocks, orientation, strict=True)
            ]
        for block in blocks:
            block.flags.writeable = False
        self._prepared = {
            float(t): (blocks[0][k], blocks[1][k], blocks[2][k]) for k, t in enumerate(times)
        }

    def _parts(self, state: State) -> dict:
        return state.memo(("pose", self), lambda: self._compute_parts(state))

    def _compute_parts(self, state: State) -> dict:
        J_6 = state.jacobian(self.frame, self.point)
        parts = {"J_6": J_6}
        if self.rotation is not None:
            R = state.pose(self.frame)[:3, :3]
            parts["R"] = R
            if self.orientation == "rpy":
                theta = _rpy(R)
                _, pitch, yaw = theta.tolist()
                cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
                if abs(cp) < 1e-6:  # det T(theta) = cos(pitch)
                    raise TaskError(
                        f"the RPY rate map T(theta) is singular at pitch "
                        f"{np.degrees(theta[1]):.1f} deg",
                        task=self.name,
                        hint="RPY angles cannot represent this orientation's rates; use "
                        "orientation='so3'",
                    )
                T_inv = _rpy_rate_matrix_inverse(cp, sp, cy, sy)
                select = self._select.copy()
                select[self._orientation_rows, 3:] = T_inv
                parts.update(theta=theta, T_inv=T_inv, trig=(cp, sp, cy, sy), select=select)
        return parts

    def value(self, state: State) -> np.ndarray:
        r""":math:`[p;\ \theta]`: the tracked position coordinates, then RPY or :math:`\log R`."""
        values = []
        if self.has_position:
            values.append(state.position(self.frame, self.point)[self.axes])
        if self.rotation is not None:
            parts = self._parts(state)
            values.append(parts["theta"] if self.orientation == "rpy" else _so3_log(parts["R"]))
        return values[0] if len(values) == 1 else np.concatenate(values)

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`[J_v;\ T^{-1}J_\omega]` (RPY) or :math:`[J_v;\ J_\omega]` (SO(3))."""
        parts = self._parts(state)
        J = parts.get("J")
        if J is None:  # the task's J-dot needs it too
            J = parts["select"] @ parts["J_6"] if "select" in parts else parts["J_6"][self._rows]
            parts["J"] = J
        return J

    def jacobian_dot(self, state: State) -> np.ndarray:
        r"""Rows :math:`\dot J_v`, then :math:`\dot J_\omega` (SO(3)) or the RPY rows' derivative.

        :math:`\dot J_\theta = -T^{-1}\dot T T^{-1}J_\omega + T^{-1}\dot J_\omega
        = T^{-1}(\dot J_\omega - \dot T J_\theta)`.
        """
        parts = self._parts(state)
        Jd_6 = state.jacobian_dot(self.frame, self.point)
        if "select" not in parts:
            return Jd_6[self._rows]
        rows = self._orientation_rows
        J_theta = self.jacobian(state)[rows]
        dpitch, dyaw = (J_theta[1:] @ state.qd).tolist()
        T_dot = _rpy_rate_matrix_dot(*parts["trig"], dpitch, dyaw)
        Jd = parts["select"] @ Jd_6
        Jd[rows] -= parts["T_inv"] @ (T_dot @ J_theta)
        return Jd

    def drift(self, state: State) -> np.ndarray:
        r""":math:`\dot J\dot q`: the rows of the frame's :meth:`State.drift`.

        The RPY rows are :math:`T^{-1}(\dot J_\omega\dot q - \dot T\dot\theta)` with
        :math:`\dot\theta = J_\theta\dot q`, as in :meth:`jacobian_dot`.
        """
        parts = self._parts(state)
        drift_6 = state.drift(self.frame, self.point)
        if "select" not in parts:
            return drift_6[self._rows]
        # on floats: T^-1 (w - T-dot theta-dot), T-dot of _rpy_rate_matrix_dot
        d_roll, d_pitch, d_yaw = (self.jacobian(state)[self._orientation_rows] @ state.qd).tolist()
        cp, sp, cy, sy = parts["trig"]
        values = drift_6.tolist()
        w_x, w_y, w_z = values[3:]
        y_x = w_x - ((-cy * sp * d_pitch - sy * cp * d_yaw) * d_roll - cy * d_yaw * d_pitch)
        y_y = w_y - ((-sy * sp * d_pitch + cy * cp * d_yaw) * d_roll - sy * d_yaw * d_pitch)
        y_z = w_z + cp * d_pitch * d_roll
        tp = sp / cp
        rows = [values[i] for i in self._position_rows]
        rows += [
            cy / cp * y_x + sy / cp * y_y,
            -sy * y_x + cy * y_y,
            cy * tp * y_x + sy * tp * y_y + y_z,
        ]
        return np.array(rows)

    def value_rows(self, rows: int) -> np.ndarray:
        r"""Every row with RPY; the position rows alone with SO(3).

        The SO(3) rows are :math:`J_\omega`: the angular velocity is not the derivative of the
        recorded :math:`\log R` (it is only at :math:`R = I`).
        """
        if self.orientation == "so3" and self.rotation is not None:
            return np.arange(self.axes.size if self.has_position else 0)
        return np.arange(rows)

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""Reference :math:`(\sigma_d, \dot\sigma_d, \ddot\sigma_d)` at time ``t``.

        The orientation part of :math:`\sigma_d` is left to :meth:`error`, which needs the
        current orientation (NaN here).
        """
        if self._fixed_reference is not None:
            return self._fixed_reference
        prepared = self._prepared.get(t)
        if prepared is not None:
            return prepared
        p, v, a = (np.asarray(x, dtype=float).reshape(-1) for x in self.path.sample(t))
        return self._reference_of(p, v, a)

    def error(self, state: State, t: float, sigma: np.ndarray, sigma_d: np.ndarray) -> np.ndarray:
        r"""Position :math:`p_d - p`, then the orientation error.

        :math:`\mathrm{wrap}(\theta_d - \theta)` (RPY) or :math:`\log(R_d R^\top)^\vee` (SO(3)).
        """
        if self.orientation == "rpy" and self.rotation is not None:
            # on floats: the same subtractions, and wrap_angle's float path
            values, k = sigma.tolist(), self.axes.size if self.has_position else 0
            errors = [d - v for d, v in zip(sigma_d[:k].tolist(), values, strict=False)]
            errors += [
                wrap_angle(d - v) for d, v in zip(self._target_angles, values[k:], strict=True)
            ]
            return np.array(errors)
        errors = []
        k = 0
        if self.has_position:
            k = self.axes.size
            errors.append(sigma_d[:k] - sigma[:k])
        if self.rotation is not None:  # SO(3): the RPY error returned above
            errors.append(self._so3_error(state))
        return errors[0] if len(errors) == 1 else np.concatenate(errors)

    def _so3_error(self, state: State) -> np.ndarray:
        r""":math:`\log(R_d R^\top)^\vee`, once per State (the error and the record use it)."""
        R = self._parts(state)["R"]
        return state.memo(("pose_log", self), lambda: _so3_log(self.rotation @ R.T))

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """``"position_error"``, ``"orientation_error"``, ``"orientation_angle"``."""
        error = self._info["error"]
        info = {}
        k = 0
        if self.has_position:
            k = self.axes.size
            position = error[:k]
            info["position_error"] = math.sqrt(position @ position)
        if self.rotation is not None:
            orientation, log = error[k:], self._so3_error(state)
            info["orientation_error"] = math.sqrt(orientation @ orientation)
            info["orientation_angle"] = math.sqrt(log @ log)
        return info


class PlatformPoseTracking(RobotTask):
    r"""Platform pose tracking on :math:`(x, y, z, \psi)`, (101)-(102).

    :math:`\sigma_p = [p_{pl};\ \psi]` with :math:`\psi` the platform yaw (roll and pitch are
    left to the attitude controller). The rows are the linear rows and the :math:`\omega_z` row
    of the platform frame's geometric Jacobian (:math:`\dot\psi = \omega_z` with zero roll and
    pitch). The platform frame precedes the arm, so the arm columns are zero ((101): "the
    columns related with the joints in the arm will all be 0"); for the Kinton model
    :math:`J_p = [I_4\ 0]` and :math:`\dot J_p = 0`. The yaw error is wrapped.

    Parameters
    ----------
    target : array_like, shape (4,)
        :math:`(x_d, y_d, z_d, \psi_d)`, e.g. from :func:`platform_target_from_ee`.
    poles : (float, float)
    velocity, acceleration : array_like, shape (4,), optional
        Reference derivatives (default zero).
    frame : int or str
        The platform frame.
    columns, name, jdot
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    Shape (4, n). Records ``"value"``, ``"error"``, ``"position_error"``,
    ``"orientation_error"``.
    """

    ROWS = [0, 1, 2, 5]
    _ROW_INDEX = np.array(ROWS)

    def __init__(
        self,
        target: ArrayLike,
        *,
        poles: Sequence,
        velocity: ArrayLike | None = None,
        acceleration: ArrayLike | None = None,
        frame: Frame = "platform",
        columns: ArrayLike | None = None,
        name: str = "platform_pose",
        jdot: str = "analytic",
    ) -> None:
        super().__init__(name, poles=poles, columns=columns, jdot=jdot)
        self.target = check_vector_of(target, 4, "platform target", name)
        self.velocity = check_vector_of(velocity, 4, "velocity", name)
        self.acceleration = check_vector_of(acceleration, 4, "acceleration", name)
        self.frame = frame

    def value(self, state: State) -> np.ndarray:
        r""":math:`[x, y, z, \psi]` of the platform frame."""
        pose = state.pose(self.frame)
        return np.array([*pose[:3, 3].tolist(), _planar_yaw(pose)])

    def jacobian(self, state: State) -> np.ndarray:
        r"""Rows :math:`v_x, v_y, v_z, \omega_z` of the platform frame's Jacobian, (4, n)."""
        return state.jacobian(self.frame)[self._ROW_INDEX]

    def jacobian_dot(self, state: State) -> np.ndarray:
        r"""The same rows of :math:`\dot J`."""
        return state.jacobian_dot(self.frame)[self._ROW_INDEX]

    def drift(self, state: State) -> np.ndarray:
        r"""The same rows of :math:`\dot J\dot q`."""
        return state.drift(self.frame)[self._ROW_INDEX]

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The fixed target with its derivatives."""
        return self.target, self.velocity, self.acceleration

    def error(self, state: State, t: float, sigma: np.ndarray, sigma_d: np.ndarray) -> np.ndarray:
        """Position difference and the wrapped yaw difference."""
        error = sigma_d - sigma
        error[3] = wrap_angle(float(error[3]))
        return error

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """``"position_error"`` (m) and ``"orientation_error"`` (rad)."""
        error = self._info["error"]
        position = error[:3]
        return {
            "position_error": math.sqrt(position @ position),
            "orientation_error": abs(float(error[3])),
        }


def platform_target_from_ee(
    robot: Robot,
    ee_position: ArrayLike,
    q_arm: ArrayLike,
    *,
    yaw: float = 0.0,
    platform_frame: Frame = "platform",
    frame: Frame = -1,
    point: ArrayLike | None = None,
) -> np.ndarray:
    r"""Platform target :math:`\sigma_p^d = (x, y, z, \psi)` for an end-effector target, (102).

    The thesis offsets the desired platform pose from the end-effector target by "the distance
    of the arm workspace". Here: with the platform at the origin with yaw :math:`\psi` and the
    arm at ``q_arm``, the end effector sits at :math:`r = p_{ee} - p_{pl}`; the target is
    :math:`p_{pl}^d = p_{ee}^d - r`, :math:`\psi_d = \psi`, so that the nominal arm reaches the
    end-effector target and in manipulation the arm only corrects small errors. Assumes the
    first four joints are the platform's :math:`(x, y, z, \psi)` (the Kinton model).

    Returns
    -------
    ndarray, shape (4,)
    """
    q_arm = np.asarray(q_arm, dtype=float).reshape(-1)
    state = State(robot, np.concatenate([[0.0, 0.0, 0.0, yaw], q_arm]))
    reach = state.position(frame, point) - state.position(platform_frame)
    ee_position = np.asarray(ee_position, dtype=float).reshape(3)
    return np.concatenate([ee_position - reach, [yaw]])


class PlanarOrientationTracking(RobotTask):
    r"""Orientation of a planar arm's end effector, two ways.

    The absolute angle is :math:`\phi(q)` (:func:`planar_angle`; :math:`\sum q_i` for a planar
    arm) with :math:`J_\phi` the :math:`\omega_z` row (:math:`[1 \cdots 1]` for a planar arm).

    * ``form="angle"`` (well posed): :math:`\sigma = \phi`, :math:`e =
      \mathrm{wrap}(\phi_d - \phi)`, :math:`J = J_\phi`.
    * ``form="cos"`` (as the thesis's Appendix B code): :math:`\sigma = \cos\phi`,
      :math:`J = -\sin\phi\, J_\phi`, :math:`\dot J = -\cos\phi\,\dot\phi\, J_\phi -
      \sin\phi\,\dot J_\phi`, references :math:`\dot\sigma_d = -\sin\phi_d\dot\phi_d`,
      :math:`\ddot\sigma_d = -\cos\phi_d\dot\phi_d^2 - \sin\phi_d\ddot\phi_d`. Its Jacobian
      vanishes at :math:`\phi = 0, \pi`; at the Appendix B reference :math:`\phi_d = 90°` it is
      fine, but :math:`\cos` is not injective: :math:`\phi = -90°` fulfils the task as well.

    Parameters
    ----------
    angle : float
        :math:`\phi_d` (rad).
    poles : (float, float)
    angle_rate, angle_acceleration : float
        :math:`\dot\phi_d, \ddot\phi_d`.
    form : {"angle", "cos"}
    frame, name, jdot
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    Shape (1, n). Records ``"value"``, ``"error"``, ``"angle"`` (:math:`\phi`) and
    ``"angle_error"`` (wrapped :math:`\phi_d - \phi`).
    """

    def __init__(
        self,
        angle: float,
        *,
        poles: Sequence,
        angle_rate: float = 0.0,
        angle_acceleration: float = 0.0,
        form: str = "angle",
        frame: Frame = -1,
        name: str = "orientation",
        jdot: str = "analytic",
    ) -> None:
        if form not in ("angle", "cos"):
            raise TaskError(f"form must be 'angle' or 'cos', got {form!r}", task=name)
        for label, v in (
            ("angle", angle),
            ("angle_rate", angle_rate),
            ("angle_acceleration", angle_acceleration),
        ):
            if isinstance(v, bool) or not isinstance(v, Real) or not np.isfinite(v):
                raise TaskError(f"{label} must be a finite number (rad), got {v!r}", task=name)
        super().__init__(name, poles=poles, jdot=jdot)
        self.angle, self.angle_rate = float(angle), float(angle_rate)
        self.angle_acceleration = float(angle_acceleration)
        self.form, self.frame = form, frame

    def value(self, state: State) -> np.ndarray:
        r""":math:`\phi` or :math:`\cos\phi`, shape (1,)."""
        phi = planar_angle(state, self.frame)
        return np.array([phi if self.form == "angle" else math.cos(phi)])

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`J_\phi` or :math:`-\sin\phi J_\phi`, shape (1, n)."""
        J_phi = state.jacobian(self.frame)[5]
        if self.form == "angle":
            return J_phi[None, :]
        return (-math.sin(planar_angle(state, self.frame)) * J_phi)[None, :]

    def jacobian_dot(self, state: State) -> np.ndarray:
        r""":math:`\dot J_\phi` or :math:`-\cos\phi\,\dot\phi J_\phi - \sin\phi\dot J_\phi`."""
        Jd_phi = state.jacobian_dot(self.frame)[5]
        if self.form == "angle":
            return Jd_phi[None, :]
        J_phi = state.jacobian(self.frame)[5]
        phi = planar_angle(state, self.frame)
        return (-math.cos(phi) * (J_phi @ state.qd) * J_phi - math.sin(phi) * Jd_phi)[None, :]

    def drift(self, state: State) -> np.ndarray:
        r""":math:`\dot J\dot q` of :meth:`jacobian_dot`, without the matrix.

        :math:`\dot J_\phi\dot q`, or :math:`-\cos\phi\,\dot\phi^2 - \sin\phi\,\dot J_\phi\dot q`.
        """
        drift_phi = float(state.drift(self.frame)[5])
        if self.form == "angle":
            return np.array([drift_phi])
        rate = float(state.jacobian(self.frame)[5] @ state.qd)
        phi = planar_angle(state, self.frame)
        return np.array([-math.cos(phi) * rate * rate - math.sin(phi) * drift_phi])

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r""":math:`\phi_d` and its rates, or their images under :math:`\cos`."""
        a, rate, acc = self.angle, self.angle_rate, self.angle_acceleration
        if self.form == "angle":
            return np.array([a]), np.array([rate]), np.array([acc])
        c, s = math.cos(a), math.sin(a)
        return np.array([c]), np.array([-s * rate]), np.array([-c * rate**2 - s * acc])

    def error(self, state: State, t: float, sigma: np.ndarray, sigma_d: np.ndarray) -> np.ndarray:
        """Wrapped for the angle form."""
        if self.form == "angle":
            return np.array([wrap_angle(sigma_d[0] - sigma[0])])
        return sigma_d - sigma

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """``"angle"`` and ``"angle_error"`` (rad)."""
        phi = planar_angle(state, self.frame)
        return {"angle": phi, "angle_error": wrap_angle(self.angle - phi)}
