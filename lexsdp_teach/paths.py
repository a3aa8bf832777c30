r"""Uniformly accelerated reference paths through n points (thesis Appendix B).

The path visits :math:`p_0, p_1, \dots, p_{N-1}` along straight segments. On segment
:math:`k` of length :math:`L_k = \|p_{k+1} - p_k\|` and unit direction :math:`u_k` the distance
travelled :math:`s(\tau)` follows a trapezoidal velocity profile: accelerate at
:math:`a_{\max}`, cruise at :math:`v_{\max}`, decelerate at :math:`a_{\max}`:

.. math::

    t_a = \frac{v_{\max}}{a_{\max}}, \qquad
    T_k = \frac{L_k}{v_{\max}} + \frac{v_{\max}}{a_{\max}} \quad
    \text{if } L_k \ge \frac{v_{\max}^2}{a_{\max}} \text{ (trapezoid)},

    t_a = \sqrt{L_k / a_{\max}}, \qquad T_k = 2\sqrt{L_k / a_{\max}}, \qquad
    v_{\text{peak}} = \sqrt{L_k a_{\max}} < v_{\max} \quad \text{otherwise (triangle)}.

Then :math:`p = p_k + s\,u_k`, :math:`\dot p = \dot s\,u_k`, :math:`\ddot p = \ddot s\,u_k`.

Choice: **every segment starts and ends at rest**. A straight-line path has a corner at each
intermediate point, and stopping there is the only way to follow the corner exactly with
bounded acceleration; it also makes each segment independent (the thesis does not say how its
generator blends segments). Before :math:`t = 0` and after the end the path holds its end
points at rest.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .errors import TaskError

__all__ = ["TrapezoidalPath"]


def _positive(value: ArrayLike, what: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{what} must be a number, got {value!r}") from exc
    if not np.isfinite(value) or value <= 0:
        raise TaskError(
            f"{what} = {value} must be positive and finite",
            hint=f"give {what} > 0 in path units per second (squared for a_max)",
        )
    return value


class TrapezoidalPath:
    r"""Rest-to-rest trapezoidal-velocity motion through ``points`` (module docstring).

    Parameters
    ----------
    points : array_like, shape (N, d), N >= 2
        Way points (a 1-D array is read as N points on a line, d = 1).
    v_max : float
        Maximum speed :math:`v_{\max} > 0` along the path.
    a_max : float
        Maximum acceleration :math:`a_{\max} > 0` along the path.

    Attributes
    ----------
    points : ndarray, shape (N, d)
    lengths : ndarray, shape (N-1,)
        :math:`L_k`.
    segment_durations : ndarray, shape (N-1,)
        :math:`T_k`.
    segment_starts : ndarray, shape (N,)
        Time at which the path reaches each point (0 first, :attr:`duration` last).
    duration : float
        :math:`\sum_k T_k`.
    """

    def __init__(self, points: ArrayLike, v_max: float, a_max: float) -> None:
        try:
            points = np.array(points, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TaskError(f"path points are not numeric ({exc})") from exc
        if points.ndim == 1:
            points = points[:, None]
        if points.ndim != 2 or points.shape[0] < 2 or points.shape[1] == 0:
            raise TaskError(
                f"a path needs at least two points, given as an (N, d) array; got shape "
                f"{points.shape}",
                hint="pass e.g. [[1.2, 0.8], [1.2, -0.5]]",
            )
        if not np.all(np.isfinite(points)):
            raise TaskError("path points contain NaN or inf", hint="give finite coordinates")
        self.points = points
        self.v_max = _positive(v_max, "v_max")
        self.a_max = _positive(a_max, "a_max")
        steps = np.diff(points, axis=0)
        # scaled by the largest coordinate first: the square of a step of 1e-160 underflows,
        # and its direction would come out longer than 1
        big = np.max(np.abs(steps), axis=1, keepdims=True)
        unit_steps = np.divide(steps, big, out=np.zeros_like(steps), where=big > 0)
        unit_lengths = np.linalg.norm(unit_steps, axis=1)
        self.lengths = big[:, 0] * unit_lengths
        self.directions = np.divide(
            unit_steps,
            unit_lengths[:, None],
            out=np.zeros_like(steps),
            where=self.lengths[:, None] > 0,
        )
        cruise = self.lengths >= self.v_max**2 / self.a_max
        self.peak_speeds = np.where(cruise, self.v_max, np.sqrt(self.lengths * self.a_max))
        self.accel_times = self.peak_speeds / self.a_max
        self.segment_durations = np.where(
            cruise, self.lengths / self.v_max + self.v_max / self.a_max, 2.0 * self.accel_times
        )
        self.segment_starts = np.concatenate([[0.0], np.cumsum(self.segment_durations)])
        self.duration = float(self.segment_starts[-1])

    @property
    def dimension(self) -> int:
        """Number of coordinates d of each point."""
        return self.points.shape[1]

    def __repr__(self) -> str:
        return (
            f"TrapezoidalPath({len(self.points)} points, v_max={self.v_max}, "
            f"a_max={self.a_max}, duration={self.duration:.4g} s)"
        )

    def _segment_profile(
        self, k: np.ndarray, tau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Distance, speed and acceleration along segment(s) ``k`` at local time(s) ``tau``."""
        a, t_a = self.a_max, self.accel_times[k]
        v_peak, total, length = self.peak_speeds[k], self.segment_durations[k], self.lengths[k]
        tau = np.clip(tau, 0.0, total)
        remaining = total - tau
        speeding_up = tau < t_a
        slowing_down = remaining < t_a
        distance = np.where(
            speeding_up,
            0.5 * a * tau**2,
            np.where(
                slowing_down,
                length - 0.5 * a * remaining**2,
                0.5 * a * t_a**2 + v_peak * (tau - t_a),
            ),
        )
        speed = np.where(speeding_up, a * tau, np.where(slowing_down, a * remaining, v_peak))
        accel = np.where(speeding_up, a, np.where(slowing_down, -a, 0.0))
        ended = tau >= total
        return distance, np.where(ended, 0.0, speed), np.where(ended, 0.0, accel)

    def sample(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""Reference position, velocity and acceleration at time(s) ``t``.

        Parameters
        ----------
        t : float or array_like, shape (m,)
            Times in seconds; outside :math:`[0, T]` the end points are held at rest.

        Returns
        -------
        p, v, a : ndarray, shape (d,) for scalar t, (m, d) for an array
        """
        times = np.array(t, dtype=float)
        if np.any(np.isnan(times)):
            raise TaskError("path sample time is NaN", hint="pass finite times in seconds")
        scalar = times.ndim == 0
        times = np.atleast_1d(times)
        segment = np.clip(
            np.searchsorted(self.segment_starts, times, side="right") - 1, 0, len(self.lengths) - 1
        )
        tau = times - self.segment_starts[segment]
        distance, speed, accel = self._segment_profile(segment, tau)
        direction = self.directions[segment]
        position = self.points[segment] + distance[:, None] * direction
        velocity = speed[:, None] * direction
        acceleration = accel[:, None] * direction
        before = times < 0
        position[before] = self.points[0]
        velocity[before] = 0.0
        acceleration[before] = 0.0
        if scalar:
            return position[0], velocity[0], acceleration[0]
        return position, velocity, acceleration

    def sample_grid(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        r"""Sample on the grid :math:`t_k = k\,\delta t`, :math:`k = 0 \dots K`.

        :math:`K = \lceil T/\delta t \rceil`, so the last sample is at (or just after) the end.

        Returns
        -------
        t : ndarray, shape (K+1,)
        p, v, a : ndarray, shape (K+1, d)
        """
        dt = _positive(dt, "dt")
        steps = int(np.ceil(self.duration / dt - 1e-9))
        times = np.arange(steps + 1) * dt
        position, velocity, acceleration = self.sample(times)
        return times, position, velocity, acceleration
