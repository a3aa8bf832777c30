r"""Arm centre-of-gravity alignment with the platform's vertical axis, (103)-(104).

The offset :math:`e(q) \in \mathbb{R}^2` is the horizontal position of the arm CoG relative to
the platform centre, in the platform's yaw frame, with its Jacobian :math:`J_e` and
:math:`\dot J_e` from the :class:`~lexsdp_teach.state.State` (derived there). It is the thesis's
:math:`e_{cog} = p_{cog,b} - p_{cog,a}` with the opposite sign, which does not matter for a task
whose goal is :math:`e = 0`.

Erratum (104), certain: (i) :math:`J_{cog} = -2e_{cog}^\top J_{cog}\dot q` uses one symbol for
two things (the task's 1-row Jacobian on the left, the 2-row CoG Jacobian on the right) and, as
in (88), carries a stray :math:`\dot q`: the task Jacobian is :math:`-2e_{cog}^\top J_{cog,a}`
(:math:`= 2e^\top J_e` here). (ii) :math:`+\lambda_1\lambda_2\sigma_{cog}` must be
:math:`-\lambda_1\lambda_2\sigma_{cog}`: (61) with :math:`\sigma_d = 0` gives
:math:`K_P(0 - \sigma_{cog})`; with the printed sign the error would grow. (iii) The squared
form is ill-posed: its Jacobian vanishes at the goal :math:`e = 0`, so near alignment a
least-squares level asks for ever larger accelerations, and one row constrains only the
component of the offset along :math:`e`. In the UAM mission it stalls about 1 cm from alignment
with the arm chattering, where the vector form gets below 0.1 mm (``tests/test_sim.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import TaskError
from ..state import State
from .base import RobotTask

__all__ = ["CogAlignment"]


class CogAlignment(RobotTask):
    r"""Align the arm's CoG with the platform's vertical axis, (103)-(104).

    ``form="vector"`` (default, used by the scenarios): the 2-row equality :math:`e = 0` with
    (61), :math:`J_e\ddot q = -\dot J_e\dot q - K_D J_e\dot q - K_P e`; full row rank wherever
    :math:`J_e` has it, and (54) on both components.

    ``form="squared"`` (the thesis's (103)-(104), for comparison): :math:`\sigma_{cog} =
    \|e\|^2 = 0`, :math:`J = 2e^\top J_e`, :math:`\dot J = 2(\dot e^\top J_e + e^\top\dot J_e)`.

    Parameters
    ----------
    poles : (float, float)
    form : {"vector", "squared"}
    columns : sequence of int, optional
        Joints the task may use (the scenario passes the arm joints: thesis 4.1.4, "the arm
        joints work in favor of this alignment").
    name, jdot
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    Shape (2, n) or (1, n). Records ``"value"``, ``"error"`` and ``"offset"`` (:math:`\|e\|`, m).
    The robot needs link masses and a platform frame (:class:`~lexsdp_teach.robots.Kinton`).
    """

    def __init__(
        self,
        *,
        poles: Sequence,
        form: str = "vector",
        columns: ArrayLike | None = None,
        name: str = "arm_cog",
        jdot: str = "analytic",
    ) -> None:
        if form not in ("vector", "squared"):
            raise TaskError(f"form must be 'vector' or 'squared', got {form!r}", task=name)
        self.form = form
        super().__init__(name, poles=poles, columns=columns, jdot=jdot)

    def value(self, state: State) -> np.ndarray:
        r""":math:`e` (2,) or :math:`\|e\|^2` (1,)."""
        e = state.cog_offset()
        return e if self.form == "vector" else np.array([e @ e])

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`J_e` (2, n) or :math:`2e^\top J_e` (1, n)."""
        J_e = state.cog_offset_jacobian()
        if self.form == "vector":
            return J_e
        return (2.0 * state.cog_offset() @ J_e)[None, :]

    def jacobian_dot(self, state: State) -> np.ndarray:
        r""":math:`\dot J_e` or :math:`2(\dot e^\top J_e + e^\top\dot J_e)`."""
        Jd_e = state.cog_offset_jacobian_dot()
        if self.form == "vector":
            return Jd_e
        J_e = state.cog_offset_jacobian()
        return (2.0 * ((J_e @ state.qd) @ J_e + state.cog_offset() @ Jd_e))[None, :]

    def drift(self, state: State) -> np.ndarray:
        r""":math:`\dot J_e\dot q` or :math:`2(\dot e^\top\dot e + e^\top\dot J_e\dot q)`."""
        drift_e = state.cog_offset_drift()
        if self.form == "vector":
            return drift_e
        e_dot = state.cog_offset_jacobian() @ state.qd
        return np.array([2.0 * (e_dot @ e_dot + state.cog_offset() @ drift_e)])

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The goal :math:`e = 0`, at rest."""
        rows = 2 if self.form == "vector" else 1
        zeros = np.zeros(rows)
        zeros.flags.writeable = False
        return zeros, zeros, zeros

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        r"""``"offset"``: :math:`\|e\|` (m)."""
        e = state.cog_offset()
        return {"offset": math.sqrt(e @ e)}
