r"""Planar arms: the 2-link example of thesis 2.3.1 and the n-link arm of Appendix B.

The 2-link functions are (3)-(10) written out by hand, for notebook 01:

.. math::

    {}^0_2T = \begin{bmatrix} c_{12} & -s_{12} & l_2 c_{12} + l_1 c_1 \\
                              s_{12} & c_{12} & l_2 s_{12} + l_1 s_1 \\
                              0 & 0 & 1 \end{bmatrix} \quad (3), \qquad
    J(q) = \begin{bmatrix} -l_2 s_{12} - l_1 s_1 & -l_2 s_{12} \\
                            l_2 c_{12} + l_1 c_1 & l_2 c_{12} \\
                            1 & 1 \end{bmatrix} \quad (10),

with :math:`c_{12} = \cos(q_1 + q_2)`, :math:`s_{12} = \sin(q_1 + q_2)` (4).

:class:`PlanarArm` is the general n-link revolute arm in the xy plane, standard DH with
:math:`d_i = 0`, :math:`\alpha_i = 0`, :math:`a_i = l_i`: frame ``"link<i>"`` sits at the *end*
of link :math:`i` (so joint :math:`i+1` is at the origin of frame ``"link<i>"``, and the end
effector is frame ``"link<n>"``). Its planar Jacobian keeps the rows
:math:`[v_x, v_y, \omega_z]` of the spatial one.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from os import PathLike

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import least_squares, minimize

from ..errors import TaskError
from .base import data_file
from .dh import DHChain

__all__ = [
    "PlanarArm",
    "inverse_kinematics_planar",
    "load_planar4_scenario",
    "two_link_fk",
    "two_link_jacobian",
]

PLANAR_ROWS = [0, 1, 5]


def _two_link_q(q: ArrayLike) -> np.ndarray:
    q = np.array(q, dtype=float).reshape(-1)
    if q.size != 2 or not np.all(np.isfinite(q)):
        raise TaskError(
            f"two-link arm: q must be 2 finite joint angles, got {q}",
            hint="pass q = [q1, q2] in radians",
        )
    return q


def two_link_fk(q: ArrayLike, l1: float, l2: float) -> np.ndarray:
    r"""Homogeneous transform :math:`{}^0_2T` (3, 3) of the 2-link arm, thesis (3)-(5).

    Parameters
    ----------
    q : array_like, shape (2,)
        Joint angles :math:`q_1, q_2` (rad).
    l1, l2 : float
        Link lengths.

    Returns
    -------
    ndarray, shape (3, 3)
        Planar homogeneous transform; column 2 is the end-effector position
        :math:`[l_2 c_{12} + l_1 c_1,\ l_2 s_{12} + l_1 s_1,\ 1]^\top` (5).
    """
    q1, q2 = _two_link_q(q)
    c1, s1 = np.cos(q1), np.sin(q1)
    c12 = np.cos(q1) * np.cos(q2) - np.sin(q1) * np.sin(q2)
    s12 = np.sin(q1) * np.cos(q2) + np.cos(q1) * np.sin(q2)
    return np.array(
        [
            [c12, -s12, l2 * c12 + l1 * c1],
            [s12, c12, l2 * s12 + l1 * s1],
            [0.0, 0.0, 1.0],
        ]
    )


def two_link_jacobian(q: ArrayLike, l1: float, l2: float) -> np.ndarray:
    r"""Jacobian :math:`J(q)` (3, 2) of the 2-link arm, thesis (8)-(10).

    Rows :math:`[v_x, v_y, \omega]`: the position rows are the partial derivatives of (5),
    :math:`J_v` (8), and the rotation row is :math:`J_\omega = [1, 1]` (9).
    """
    q1, q2 = _two_link_q(q)
    c1, s1 = np.cos(q1), np.sin(q1)
    c12, s12 = np.cos(q1 + q2), np.sin(q1 + q2)
    return np.array(
        [
            [-l2 * s12 - l1 * s1, -l2 * s12],
            [l2 * c12 + l1 * c1, l2 * c12],
            [1.0, 1.0],
        ]
    )


def load_planar4_scenario(path: str | PathLike | None = None) -> dict:
    """The Appendix B scenario of ``data/planar4.json`` as a dict (degrees as stored there)."""
    path = data_file("planar4.json") if path is None else path
    with open(path, encoding="utf-8") as handle:
        return json.load(handle)


class PlanarArm(DHChain):
    r"""n-link planar revolute arm (standard DH, :math:`d = \alpha = \theta_{\text{offset}} = 0`).

    Frames are ``base``, ``link1``, ..., ``link<n>``; frame :math:`i` is at the distal end of
    link :math:`i`, the last one is the end effector. The end-effector absolute angle is
    :math:`\varphi = \sum_i q_i`.

    Parameters
    ----------
    lengths : sequence of float
        Link lengths :math:`a_1, \dots, a_n` (positive).
    name : str
        The robot's name.
    joint_limits : array_like, shape (n, 2), optional
        In radians; ``±inf`` where unlimited.
    """

    def __init__(
        self,
        lengths: Sequence[float],
        *,
        name: str = "planar_arm",
        joint_limits: ArrayLike | None = None,
        velocity_limits: ArrayLike | None = None,
        acceleration_limits: ArrayLike | None = None,
    ) -> None:
        lengths = np.array(lengths, dtype=float).reshape(-1)
        if lengths.size == 0 or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
            raise ValueError(f"{name}: link lengths must be positive finite numbers, got {lengths}")
        self.lengths = lengths
        rows = np.column_stack(
            [np.zeros_like(lengths), np.zeros_like(lengths), np.zeros_like(lengths), lengths]
        )
        super().__init__(
            rows,
            "standard",
            name=name,
            joint_limits=joint_limits,
            velocity_limits=velocity_limits,
            acceleration_limits=acceleration_limits,
        )

    @classmethod
    def from_scenario(cls, path: str | PathLike | None = None) -> PlanarArm:
        """The Appendix B 4-link arm (a = 0.5, 0.433, 0.35, 0.22 m) from ``data/planar4.json``.

        Joint limits are converted to radians; ``null`` entries become ``±inf``.
        """
        robot = load_planar4_scenario(path)["robot"]
        limits = np.array(
            [
                [
                    -np.inf if lo is None else np.deg2rad(lo),
                    np.inf if hi is None else np.deg2rad(hi),
                ]
                for lo, hi in robot["joint_limits_deg"]
            ]
        )
        return cls(robot["link_lengths"], name="planar4", joint_limits=limits)

    def planar_jacobian(
        self, q: ArrayLike, frame: int | str = -1, point: ArrayLike | None = None
    ) -> np.ndarray:
        r"""Planar Jacobian (3, n), rows :math:`[v_x, v_y, \omega_z]` of :meth:`jacobian`.

        For the 2-link arm this is (10).
        """
        return self.jacobian(q, frame, point)[PLANAR_ROWS]

    def planar_jacobian_dot(
        self, q: ArrayLike, qd: ArrayLike, frame: int | str = -1, point: ArrayLike | None = None
    ) -> np.ndarray:
        r"""Time derivative (3, n) of :meth:`planar_jacobian` along :math:`\dot q`."""
        return self.jacobian_dot(q, qd, frame, point)[PLANAR_ROWS]

    def joint_positions(self, q: ArrayLike) -> np.ndarray:
        r"""(n+1, 2) xy positions of the base, of joints 2..n and of the tip, for drawing.

        Row :math:`i` is the origin of frame :math:`i`; row :math:`i` for :math:`1 \le i < n`
        is the position of joint :math:`i+1`, the last row the end effector.
        """
        return self.frames(q)[:, :2, 3]

    def end_effector_angle(self, q: ArrayLike) -> float:
        r"""Absolute end-effector angle :math:`\varphi = \sum_i q_i` (rad)."""
        return float(np.sum(self.check_q(q)))


def _wrap(angle: ArrayLike) -> np.ndarray:
    return np.arctan2(np.sin(angle), np.cos(angle))


def inverse_kinematics_planar(
    arm: PlanarArm,
    position: ArrayLike,
    angle: float,
    q_guess: ArrayLike | None = None,
    *,
    priority: str = "position",
    tol: float = 1e-9,
    return_info: bool = False,
) -> np.ndarray | tuple[np.ndarray, dict]:
    r"""Joint angles that put the tip of ``arm`` at ``position`` with absolute angle ``angle``.

    Stage 1 solves :math:`\min_q \|p(q) - p_d\|^2 + \operatorname{wrap}(\textstyle\sum_i q_i -
    \varphi_d)^2` inside the joint limits (``scipy.optimize.least_squares``). If the pose is out
    of reach and ``priority="position"`` (default), stage 2 keeps the position exactly,
    :math:`p(q) = p_d`, and brings the angle as close as possible,
    :math:`\min_q 1 - \cos(\sum_i q_i - \varphi_d)` (SLSQP), i.e. a two-level hierarchy with
    position above orientation. ``priority="pose"`` returns the stage-1 compromise.

    Parameters
    ----------
    arm : PlanarArm
    position : array_like, shape (2,)
        Desired tip position :math:`p_d`.
    angle : float
        Desired absolute angle :math:`\varphi_d` (rad).
    q_guess : array_like, shape (n,), optional
        Starting point; moved inside the joint limits if needed. The solution is the local one
        nearest to it (elbow up/down follows the guess).
    priority : {"position", "pose"}
    tol : float
        Residual below which the pose counts as reached.
    return_info : bool
        Also return a dict with ``position_error`` (m), ``angle_error`` (rad) and ``reached``.

    Returns
    -------
    q : ndarray, shape (n,)
    info : dict, only if ``return_info``

    Notes
    -----
    For the Appendix B start pose, tip (1.2, 0.8) at 90 deg, joint 4 would have to be at
    (1.2, 0.58), 1.333 m from the base, but links 1-3 only reach 1.283 m: the pose is out of
    reach. With the position kept exactly the closest reachable angle is about 74 deg, so the
    orientation task starts with an error (as in the thesis's Figure 24a).
    """
    if priority not in ("position", "pose"):
        raise ValueError(f"priority must be 'position' or 'pose', got {priority!r}")
    target = np.array(position, dtype=float).reshape(-1)
    if target.size != 2 or not np.all(np.isfinite(target)):
        raise TaskError(f"{arm.name}: position must be 2 finite coordinates, got {target}")
    if not np.isfinite(angle):
        raise TaskError(f"{arm.name}: angle must be finite (radians), got {angle}")
    lower, upper = arm.joint_limits[:, 0], arm.joint_limits[:, 1]
    if q_guess is None:
        q_guess = np.full(arm.n, 0.3)
    q0 = arm.check_q(q_guess)
    margin = 1e-6
    q0 = np.clip(
        q0,
        np.where(np.isfinite(lower), lower + margin, -np.inf),
        np.where(np.isfinite(upper), upper - margin, np.inf),
    )

    def position_error(q: ArrayLike) -> np.ndarray:
        return arm.frames(q)[-1, :2, 3] - target

    def pose_residual(q: ArrayLike) -> np.ndarray:
        return np.append(position_error(q), _wrap(np.sum(q) - angle))

    def pose_jacobian(q: ArrayLike) -> np.ndarray:
        return np.vstack([arm.planar_jacobian(q)[:2], np.ones(arm.n)])

    stage1 = least_squares(
        pose_residual,
        q0,
        jac=pose_jacobian,
        bounds=(lower, upper),
        xtol=1e-15,
        ftol=1e-15,
        gtol=1e-15,
        max_nfev=2000,
    )
    q = stage1.x
    if np.linalg.norm(pose_residual(q)) > tol and priority == "position":
        bounds = [
            (None if np.isinf(lo) else lo, None if np.isinf(hi) else hi)
            for lo, hi in zip(lower, upper, strict=True)
        ]
        # The position solve first, so SLSQP starts on (or near) the constraint manifold.
        on_target = least_squares(
            position_error,
            q,
            jac=lambda x: arm.planar_jacobian(x)[:2],
            bounds=(lower, upper),
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
        )
        stage2 = minimize(
            lambda x: 1.0 - np.cos(np.sum(x) - angle),
            on_target.x,
            jac=lambda x: np.full(arm.n, np.sin(np.sum(x) - angle)),
            method="SLSQP",
            bounds=bounds,
            constraints=[
                {"type": "eq", "fun": position_error, "jac": lambda x: arm.planar_jacobian(x)[:2]}
            ],
            options={"ftol": 1e-14, "maxiter": 500},
        )
        q = stage2.x
    q = np.clip(q, lower, upper)
    if not return_info:
        return q
    info = {
        "position_error": float(np.linalg.norm(position_error(q))),
        "angle_error": float(abs(_wrap(np.sum(q) - angle))),
    }
    info["reached"] = info["position_error"] <= max(tol, 1e-8) and info["angle_error"] <= max(
        tol, 1e-8
    )
    return q, info
