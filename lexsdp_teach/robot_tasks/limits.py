r"""Joint limits: positions (90)-(93), velocities (94), and the hard acceleration box.

Position limits :math:`l_b \le q \le u_b` are the two sides :math:`\sigma_l = l_b - q \le 0`
(91) and :math:`\sigma_u = q - u_b \le 0`, with :math:`J = \mp I` and :math:`\dot J = 0`; the
Gronwall rule (:mod:`.base`) gives

.. math::

    -\ddot q \le (\Lambda_1+\Lambda_2)\dot q - \Lambda_1\Lambda_2(l_b - q), \qquad (93)
    \qquad \ddot q \le -(\Lambda_1+\Lambda_2)\dot q - \Lambda_1\Lambda_2(q - u_b).

Velocity limits :math:`v_{lb} \le \dot q \le v_{ub}`: :math:`\sigma_l = v_{lb} - \dot q` has
:math:`\dot\sigma_l = -\ddot q`, a *first-order* condition, so Gronwall once,
:math:`\dot\sigma + \Lambda_1\sigma \le 0`:

.. math::

    -\ddot q \le -\Lambda_1(v_{lb} - \dot q), \qquad (94) \qquad
    \ddot q \le -\Lambda_1(\dot q - v_{ub}).

Rows: all lower rows of the selected joints, then all upper rows; a side with an infinite bound
gets no row (Appendix B: joints 1 and 4 unlimited). (91)-(94) are printed correctly (only the
lower sides are printed; the upper ones follow the same way).

Acceleration limits need no Gronwall step: the tasks are written in accelerations, so they are
hard bounds of every level problem (thesis 4.1.2), :func:`acceleration_bounds`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import TaskError
from ..robots.base import Robot
from ..state import State
from .base import RobotTask

__all__ = ["JointPositionLimits", "JointVelocityLimits", "acceleration_bounds"]


def _limit_rows(
    lower: ArrayLike, upper: ArrayLike, joints: ArrayLike | None, name: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    n = lower.size
    if upper.size != n:
        raise TaskError(
            f"lower and upper limits have {lower.size} and {upper.size} entries",
            task=name,
            hint="give one bound per joint; -inf/inf (None in data files) for no limit",
        )
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
        raise TaskError("limits contain NaN", task=name, hint="use -inf/inf for no limit")
    if np.any(lower > upper):
        i = int(np.argmax(lower > upper))
        raise TaskError(
            f"joint {i}: lower limit {lower[i]} is above upper limit {upper[i]}", task=name
        )
    selected = np.arange(n) if joints is None else np.asarray(joints, dtype=int).reshape(-1)
    if np.any(selected < 0) or np.any(selected >= n):
        raise TaskError(f"joints {selected.tolist()} are not all in [0, {n - 1}]", task=name)
    low = np.array([j for j in selected if np.isfinite(lower[j])], dtype=int)
    up = np.array([j for j in selected if np.isfinite(upper[j])], dtype=int)
    if not low.size and not up.size:
        raise TaskError(
            "no selected joint has a finite limit, so the task has no rows",
            task=name,
            hint="select limited joints, or leave the task out",
        )
    return lower, upper, low, up


class _JointLimits(RobotTask):
    kind = "inequality"
    constant_jacobian = True

    def __init__(
        self,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        poles: Sequence,
        joints: ArrayLike | None,
        name: str,
    ) -> None:
        self.lower, self.upper, self.lower_joints, self.upper_joints = _limit_rows(
            lower, upper, joints, name
        )
        n = self.lower.size
        eye = np.eye(n)
        self._J = np.vstack([-eye[self.lower_joints], eye[self.upper_joints]])
        self._row_joints = np.concatenate([self.lower_joints, self.upper_joints])
        # sigma = sign * x[row joints] + bound: l - x on the lower rows, x - u on the upper
        self._signs = np.concatenate(
            [-np.ones(self.lower_joints.size), np.ones(self.upper_joints.size)]
        )
        self._bounds = np.concatenate(
            [self.lower[self.lower_joints], -self.upper[self.upper_joints]]
        )
        super().__init__(name, poles=poles)

    def gains(self, rows: int) -> tuple[np.ndarray, np.ndarray]:
        """Per-row gains: the poles may be given per joint (n,)."""
        if self._gain_rows != rows:
            k_d, k_p = super().gains(self.lower.size)
            self._row_gains = k_d[self._row_joints], k_p[self._row_joints]
            self._gain_rows = rows
        return self._row_gains

    def _sides(self, x: np.ndarray) -> np.ndarray:
        return x[self._row_joints] * self._signs + self._bounds

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`J = [-I_{low};\ I_{up}]`, shape (r_l + r_u, n)."""
        if self._J.shape[1] != state.robot.n:
            raise TaskError(
                f"the limits are given for {self._J.shape[1]} joints, but "
                f"{state.robot.name} has {state.robot.n}",
                task=self.name,
                hint=f"one bound per joint of the robot, or {type(self).__name__}.of(robot, ...)",
            )
        return self._J

    def jacobian_dot(self, state: State) -> np.ndarray:
        r""":math:`\dot J = 0`."""
        return np.zeros_like(self._J)

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """``"lower_joints"`` and ``"upper_joints"``: the joint of each row."""
        return {"lower_joints": self.lower_joints, "upper_joints": self.upper_joints}


