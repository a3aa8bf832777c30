r"""Obstacle avoidance: one guarded point (thesis (87)-(89)) or every link segment.

An obstacle is a sphere (centre with 3 coordinates) or a vertical cylinder (2 coordinates:
only :math:`x, y` count, an infinite pole; the planar obstacle of Appendix B or the top view of
Figure 8). With :math:`p(q)` a robot point and :math:`e_o = p - c`,

.. math::

    \sigma_o = d_{min}^2 - \|e_o\|^2 \le 0, \qquad J_o = -2 e_o^\top J_p, \qquad
    \dot J_o = -2(\dot p^\top J_p + e_o^\top \dot J_p),

and the Gronwall rule of :mod:`.base` makes it the inequality
:math:`J_o\ddot q \le -\dot J_o\dot q - (\lambda_1+\lambda_2)J_o\dot q -
\lambda_1\lambda_2\sigma_o`.

Erratum (88): the thesis prints :math:`J_o = -2 e_o^\top J_{uam}\dot q`; the :math:`\dot q` does
not belong to a Jacobian (:math:`-2e_o^\top J_{uam}\dot q` is :math:`\dot\sigma_o`, a scalar).
Certain: the printed expression is a scalar, not a row.

Erratum (89): the thesis prints :math:`+\lambda_1\lambda_2\sigma_o`; Gronwall twice on
:math:`\sigma_o \le 0` gives :math:`-\lambda_1\lambda_2\sigma_o`. With the printed sign a point
inside the safety region would be allowed further in (``tests/test_robot_tasks.py`` drives a
point at the obstacle under both signs). Certain.

One point is not the robot
--------------------------
The thesis guards one point (joint 4 of the 4-link arm in its code, the platform centre of the
UAM). The rest of the robot may then pass through the obstacle: in the 4-link simulations the
tip and the last link do. :class:`LinkObstacleAvoidance` guards every link segment
:math:`[a(q), b(q)]` by its point closest to the centre,

.. math::

    s^* = \operatorname{clip}\Big(\frac{(c - a)^\top u}{u^\top u}, 0, 1\Big), \quad u = b - a,
    \qquad p = a + s^* u,

one row per link. Since :math:`s^*` minimises the distance, its own variation does not change
:math:`\|e_o\|^2` to first order (zero derivative inside, constant at the clipped ends), so
:math:`J_o = -2e_o^\top J_p` with :math:`J_p = (1 - s^*)J_a + s^* J_b`, the Jacobian of the link's
material point at :math:`s^*`. Its derivative does see :math:`\dot s^*`:
:math:`\dot J_p = (1-s^*)\dot J_a + s^*\dot J_b + \dot s^*(J_b - J_a)` and
:math:`\dot e_o = J_p\dot q + \dot s^* u`, with
:math:`\dot s^* = \big(-\dot a^\top u + (c - a)^\top\dot u - 2 s^* u^\top\dot u\big)/u^\top u`
inside and 0 at a clipped end.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Real
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ..errors import TaskError
from ..robots.base import Robot
from ..state import State
from .base import RobotTask

__all__ = [
    "PointObstacleAvoidance",
    "LinkObstacleAvoidance",
    "segment_distance",
    "segment_distances",
    "link_segments",
    "check_obstacle",
]

Frame = int | str


def check_obstacle(center: ArrayLike, d_min: float, name: str) -> tuple[np.ndarray, float]:
    """Validated obstacle centre (2 or 3 coordinates) and positive distance ``d_min``."""
    center = np.asarray(center, dtype=float).reshape(-1)
    if center.size not in (2, 3) or not np.all(np.isfinite(center)):
        raise TaskError(
            f"center must have 2 (cylinder) or 3 (sphere) finite coordinates, got {center}",
            task=name,
        )
    if (
        isinstance(d_min, bool)
        or not isinstance(d_min, Real)
        or not np.isfinite(d_min)
        or d_min <= 0
    ):
        raise TaskError(
            f"d_min must be a positive distance, got {d_min!r}",
            task=name,
            hint="d_min = obstacle radius + robot radius (+ safety margin)",
        )
    return center, float(d_min)


def segment_distance(a: ArrayLike, b: ArrayLike, center: ArrayLike) -> tuple[float, float]:
    r"""Distance from ``center`` to the segment :math:`[a, b]` and the closest parameter.

    Parameters
    ----------
    a, b, center : array_like, shape (d,)
        Segment ends and the point, in the same :math:`d` coordinates (2 for a cylinder seen
        from above, 3 for a sphere).

    Returns
    -------
    distance : float
        :math:`\min_{s\in[0,1]} \|a + s(b - a) - c\|`.
    s : float
        The minimiser :math:`s^*` (0 for a segment of zero length).
    """
    a, b, center = (np.asarray(v, dtype=float) for v in (a, b, center))
    u = b - a
    uu = float(u @ u)
    s = 0.0 if uu == 0.0 else min(max(float((center - a) @ u) / uu, 0.0), 1.0)
    return float(np.linalg.norm(a + s * u - center)), s


def segment_distances(a: np.ndarray, b: np.ndarray, center: np.ndarray) -> np.ndarray:
    r"""Distances from ``center`` to many segments :math:`[a_i, b_i]` at once, shape (m,).

    The vectorised form of :func:`segment_distance`; ``a``, ``b`` have shape (m, d).
    """
    u = b - a
    uu = np.einsum("ij,ij->i", u, u)
    along = np.einsum("ij,ij->i", center - a, u)
    s = np.minimum(np.maximum(np.divide(along, uu, out=np.zeros_like(uu), where=uu > 0), 0.0), 1.0)
    gap = a + s[:, None] * u - center
    return np.sqrt(np.einsum("ij,ij->i", gap, gap))


def link_segments(robot: Robot) -> tuple[tuple[Frame, Frame], ...]:
    """The robot's links as segments between consecutive frame origins, shape (links, 2).

    Uses ``robot.link_frames`` if the robot defines it, else every pair of consecutive
    recorded frames (a planar arm: base-link1, ..., link3-link4).
    """
    frames = getattr(robot, "link_frames", None) or robot.frame_names
    return tuple(zip(frames[:-1], frames[1:], strict=True))


class PointObstacleAvoidance(RobotTask):
    r"""Keep one robot point :math:`d_{min}` away from an obstacle, (87)-(89).

    Parameters
    ----------
    center : array_like, shape (2,) or (3,)
        Obstacle centre :math:`c` (2 entries: vertical cylinder; 3: sphere).
    d_min : float
        :math:`d_{min} > 0`: :math:`r_{uam} + r_{obs}` (thesis 4.1.1) for a robot footprint,
        or obstacle radius plus a safety margin for a point.
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)`.
    frame, point
        The guarded point: ``point`` (3,) in ``frame`` (default the frame's origin).
    name, jdot
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    One row, :math:`J_o` of shape (1, n). Records ``"value"`` (:math:`\sigma_o`),
    ``"distance"`` (:math:`\|e_o\|`) and ``"clearance"`` (:math:`\|e_o\| - d_{min}`).
    """

    kind = "inequality"

    def __init__(
        self,
        center: ArrayLike,
        d_min: float,
        *,
        poles: Sequence,
        frame: Frame = -1,
        point: ArrayLike | None = None,
        name: str = "obstacle",
        jdot: str = "analytic",
    ) -> None:
        self.center, self.d_min = check_obstacle(center, d_min, name)
        self.frame = frame
        self.point = None if point is None else tuple(np.asarray(point, dtype=float).ravel())
        super().__init__(name, poles=poles, jdot=jdot)

    def _offset(self, state: State) -> np.ndarray:
        return state.memo(
            ("obstacle", self),
            lambda: state.position(self.frame, self.point)[: self.center.size] - self.center,
        )

    def value(self, state: State) -> np.ndarray:
        r""":math:`\sigma_o = d_{min}^2 - \|e_o\|^2`, shape (1,)."""
        e = self._offset(state)
        return np.array([self.d_min**2 - e @ e])

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`J_o = -2 e_o^\top J_p`, shape (1, n)."""
        J_p = state.jacobian(self.frame, self.point)[: self.center.size]
        return (-2.0 * self._offset(state) @ J_p)[None, :]

    def jacobian_dot(self, state: State) -> np.ndarray:
        r""":math:`\dot J_o = -2(\dot p^\top J_p + e_o^\top\dot J_p)`, shape (1, n)."""
        dims = self.center.size
        J_p = state.jacobian(self.frame, self.point)[:dims]
        Jd_p = state.jacobian_dot(self.frame, self.point)[:dims]
        return (-2.0 * ((J_p @ state.qd) @ J_p + self._offset(state) @ Jd_p))[None, :]

    def drift(self, state: State) -> np.ndarray:
        r""":math:`\dot J_o\dot q = -2(\dot p^\top\dot p + e_o^\top\dot J_p\dot q)`, shape (1,)."""
        dims = self.center.size
        p_dot = state.velocity(self.frame, self.point)[:dims]
        drift_p = state.drift(self.frame, self.point)[:dims]
        return np.array([-2.0 * (p_dot @ p_dot + self._offset(state) @ drift_p)])

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """``"distance"`` and ``"clearance"`` (m)."""
        e = self._offset(state)
        distance = math.sqrt(e @ e)
        return {"distance": distance, "clearance": distance - self.d_min}


class _ClosestPoint(NamedTuple):
    """A link's point closest to the obstacle centre, and what its derivatives need."""

    frame_a: Frame
    frame_b: Frame
    a: np.ndarray
    u: np.ndarray  # b - a
    uu: float
    s: float  # s*
    inside: bool  # 0 < s* < 1: s* moves with the robot (0 at a clipped end)
    e: np.ndarray  # e_o = p - c


class LinkObstacleAvoidance(RobotTask):
    r"""Keep every link segment :math:`d_{min}` away from an obstacle: one row per link.

    Parameters
    ----------
    center : array_like, shape (2,) or (3,)
        Obstacle centre (2 entries: vertical cylinder; 3: sphere).
    d_min : float
        Obstacle radius plus the safety margin (and the link's own radius, if any).
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)`.
    links : sequence of (frame, frame), optional
        Each link as the segment between the origins of two frames (default
        :func:`link_segments` of the robot, at the first build).
    name, jdot
        See :class:`~lexsdp_teach.robot_tasks.base.RobotTask`.

    Notes
    -----
    Rows as the module docstring. Records ``"value"`` (:math:`\sigma_o` per link),
    ``"distance"`` (per link, (links,)), ``"clearance"`` (the smallest over the links, m) and
    ``"closest"`` (:math:`s^*` per link).
    """

    kind = "inequality"

    def __init__(
        self,
        center: ArrayLike,
        d_min: float,
        *,
        poles: Sequence,
        links: Sequence[tuple[Frame, Frame]] | None = None,
        name: str = "obstacle",
        jdot: str = "analytic",
    ) -> None:
        self.center, self.d_min = check_obstacle(center, d_min, name)
        self.links = None if links is None else tuple(tuple(pair) for pair in links)
        super().__init__(name, poles=poles, jdot=jdot)

    def _geometry(self, state: State) -> list[_ClosestPoint]:
        return state.memo(("links", self), lambda: self._closest_points(state))

    def _closest_points(self, state: State) -> list[_ClosestPoint]:
        if self.links is None:
            self.links = link_segments(state.robot)
        dims = self.center.size
        rows = []
        for frame_a, frame_b in self.links:
            a = state.position(frame_a)[:dims]
            b = state.position(frame_b)[:dims]
            _, s = segment_distance(a, b, self.center)
            u = b - a
            e = a + s * u - self.center
            rows.append(_ClosestPoint(frame_a, frame_b, a, u, float(u @ u), s, 0.0 < s < 1.0, e))
        return rows

    def value(self, state: State) -> np.ndarray:
        r""":math:`\sigma_o = d_{min}^2 - \|e_o\|^2` per link, shape (links,)."""
        return np.array([self.d_min**2 - p.e @ p.e for p in self._geometry(state)])

    def jacobian(self, state: State) -> np.ndarray:
        r""":math:`-2 e_o^\top ((1 - s^*)J_a + s^* J_b)` per link, shape (links, n)."""
        dims = self.center.size
        rows = []
        for p in self._geometry(state):
            J_a, J_b = state.jacobian(p.frame_a)[:dims], state.jacobian(p.frame_b)[:dims]
            rows.append(-2.0 * p.e @ ((1.0 - p.s) * J_a + p.s * J_b))
        return np.array(rows)

    def jacobian_dot(self, state: State) -> np.ndarray:
        r""":math:`-2(\dot e_o^\top J_p + e_o^\top\dot J_p)` per link (module docstring)."""
        dims = self.center.size
        qd = state.qd
        rows = []
        for p in self._geometry(state):
            s, u = p.s, p.u
            J_a, J_b = state.jacobian(p.frame_a)[:dims], state.jacobian(p.frame_b)[:dims]
            Jd_a = state.jacobian_dot(p.frame_a)[:dims]
            Jd_b = state.jacobian_dot(p.frame_b)[:dims]
            J_p = (1.0 - s) * J_a + s * J_b
            Jd_p = (1.0 - s) * Jd_a + s * Jd_b
            s_dot = 0.0
            if p.inside:
                a_dot, u_dot = J_a @ qd, (J_b - J_a) @ qd
                s_dot = (-(a_dot @ u) + (self.center - p.a) @ u_dot - 2.0 * s * (u @ u_dot)) / p.uu
                Jd_p = Jd_p + s_dot * (J_b - J_a)
            e_dot = J_p @ qd + s_dot * u
            rows.append(-2.0 * (e_dot @ J_p + p.e @ Jd_p))
        return np.array(rows)

    def drift(self, state: State) -> np.ndarray:
        r""":math:`-2(\dot e_o^\top J_p\dot q + e_o^\top\dot J_p\dot q)` per link, (links,)."""
        dims = self.center.size
        rows = []
        for p in self._geometry(state):
            s, u = p.s, p.u
            v_a, v_b = state.velocity(p.frame_a)[:dims], state.velocity(p.frame_b)[:dims]
            d_a, d_b = state.drift(p.frame_a)[:dims], state.drift(p.frame_b)[:dims]
            p_dot = (1.0 - s) * v_a + s * v_b
            drift_p = (1.0 - s) * d_a + s * d_b
            s_dot = 0.0
            if p.inside:
                u_dot = v_b - v_a
                s_dot = (-(v_a @ u) + (self.center - p.a) @ u_dot - 2.0 * s * (u @ u_dot)) / p.uu
                drift_p = drift_p + s_dot * u_dot
            e_dot = p_dot + s_dot * u
            rows.append(-2.0 * (e_dot @ p_dot + p.e @ drift_p))
        return np.array(rows)

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """``"distance"`` per link, the smallest ``"clearance"`` and ``"closest"`` (:math:`s^*`)."""
        geometry = self._geometry(state)
        distance = np.array([np.linalg.norm(p.e) for p in geometry])
        return {
            "distance": distance,
            "clearance": float(distance.min()) - self.d_min,
            "closest": np.array([p.s for p in geometry]),
        }
