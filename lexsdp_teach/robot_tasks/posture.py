r"""Acceleration minimisation (105)-(106), and its damped form.

The thesis's last task is :math:`\sigma_{acc} = \ddot q = 0`, :math:`J_{acc} = I_n`,
:math:`\widetilde{\ddot\sigma}_{acc} = 0`: put last in a strict hierarchy it picks the smallest
:math:`\|\ddot q\|` among the solutions the levels above leave.

It does nothing to the *velocity* the joints already have in the null space of the tasks
above: :math:`\ddot q = 0` there keeps :math:`\dot q` constant, so any velocity left by a task
that was active before, or by the start of a run, persists and the joints drift. (In the UAM
mission the arm drifts through the whole navigation phase: see notebook 10 and
``tests/test_sim.py``.) The damped form

.. math:: \ddot q = -K_v\,\dot q

on the joints it covers is the same minimisation with the velocity driven to zero: in the
remaining null space the joints come to rest with time constant :math:`1/K_v`. :math:`K_v = 0`
is the thesis's task.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..errors import TaskError
from ..state import State
from .base import RobotTask

__all__ = ["AccelerationMinimization"]


class AccelerationMinimization(RobotTask):
    r"""Minimum-norm accelerations :math:`\ddot q = -K_v\dot q`, (105)-(106).

    :math:`K_v = 0` by default: the thesis's :math:`\ddot q = 0`.

    Parameters
    ----------
    damping : float or array_like (n,)
        :math:`K_v \ge 0` (1/s): 0 is the thesis's task, a positive value the damped one.
    joints : sequence of int, optional
        Joints the task covers, one row each (default all).
    name, weight
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    Shape (len(joints), n). Records ``"value"`` (the covered :math:`\dot q`, whose decay the
    damped form imposes).
    """

    constant_jacobian = True

    def __init__(
        self,
        *,
        damping: float | ArrayLike = 0.0,
        joints: ArrayLike | None = None,
        name: str = "acceleration",
        weight: float | None = None,
    ) -> None:
        super().__init__(name, weight=weight)
        self.damping = damping
        self.joints = None if joints is None else np.asarray(joints, dtype=int).reshape(-1)
        self._J: np.ndarray | None = None

    @property
    def damping(self) -> np.ndarray:
        r""":math:`K_v` (1/s), scalar or one per covered joint; 0 is the thesis's task."""
        return self._damping

    @damping.setter
    def damping(self, damping: float | ArrayLike) -> None:
        damping = np.asarray(damping, dtype=float)
        if damping.ndim > 1 or np.any(~np.isfinite(damping)) or np.any(damping < 0):
            raise TaskError(
                f"damping K_v must be finite and >= 0, got {damping}",
                task=self.name,
                hint="0 gives the thesis's q_ddot = 0; e.g. 2.0 brings the "
                "null-space velocity to rest in about 1.5 s",
            )
        self._damping = damping
        self._damped = bool(np.any(damping))
        self._J = None  # the next build checks the damping against the covered joints

    def _rows(self, n: int) -> np.ndarray | slice:
        return slice(None) if self.joints is None else self.joints

    def value(self, state: State) -> np.ndarray:
        r"""The covered joint velocities :math:`\dot q` (the damped task drives them to 0)."""
        return state.qd[self._rows(state.robot.n)]

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`J = I` on the covered joints."""
        n = state.robot.n
        if self._J is None or self._J.shape[1] != n:
            joints = np.arange(n) if self.joints is None else self.joints
            if np.any(joints < 0) or np.any(joints >= n):
                raise TaskError(
                    f"joints {joints.tolist()} are not all in [0, {n - 1}] ({state.robot.name})",
                    task=self.name,
                )
            if self._damping.size not in (1, joints.size):
                raise TaskError(
                    f"damping has {self._damping.size} entries for {joints.size} covered joints",
                    task=self.name,
                    hint="give one K_v, or one per covered joint",
                )
            self._J = np.eye(n)[self._rows(n)]
            self._J.flags.writeable = False
        return self._J

    def jacobian_dot(self, state: State) -> np.ndarray:
        r""":math:`\dot J = 0`."""
        return np.zeros_like(self.jacobian(state))

    def right_hand_side(self, state: State, t: float, J: np.ndarray) -> np.ndarray:
        r""":math:`-K_v\dot q` on the covered joints (0 for the thesis's form)."""
        velocity = self.value(state)
        self._info = {"value": velocity}
        if not self._damped:
            return np.zeros(velocity.size)
        return -(self._damping * velocity)  # a scalar, or one K_v per covered joint