class JointPositionLimits(_JointLimits):
    r"""Keep joints inside :math:`l_b \le q \le u_b`, (90)-(93), as one inequality task.

    Parameters
    ----------
    lower, upper : array_like, shape (n,)
        Bounds (``-inf``/``inf`` where unlimited).
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)`, scalars or (n,) arrays.
    joints : sequence of int, optional
        Joints the task applies to (default all).
    name : str

    Notes
    -----
    Shape (r_l + r_u, n). Records ``"value"`` (the :math:`\sigma` rows, :math:`\le 0` inside),
    ``"lower_joints"`` and ``"upper_joints"``. :meth:`of` reads the limits from a robot.
    """

    def __init__(
        self,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        poles: Sequence,
        joints: ArrayLike | None = None,
        name: str = "joint_position_limits",
    ) -> None:
        super().__init__(lower, upper, poles=poles, joints=joints, name=name)

    @classmethod
    def of(
        cls,
        robot: Robot,
        *,
        poles: Sequence,
        joints: ArrayLike | None = None,
        name: str = "joint_position_limits",
    ) -> JointPositionLimits:
        """The task for ``robot.joint_limits``."""
        limits = robot.joint_limits
        return cls(limits[:, 0], limits[:, 1], poles=poles, joints=joints, name=name)

    def value(self, state: State) -> np.ndarray:
        r""":math:`[l_b - q;\ q - u_b]` on the limited sides."""
        return self._sides(state.q)


class JointVelocityLimits(_JointLimits):
    r"""Keep joint velocities inside :math:`v_{lb} \le \dot q \le v_{ub}`, (94).

    Parameters
    ----------
    lower, upper : array_like, shape (n,)
        Bounds (``-inf``/``inf`` where unbounded).
    pole : float or array_like (n,)
        :math:`\lambda_1 > 0` (one pole: the condition is first order).
    joints : sequence of int, optional
    name : str

    Notes
    -----
    Rows as :class:`JointPositionLimits`. :meth:`of` reads :math:`\mp` ``robot.velocity_limits``.
    """

    def __init__(
        self,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        pole: float | ArrayLike,
        joints: ArrayLike | None = None,
        name: str = "joint_velocity_limits",
    ) -> None:
        if isinstance(pole, (tuple, list)) and len(pole) == 1:
            pole = pole[0]
        # (pole, pole) only to validate and broadcast lambda_1 through the shared gains code
        super().__init__(lower, upper, poles=(pole, pole), joints=joints, name=name)
        self.pole = pole

    @classmethod
    def of(
        cls,
        robot: Robot,
        *,
        pole: float | ArrayLike,
        joints: ArrayLike | None = None,
        name: str = "joint_velocity_limits",
    ) -> JointVelocityLimits:
        """The task for ``robot.velocity_limits``."""
        vmax = np.asarray(robot.velocity_limits, dtype=float)
        return cls(-vmax, vmax, pole=pole, joints=joints, name=name)

    def value(self, state: State) -> np.ndarray:
        r""":math:`[v_{lb} - \dot q;\ \dot q - v_{ub}]` on the bounded sides."""
        return self._sides(state.qd)

    def right_hand_side(self, state: State, t: float, J: np.ndarray) -> np.ndarray:
        r"""Gronwall once: :math:`J\ddot q \le -\Lambda_1\sigma` (94)."""
        sigma = self.value(state)
        k_d, _ = self.gains(sigma.size)
        self._info, self._described = {"value": sigma}, (state, sigma)
        return -(k_d / 2.0) * sigma

    def initial_condition(self, state: State) -> np.ndarray:
        r"""First-order rule: it needs only :math:`\sigma(0) \le 0`; returns :math:`\sigma(0)`."""
        return self.value(state)


def acceleration_bounds(
    a_max: float | ArrayLike, n: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    r"""Hard box :math:`-\bar a \le \ddot q \le \bar a` for ``solve(..., bounds=...)``.

    Parameters
    ----------
    a_max : float or array_like, shape (n,)
        Positive bounds (``inf`` for none).
    n : int, optional
        Number of joints, to expand a scalar.

    Returns
    -------
    (lower, upper) : tuple of ndarray, shape (n,) (or (1,) for a scalar without ``n``)
    """
    a_max = np.asarray(a_max, dtype=float).reshape(-1)
    if n is not None:
        if a_max.size == 1:
            a_max = np.full(n, a_max[0])
        elif a_max.size != n:
            raise TaskError(
                f"a_max has {a_max.size} entries but the robot has {n} joints",
                hint="give one bound per joint, or a scalar",
            )
    if a_max.size == 0 or np.any(np.isnan(a_max)) or np.any(a_max <= 0):
        raise TaskError(
            f"acceleration bounds must be positive, got {a_max}",
            hint="use inf for an unbounded joint",
        )
    return -a_max.copy(), a_max.copy()
