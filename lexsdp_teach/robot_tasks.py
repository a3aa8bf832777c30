r"""Robot tasks: functions of the robot's state :math:`(q, \dot q)` that build a :class:`Task`.

Every task of the course lives in the acceleration domain (thesis 2.5.2): the unknown is
:math:`x = \ddot q \in \mathbb{R}^n` and a task is a row block :math:`J \ddot q = b`
(equality) or :math:`J \ddot q \le b` (inequality). Each function below takes the robot, the
state and the task's data, and returns the :class:`~lexsdp_teach.tasks.Task`.

Equality tasks: the CLIK law (61)
---------------------------------
For a task function :math:`\sigma(q) \in \mathbb{R}^r` with Jacobian
:math:`J = \partial\sigma/\partial q`, :math:`\dot\sigma = J\dot q` and
:math:`\ddot\sigma = \dot J \dot q + J \ddot q` (59). Imposing on the error
:math:`e = \sigma_d - \sigma` (48) the second-order dynamics
:math:`\ddot e + K_D \dot e + K_P e = 0` (54), with :math:`K_D = \Lambda_1 + \Lambda_2`,
:math:`K_P = \Lambda_1\Lambda_2` (57) from two poles :math:`-\lambda_1, -\lambda_2 < 0` per row,
gives the equality task

.. math::

    J \ddot q = \ddot\sigma_d - \dot J \dot q + K_D(\dot\sigma_d - J\dot q)
                + K_P(\sigma_d - \sigma). \qquad (61)

Inequality tasks: Gronwall twice
--------------------------------
For :math:`\sigma(q) \le 0`, Gronwall's inequality says :math:`\sigma \le 0` is kept if
:math:`g = \dot\sigma + \lambda_1\sigma \le 0` is kept, which is kept if
:math:`\dot g + \lambda_2 g \le 0`, i.e.
:math:`\ddot\sigma + (\lambda_1+\lambda_2)\dot\sigma + \lambda_1\lambda_2\sigma \le 0`, so

.. math::

    J \ddot q \le -\dot J \dot q - (\lambda_1+\lambda_2) J\dot q - \lambda_1\lambda_2\sigma.

A violated constraint (:math:`\sigma > 0`) makes the right-hand side push back with
:math:`-\lambda_1\lambda_2\sigma < 0`. Joint limits (92)-(93) and velocity limits (94) are this
rule with :math:`J = \pm I`; the obstacle (89) and the thesis's CoG form (104) print the
opposite sign of the :math:`\lambda_1\lambda_2\sigma` term (see their errata).

:math:`\dot J \dot q`
---------------------
By default :math:`\dot J` is analytic (from the robot's ``jacobian_dot``). Passing the task
Jacobian of the previous sample as ``J_prev`` (and ``dt``) uses instead the finite difference
(65), :math:`\dot J_k \approx (J_k - J_{k-1})/\delta t`. Each function can also return, with
``return_info=True``, a dict with the task value ``"value"`` (:math:`\sigma`), the error
``"error"`` (equalities) and ``"J"``, the task Jacobian to pass as ``J_prev`` next sample.

Errata found on the way (details in each function)
--------------------------------------------------
* (88): :math:`J_o = -2e_o^\top J_{uam}\dot q` carries a stray :math:`\dot q`
  (:func:`obstacle_avoidance`).
* (89): :math:`+\lambda_1\lambda_2\sigma_o` must be :math:`-\lambda_1\lambda_2\sigma_o`
  (:func:`obstacle_avoidance`).
* (102): the left-hand side is printed :math:`\ddot\sigma_p`; it is the task's right-hand side
  :math:`\widetilde{\ddot\sigma}_p`, and the text uses :math:`\sigma_p^d` both for the platform
  target and for the end-effector target it is offset from (:func:`platform_pose_tracking`).
* (103)-(104): one symbol for two Jacobians, a stray :math:`\dot q`, the sign of
  :math:`\lambda_1\lambda_2\sigma_{cog}`, and a squared form whose Jacobian vanishes at its
  goal (:func:`cog_alignment`).

(91)-(94) are right (only the lower bounds are printed; the upper ones follow the same way).

Columns
-------
``columns`` restricts which joints a task may *use*: the other columns of :math:`J` are set to
zero (the UAM split (101)-(102)). The right-hand side still uses the full :math:`J\dot q`
and :math:`\dot J\dot q`, because they are the task's actual velocity and drift.
"""

from __future__ import annotations

from numbers import Real

import numpy as np

from .clik import check_vector, jacobian_dot_fd, reference_acceleration
from .errors import TaskError
from .rotations import rpy, rpy_rate_matrix, rpy_to_matrix, so3_log
from .tasks import Task

__all__ = [
    "gains",
    "obstacle_avoidance",
    "joint_position_limits",
    "joint_velocity_limits",
    "acceleration_bounds",
    "acceleration_minimization",
    "position_tracking",
    "orientation_tracking",
    "pose_tracking",
    "platform_pose_tracking",
    "platform_target_from_ee",
    "arm_pose_tracking",
    "cog_alignment",
    "planar_position_tracking",
    "planar_orientation_tracking",
    "planar_angle",
    "wrap_angle",
]


# ---------------------------------------------------------------------------- helpers
def wrap_angle(angle):
    r"""Wrap angles to :math:`(-\pi, \pi]`; works on scalars and arrays."""
    wrapped = np.mod(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    wrapped = np.where(wrapped == -np.pi, np.pi, wrapped)
    return wrapped if wrapped.ndim else float(wrapped)


def gains(poles, rows: int = 1, *, name: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    r"""CLIK gains from two poles per row, (57).

    :math:`K_D = \lambda_1 + \lambda_2`, :math:`K_P = \lambda_1 \lambda_2`, computed by
    :func:`lexsdp_teach.clik.gains_from_poles` (which rejects non-positive poles).

    Parameters
    ----------
    poles
        ``(lambda_1, lambda_2)``, each a positive scalar or an array of shape ``(rows,)``
        (the poles of the closed loop are :math:`-\lambda_1, -\lambda_2`).
    rows
        Task dimension :math:`r`.
    name
        Task name for error messages.

    Returns
    -------
    k_d, k_p : ndarray, shape (rows,)
        Diagonals of :math:`K_D` and :math:`K_P`.
    """
    from .clik import gains_from_poles

    try:
        lambda_1, lambda_2 = poles
    except (TypeError, ValueError) as exc:
        raise TaskError(
            f"poles must be a pair (lambda_1, lambda_2), got {poles!r}",
            task=name,
            hint="e.g. poles=(2.5, 2.5) for a double pole at -2.5",
        ) from exc
    k_d, k_p = gains_from_poles(lambda_1, lambda_2)
    k_d = np.diag(k_d) if np.ndim(k_d) == 2 else np.asarray(k_d, dtype=float)
    k_p = np.diag(k_p) if np.ndim(k_p) == 2 else np.asarray(k_p, dtype=float)
    try:
        return (np.broadcast_to(k_d, (rows,)).astype(float),
                np.broadcast_to(k_p, (rows,)).astype(float))
    except ValueError as exc:
        raise TaskError(
            f"poles give {k_d.size} gains but the task has {rows} rows",
            task=name,
            hint="give scalar poles or one pole per task row",
        ) from exc


def _single_gain(pole, rows: int, name: str) -> np.ndarray:
    if isinstance(pole, (tuple, list)) and len(pole) == 1:
        pole = pole[0]
    try:
        value = np.broadcast_to(np.asarray(pole, dtype=float), (rows,)).copy()
    except (TypeError, ValueError) as exc:
        raise TaskError(
            f"pole must be a positive scalar or {rows} values, got {pole!r}", task=name
        ) from exc
    if not np.all(np.isfinite(value)) or np.any(value <= 0):
        raise TaskError(
            f"pole lambda_1 must be positive, got {value}",
            task=name,
            hint="the closed-loop pole is at -lambda_1; choose lambda_1 > 0",
        )
    return value


def _vector(value, size: int, what: str, name: str) -> np.ndarray:
    """A reference of ``size`` numbers (``None`` means zeros), validated by :mod:`.clik`."""
    if value is None:
        return np.zeros(size)
    return check_vector(np.ravel(np.asarray(value, dtype=object)), size, what, task=name)


def _state(robot, q, qd):
    return robot.check_q(q), robot.check_qd(qd)


def _column_mask(columns, n: int, name: str) -> np.ndarray | None:
    if columns is None:
        return None
    mask = np.zeros(n, dtype=bool)
    columns = np.asarray(columns)
    if columns.dtype == bool:
        if columns.size != n:
            raise TaskError(f"columns mask has {columns.size} entries, expected {n}", task=name)
        return columns.reshape(-1).copy()
    try:
        mask[columns.astype(int)] = True
    except IndexError as exc:
        raise TaskError(
            f"columns {columns.tolist()} are not all joint indices in [0, {n - 1}]", task=name
        ) from exc
    return mask


def _jdot(J, J_prev, dt, analytic, name):
    r"""Return :math:`\dot J`: analytic (a callable) or, given ``J_prev``, by (65)."""
    if J_prev is None:
        return analytic()
    if dt is None:
        raise TaskError(
            "the finite-difference J-dot (65) needs the sampling time",
            task=name,
            hint="pass dt= together with J_prev",
        )
    J_prev = np.asarray(J_prev, dtype=float)
    if J_prev.shape != J.shape:
        raise TaskError(
            f"J_prev has shape {J_prev.shape} but the task Jacobian has shape {J.shape}",
            task=name,
            hint="pass the 'J' of the previous sample's info dict",
        )
    return jacobian_dot_fd(J, J_prev, dt)


def _finish(kind, name, J, rhs, priority, mask, return_info, info, weight=None):
    J_full = J
    if mask is not None:
        J = J.copy()
        J[:, ~mask] = 0.0
    build = Task.equality if kind == "equality" else Task.inequality
    task = build(name, J, rhs, priority=priority, weight=weight)
    if return_info:
        info["J"] = J_full
        return task, info
    return task


def _clik_rhs(J, J_dot, qd, sigma, error, k_d, k_p, vel_d, acc_d):
    r"""Right-hand side (61), by :func:`lexsdp_teach.clik.reference_acceleration`.

    The error enters as :math:`\sigma_d = \sigma + e`, so that wrapped angle errors stay
    wrapped.
    """
    return reference_acceleration(J, J_dot, qd, sigma, sigma + error, vel_d, acc_d, k_d, k_p)


def _gronwall_rhs(J, J_dot, qd, sigma, k_d, k_p):
    r"""Right-hand side of the Gronwall inequality (module docstring), shape (r,).

    :math:`J\ddot q \le -\dot J\dot q - (\lambda_1+\lambda_2)J\dot q
    - \lambda_1\lambda_2\sigma`.
    """
    return -J_dot @ qd - k_d * (J @ qd) - k_p * sigma


# ---------------------------------------------------------------------------- obstacle
def obstacle_avoidance(
    robot,
    q,
    qd,
    *,
    center,
    d_min: float,
    poles,
    frame=-1,
    point=None,
    priority: int = 1,
    name: str = "obstacle",
    J_prev=None,
    dt: float | None = None,
    return_info: bool = False,
):
    r"""Keep a point of the robot at least :math:`d_{min}` from an obstacle, (87)-(89).

    With :math:`p(q)` the point (``frame``, ``point``), :math:`c` the obstacle centre and
    :math:`e_o = p - c`:

    .. math::

        \sigma_o = d_{min}^2 - \|e_o\|^2 \le 0, \qquad
        J_o = -2 e_o^\top J_p \in \mathbb{R}^{1\times n}, \qquad
        \dot J_o = -2(\dot p^\top J_p + e_o^\top \dot J_p), \quad \dot p = J_p \dot q,

    .. math::

        J_o \ddot q \le -\dot J_o \dot q - (\lambda_1+\lambda_2) J_o\dot q
        - \lambda_1\lambda_2 \sigma_o .

    :math:`J_p` is the (3, n) linear-velocity block of the geometric Jacobian. A ``center``
    with 2 entries is a vertical cylinder (an infinite pole; only :math:`x, y` count, rows
    0-1 of :math:`J_p`): the planar obstacle of Appendix B, or the top view of Figure 8. With 3
    entries it is a sphere. :math:`d_{min} = r_{uam} + r_{obs}` (thesis 4.1.1) for a robot
    footprint, or obstacle radius plus a safety margin for a point.

    Erratum (88): the thesis prints :math:`J_o = -2 e_o^\top J_{uam} \dot q`; the
    :math:`\dot q` does not belong to a Jacobian (:math:`-2e_o^\top J_{uam}\dot q` is
    :math:`\dot\sigma_o`, a scalar). The Jacobian is :math:`J_o = -2 e_o^\top J_{uam}`.

    Erratum (89): the thesis prints :math:`+\lambda_1\lambda_2\sigma_o`. Gronwall twice on
    :math:`\sigma_o \le 0` gives :math:`\ddot\sigma_o + (\lambda_1+\lambda_2)\dot\sigma_o +
    \lambda_1\lambda_2\sigma_o \le 0`, i.e. :math:`-\lambda_1\lambda_2\sigma_o` on the right.
    With the printed sign, a point *inside* the safety region (:math:`\sigma_o > 0`) would be
    allowed to move further in. Checked numerically in ``tests/test_robot_tasks.py`` (the
    rhs of a violating state forces :math:`\ddot\sigma_o < 0`, and a point driven at the
    obstacle under the task stays outside).

    Parameters
    ----------
    robot
        A :class:`~lexsdp_teach.robots.base.Robot`.
    q, qd : array_like, shape (n,)
        Joint positions and velocities.
    center : array_like, shape (2,) or (3,)
        Obstacle centre :math:`p_{obs}` in world coordinates.
    d_min : float
        Minimum distance :math:`d_{min} > 0`.
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)`, both positive.
    frame, point
        The robot point: ``point`` (3,) in ``frame`` (default the frame origin).
    priority, name
        Of the returned task.
    J_prev, dt
        Previous task Jacobian (1, n) and sampling time, for the finite-difference
        :math:`\dot J_o` (65); default analytic.
    return_info : bool
        Also return ``{"value": sigma_o, "distance": ||e_o||, "clearance": ||e_o|| - d_min,
        "J": J_o}``.

    Returns
    -------
    Task
        Inequality task with one row, shape (1, n).
    """
    q, qd = _state(robot, q, qd)
    center = np.asarray(center, dtype=float).reshape(-1)
    if center.size not in (2, 3) or not np.all(np.isfinite(center)):
        raise TaskError(
            f"center must have 2 (cylinder) or 3 (sphere) finite coordinates, got {center}",
            task=name,
        )
    if not isinstance(d_min, Real) or not np.isfinite(d_min) or d_min <= 0:
        raise TaskError(f"d_min must be a positive distance, got {d_min!r}", task=name,
                        hint="d_min = obstacle radius + robot radius (+ safety margin)")
    k_d, k_p = gains(poles, 1, name=name)
    dims = center.size
    p = robot.position(q, frame, point)[:dims]
    J_p = robot.jacobian(q, frame, point)[:dims]
    e = p - center
    sigma = d_min**2 - e @ e
    J = (-2.0 * e @ J_p)[None, :]

    def analytic():
        Jd_p = robot.jacobian_dot(q, qd, frame, point)[:dims]
        return (-2.0 * ((J_p @ qd) @ J_p + e @ Jd_p))[None, :]

    J_dot = _jdot(J, J_prev, dt, analytic, name)
    rhs = _gronwall_rhs(J, J_dot, qd, np.array([sigma]), k_d, k_p)
    distance = float(np.sqrt(e @ e))
    info = {"value": np.array([sigma]), "distance": distance, "clearance": distance - d_min}
    return _finish("inequality", name, J, rhs, priority, None, return_info, info)


# ---------------------------------------------------------------------------- joint limits
def _limit_rows(lower, upper, joints, n, name):
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    if lower.size != n or upper.size != n:
        raise TaskError(f"limits must have {n} entries each, got {lower.size} and {upper.size}",
                        task=name, hint="use -inf/inf (or None in data files) for no limit")
    if np.any(np.isnan(lower)) or np.any(np.isnan(upper)):
        raise TaskError("limits contain NaN", task=name, hint="use -inf/inf for no limit")
    if np.any(lower > upper):
        i = int(np.argmax(lower > upper))
        raise TaskError(f"joint {i}: lower limit {lower[i]} is above upper limit {upper[i]}",
                        task=name)
    selected = np.arange(n) if joints is None else np.asarray(joints, dtype=int).reshape(-1)
    if np.any(selected < 0) or np.any(selected >= n):
        raise TaskError(f"joints {selected.tolist()} are not all in [0, {n - 1}]", task=name)
    low = [j for j in selected if np.isfinite(lower[j])]
    up = [j for j in selected if np.isfinite(upper[j])]
    if not low and not up:
        raise TaskError(
            "no selected joint has a finite limit, so the task has no rows",
            task=name,
            hint="select limited joints, or leave the task out of the stack",
        )
    return lower, upper, np.array(low, dtype=int), np.array(up, dtype=int)


def joint_position_limits(
    robot,
    q,
    qd,
    *,
    poles,
    lower=None,
    upper=None,
    joints=None,
    priority: int = 1,
    name: str = "joint_position_limits",
    return_info: bool = False,
):
    r"""Keep joints inside :math:`l_b \le q \le u_b`, (90)-(93), as one inequality task.

    The two sides are :math:`\sigma_l = l_b - q \le 0` (91) and :math:`\sigma_u = q - u_b \le 0`;
    with :math:`J = \mp I` and :math:`\dot J = 0`, Gronwall twice gives

    .. math::

        -\ddot q \le (\Lambda_1+\Lambda_2)\dot q - \Lambda_1\Lambda_2(l_b - q), \qquad (93)

    .. math::

        \ddot q \le -(\Lambda_1+\Lambda_2)\dot q - \Lambda_1\Lambda_2(q - u_b).

    Both sides are rows of one task, ordered: all lower rows of the selected joints, then all
    upper rows. Joints with an infinite bound on a side get no row on that side (Appendix B:
    joints 1 and 4 unlimited). (92)-(93) are printed correctly.

    Parameters
    ----------
    robot, q, qd
        The robot and its state, shapes (n,).
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)` (scalars or (n,) arrays).
    lower, upper : array_like, shape (n,), optional
        Bounds; default ``robot.joint_limits[:, 0]`` / ``[:, 1]``.
    joints : sequence of int, optional
        Joint indices the task applies to (default all).

    Returns
    -------
    Task
        Inequality task, shape (r_l + r_u, n). With ``return_info``, the info holds
        ``"value"`` (the :math:`\sigma` rows, :math:`\le 0` inside), ``"lower_joints"`` and
        ``"upper_joints"``.
    """
    q, qd = _state(robot, q, qd)
    n = robot.n
    limits = getattr(robot, "joint_limits", np.tile([-np.inf, np.inf], (n, 1)))
    lower = limits[:, 0] if lower is None else lower
    upper = limits[:, 1] if upper is None else upper
    lower, upper, low, up = _limit_rows(lower, upper, joints, n, name)
    k_d, k_p = gains(poles, n, name=name)
    eye = np.eye(n)
    J = np.vstack([-eye[low], eye[up]])
    sigma = np.concatenate([lower[low] - q[low], q[up] - upper[up]])
    idx = np.concatenate([low, up])
    rhs = -k_d[idx] * (J @ qd) - k_p[idx] * sigma
    info = {"value": sigma, "lower_joints": low, "upper_joints": up}
    return _finish("inequality", name, J, rhs, priority, None, return_info, info)


def joint_velocity_limits(
    robot,
    q,
    qd,
    *,
    pole,
    lower=None,
    upper=None,
    joints=None,
    priority: int = 1,
    name: str = "joint_velocity_limits",
    return_info: bool = False,
):
    r"""Keep joint velocities inside :math:`v_{lb} \le \dot q \le v_{ub}`, (94).

    :math:`\sigma_l = v_{lb} - \dot q \le 0` has :math:`\dot\sigma_l = -\ddot q`, a *first*
    order condition: Gronwall once, :math:`\dot\sigma_l + \Lambda_1\sigma_l \le 0`, gives

    .. math::

        -\ddot q \le -\Lambda_1(v_{lb} - \dot q), \qquad (94) \qquad\qquad
        \ddot q \le -\Lambda_1(\dot q - v_{ub}).

    Rows as in :func:`joint_position_limits` (lower rows, then upper rows; infinite bounds
    skipped). (94) is printed correctly.

    Parameters
    ----------
    pole : float or array_like (n,)
        :math:`\lambda_1 > 0` (one pole: the condition is first order).
    lower, upper : array_like, shape (n,), optional
        Default :math:`\mp` ``robot.velocity_limits``.
    joints : sequence of int, optional
        Joint indices (default all).

    Returns
    -------
    Task
        Inequality task, shape (r_l + r_u, n).
    """
    q, qd = _state(robot, q, qd)
    n = robot.n
    vmax = np.asarray(getattr(robot, "velocity_limits", np.full(n, np.inf)), dtype=float)
    lower = -vmax if lower is None else lower
    upper = vmax if upper is None else upper
    lower, upper, low, up = _limit_rows(lower, upper, joints, n, name)
    lam = _single_gain(pole, n, name)
    eye = np.eye(n)
    J = np.vstack([-eye[low], eye[up]])
    sigma = np.concatenate([lower[low] - qd[low], qd[up] - upper[up]])
    idx = np.concatenate([low, up])
    rhs = -lam[idx] * sigma
    info = {"value": sigma, "lower_joints": low, "upper_joints": up}
    return _finish("inequality", name, J, rhs, priority, None, return_info, info)


def acceleration_bounds(a_max, n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    r"""Hard box :math:`-\bar a \le \ddot q \le \bar a` for ``solve(..., bounds=...)``.

    The tasks are written in accelerations, so acceleration limits need no Gronwall step: they
    are hard constraints of every level problem (thesis 4.1.2, "acceleration bounds").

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
            raise TaskError(f"a_max has {a_max.size} entries but the robot has {n} joints",
                            hint="give one bound per joint, or a scalar")
    if a_max.size == 0 or np.any(np.isnan(a_max)) or np.any(a_max <= 0):
        raise TaskError(f"acceleration bounds must be positive, got {a_max}",
                        hint="use inf for an unbounded joint")
    return -a_max.copy(), a_max.copy()


def acceleration_minimization(
    robot=None,
    q=None,
    qd=None,
    *,
    n: int | None = None,
    priority: int = 1,
    name: str = "acceleration",
    weight: float | None = None,
    return_info: bool = False,
):
    r"""Minimum-norm accelerations, (105)-(106).

    :math:`\sigma_{acc} = \ddot q = 0`, :math:`J_{acc} = I_n`,
    :math:`\widetilde{\ddot\sigma}_{acc} = 0`.

    Put last in the stack, it picks the smallest :math:`\|\ddot q\|` among the solutions the
    levels above leave (Appendix B's final regularisation level).

    Parameters
    ----------
    robot, q, qd
        Only ``robot.n`` is used (or give ``n``).

    Returns
    -------
    Task
        Equality task, shape (n, n).
    """
    if n is None:
        if robot is None:
            raise TaskError("give the robot or n", task=name)
        n = robot.n
    J = np.eye(n)
    info = {"value": np.zeros(n) if q is None else np.asarray(q, dtype=float) * 0.0}
    return _finish("equality", name, J, np.zeros(n), priority, None, return_info, info,
                   weight=weight)


# ---------------------------------------------------------------------------- tracking
def _rpy_rate_matrix_dot(angles, angle_rates) -> np.ndarray:
    r"""Return :math:`\dot T` (3, 3) of :func:`~lexsdp_teach.rotations.rpy_rate_matrix`.

    :math:`\dot T = \partial T/\partial\theta\,\dot\theta + \partial T/\partial\psi\,
    \dot\psi` (T does not depend on the roll).
    """
    _, pitch, yaw = angles
    _, dpitch, dyaw = angle_rates
    cp, sp, cy, sy = np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    d_pitch = np.array([[-cy * sp, 0.0, 0.0], [-sy * sp, 0.0, 0.0], [-cp, 0.0, 0.0]])
    d_yaw = np.array([[-sy * cp, -cy, 0.0], [cy * cp, -sy, 0.0], [0.0, 0.0, 0.0]])
    return d_pitch * dpitch + d_yaw * dyaw


def _as_rotation(target, name) -> np.ndarray:
    target = np.asarray(target, dtype=float)
    if target.shape == (4, 4):
        target = target[:3, :3]
    if target.shape == (3, 3):
        if not np.allclose(target @ target.T, np.eye(3), atol=1e-6) or np.linalg.det(target) < 0:
            raise TaskError("the target rotation is not a rotation matrix", task=name,
                            hint="pass an orthonormal 3x3 matrix with det +1, or RPY angles")
        return target
    if target.size == 3:
        return rpy_to_matrix(target.reshape(3))
    raise TaskError(f"rotation target must be a (3, 3) matrix or 3 RPY angles, got shape "
                    f"{target.shape}", task=name)


def _orientation_rows(R, J_w, jdot_w, qd, R_d, rate, acc, orientation, name):
    r"""Jacobian, J-dot callable, error, value and desired rate/acc of the 3 orientation rows.

    ``R`` (3, 3) and ``J_w`` (3, n) are the frame's rotation and angular-velocity rows;
    ``jdot_w()`` returns :math:`\dot J_\omega` (3, n) when needed.
    """
    rate = _vector(rate, 3, "rotation rate reference", name)
    acc = _vector(acc, 3, "rotation acceleration reference", name)
    if orientation == "rpy":
        theta = rpy(R)
        T = rpy_rate_matrix(theta)
        if abs(np.linalg.det(T)) < 1e-6:
            raise TaskError(
                f"the RPY rate map T(theta) is singular at pitch {np.degrees(theta[1]):.1f} deg",
                task=name,
                hint="RPY angles cannot represent this orientation's rates; use "
                     "orientation='so3'",
            )
        T_inv = np.linalg.inv(T)
        J = T_inv @ J_w

        def analytic():
            T_dot = _rpy_rate_matrix_dot(theta, J @ qd)
            return -T_inv @ T_dot @ T_inv @ J_w + T_inv @ jdot_w()

        error = wrap_angle(rpy(R_d) - theta)
        value = theta
    elif orientation == "so3":
        J = J_w
        analytic = jdot_w
        error = so3_log(R_d @ R.T)
        value = so3_log(R)
    else:
        raise TaskError(f"orientation must be 'rpy' or 'so3', got {orientation!r}", task=name)
    return J, analytic, error, value, rate, acc


def pose_tracking(
    robot,
    q,
    qd,
    *,
    poles,
    position=None,
    velocity=None,
    acceleration=None,
    rotation=None,
    rotation_rate=None,
    rotation_acceleration=None,
    orientation: str = "rpy",
    frame=-1,
    point=None,
    columns=None,
    priority: int = 1,
    name: str = "pose",
    J_prev=None,
    dt: float | None = None,
    return_info: bool = False,
):
    r"""Track an end-effector (or any frame's) pose, (95)-(100), with the CLIK law (61).

    :math:`\sigma_p = [p;\ \theta] \in \mathbb{R}^6` (95): position :math:`p(q)` and orientation.
    The rows are the position rows (if ``position`` is given) then the orientation rows (if
    ``rotation`` is given): position-only and orientation-only tasks are the same function.

    * Position: :math:`J = J_v` (linear rows of the geometric Jacobian),
      :math:`e = p_d - p`.
    * ``orientation="rpy"`` (as the thesis, (95)): :math:`\theta` are roll-pitch-yaw angles
      (:mod:`lexsdp_teach.rotations`), :math:`e = \mathrm{wrap}(\theta_d - \theta)`. The
      geometric Jacobian gives the angular velocity :math:`\omega = J_\omega\dot q`, not
      :math:`\dot\theta`; with :math:`\omega = T(\theta)\dot\theta`,
      :math:`\dot\theta = T(\theta)^{-1}\omega`, so the *analytic* Jacobian rows are
      :math:`J_\theta = T^{-1}J_\omega` and
      :math:`\dot J_\theta = -T^{-1}\dot T T^{-1}J_\omega + T^{-1}\dot J_\omega`. The thesis
      leaves this map implicit ("computed from homogeneous transformations", (98)). The
      references ``rotation_rate``/``rotation_acceleration`` are RPY rates
      :math:`\dot\theta_d, \ddot\theta_d`. Singular at pitch :math:`\pm 90°`.
    * ``orientation="so3"`` (the thesis's future work): the error is the rotation vector
      :math:`e_o = \log(R_d R^\top)^\vee` (world frame), the rows are :math:`J_\omega` and
      the references are :math:`\omega_d, \dot\omega_d`. For small errors
      :math:`\dot e_o = \omega_d - \omega + O(\|e_o\|\,\|\omega_d - \omega\|)`, so (61)
      imposes the same dynamics to first order, with no singularity and no wrap-around.

    Parameters
    ----------
    robot, q, qd
        Robot and state, shapes (n,).
    poles : (float, float)
        :math:`(\lambda_1, \lambda_2)`, scalars or one value per row.
    position, velocity, acceleration : array_like, shape (3,), optional
        :math:`p_d, \dot p_d, \ddot p_d` (world); derivatives default to zero.
    rotation : array_like, shape (3, 3) or (3,), optional
        Target orientation: a rotation matrix or RPY angles :math:`(\phi, \theta, \psi)`.
    rotation_rate, rotation_acceleration : array_like, shape (3,), optional
        RPY rates (``"rpy"``) or angular velocity/acceleration (``"so3"``) of the reference.
    orientation : {"rpy", "so3"}
        Orientation error.
    frame, point
        The tracked frame and, for the position rows, a point in it.
    columns : sequence of int or bool mask, optional
        Joints the task may use (the others' columns are zero; see the module docstring).
    J_prev, dt
        Finite-difference :math:`\dot J` (65): the previous info ``"J"`` and the step.

    Returns
    -------
    Task
        Equality task, shape (r, n) with r = 3, 3 or 6. Info: ``"value"`` (:math:`p`, and RPY
        angles or :math:`\log R`), ``"error"`` (:math:`e`), ``"position_error"`` and
        ``"orientation_error"`` (norms of the two parts of :math:`e`) and
        ``"orientation_angle"``, the angle :math:`\|\log(R_d R^\top)\|` between the
        orientations, whatever the error used.
    """
    q, qd = _state(robot, q, qd)
    if position is None and rotation is None:
        raise TaskError("give a position target, a rotation target, or both", task=name)
    blocks_J, rows, errors, values, vel_d, acc_d = [], [], [], [], [], []
    info = {}
    J_6 = robot.jacobian(q, frame, point)
    cache = {}

    def jdot_6():
        # one call serves the position and the orientation rows (the angular rows do not
        # depend on the point)
        if "J_dot" not in cache:
            cache["J_dot"] = robot.jacobian_dot(q, qd, frame, point)
        return cache["J_dot"]

    if position is not None:
        p_d = _vector(position, 3, "position", name)
        p = robot.position(q, frame, point)
        blocks_J.append(J_6[:3])
        rows.append(lambda: jdot_6()[:3])
        errors.append(p_d - p)
        values.append(p)
        vel_d.append(_vector(velocity, 3, "velocity", name))
        acc_d.append(_vector(acceleration, 3, "acceleration", name))
        info["position_error"] = float(np.linalg.norm(p_d - p))
    if rotation is not None:
        R = robot.pose(q, frame)[:3, :3]
        R_d = _as_rotation(rotation, name)
        J_o, analytic_o, e_o, v_o, r_d, ra_d = _orientation_rows(
            R, J_6[3:], lambda: jdot_6()[3:], qd, R_d, rotation_rate, rotation_acceleration,
            orientation, name)
        blocks_J.append(J_o)
        rows.append(analytic_o)
        errors.append(e_o)
        values.append(v_o)
        vel_d.append(r_d)
        acc_d.append(ra_d)
        info["orientation_error"] = float(np.linalg.norm(e_o))
        info["orientation_angle"] = float(np.linalg.norm(so3_log(R_d @ R.T)))
    J = np.vstack(blocks_J)
    error = np.concatenate(errors)
    k_d, k_p = gains(poles, J.shape[0], name=name)
    J_dot = _jdot(J, J_prev, dt, lambda: np.vstack([f() for f in rows]), name)
    value = np.concatenate(values)
    rhs = _clik_rhs(J, J_dot, qd, value, error, k_d, k_p, np.concatenate(vel_d),
                    np.concatenate(acc_d))
    info.update(value=value, error=error)
    mask = _column_mask(columns, robot.n, name)
    return _finish("equality", name, J, rhs, priority, mask, return_info, info)


def position_tracking(robot, q, qd, *, position, poles, axes=None, **kwargs):
    r"""Position-only :func:`pose_tracking`: :math:`\sigma = p(q)`, :math:`J = J_v`, (61).

    ``axes`` keeps only some coordinates (e.g. ``(0, 1)`` for a planar arm: 2 rows); the
    references ``velocity``/``acceleration`` then have the same reduced size.
    """
    if axes is None:
        kwargs.setdefault("name", "position")
        return pose_tracking(robot, q, qd, position=position, poles=poles, **kwargs)
    axes = np.asarray(axes, dtype=int).reshape(-1)
    name = kwargs.pop("name", "position")
    return_info = kwargs.pop("return_info", False)
    J_prev = kwargs.pop("J_prev", None)
    dt = kwargs.pop("dt", None)
    velocity = kwargs.pop("velocity", None)
    acceleration = kwargs.pop("acceleration", None)
    frame = kwargs.pop("frame", -1)
    point = kwargs.pop("point", None)
    columns = kwargs.pop("columns", None)
    priority = kwargs.pop("priority", 1)
    if kwargs:
        raise TypeError(f"unexpected arguments {sorted(kwargs)}")
    q, qd = _state(robot, q, qd)
    rows = axes.size
    p_d = _vector(position, rows, "position", name)
    v_d = _vector(velocity, rows, "velocity", name)
    a_d = _vector(acceleration, rows, "acceleration", name)
    p = robot.position(q, frame, point)[axes]
    J = robot.jacobian(q, frame, point)[axes]
    k_d, k_p = gains(poles, rows, name=name)
    J_dot = _jdot(J, J_prev, dt, lambda: robot.jacobian_dot(q, qd, frame, point)[axes], name)
    error = p_d - p
    rhs = _clik_rhs(J, J_dot, qd, p, error, k_d, k_p, v_d, a_d)
    info = {"value": p, "error": error, "position_error": float(np.linalg.norm(error))}
    mask = _column_mask(columns, robot.n, name)
    return _finish("equality", name, J, rhs, priority, mask, return_info, info)


def orientation_tracking(robot, q, qd, *, rotation, poles, orientation="rpy", **kwargs):
    r"""Orientation-only :func:`pose_tracking` (RPY rows with :math:`T^{-1}`, or SO(3) log)."""
    kwargs.setdefault("name", "orientation")
    return pose_tracking(robot, q, qd, rotation=rotation, poles=poles, orientation=orientation,
                         **kwargs)


# ---------------------------------------------------------------------------- UAM split
def _planar_yaw(R) -> float:
    return float(np.arctan2(R[1, 0], R[0, 0]))


def platform_pose_tracking(
    robot,
    q,
    qd,
    *,
    target,
    poles,
    velocity=None,
    acceleration=None,
    frame="platform",
    columns=None,
    priority: int = 1,
    name: str = "platform_pose",
    J_prev=None,
    dt: float | None = None,
    return_info: bool = False,
):
    r"""Platform pose tracking on :math:`(x, y, z, \psi)`, (101)-(102).

    :math:`\sigma_p = [p_{pl};\ \psi] \in \mathbb{R}^4` with :math:`\psi` the platform yaw
    (roll and pitch are left to the attitude controller). The rows of :math:`J_p` are the linear
    rows and the :math:`\omega_z` row of the platform frame's geometric Jacobian; the yaw rate
    is :math:`\dot\psi = \omega_z` when roll and pitch are zero. Because the platform frame
    precedes the arm, the arm columns are zero ((101): "the columns related with the joints in
    the arm will all be 0"); for the Kinton model, whose first four joints *are*
    :math:`(x, y, z, \psi)`, :math:`J_p = [I_4\ 0]` and :math:`\dot J_p = 0`. The yaw error
    is wrapped to :math:`(-\pi, \pi]`.

    The target :math:`\sigma_p^d` is the end-effector target offset by the arm's reach, see
    :func:`platform_target_from_ee`.

    Erratum (102): the left-hand side is printed :math:`\ddot\sigma_p`, but the expression is
    the right-hand side :math:`\widetilde{\ddot\sigma}_p` of :math:`J_p\ddot q =
    \widetilde{\ddot\sigma}_p` (61); and the sentence after it says :math:`\sigma_p^d` "has
    been offset from :math:`\sigma_p^d`": the second one is the end-effector target.

    Parameters
    ----------
    target : array_like, shape (4,)
        :math:`(x_d, y_d, z_d, \psi_d)`.
    velocity, acceleration : array_like, shape (4,), optional
        Reference derivatives (default zero).
    frame
        The platform frame (name or index).

    Returns
    -------
    Task
        Equality task, shape (4, n).
    """
    q, qd = _state(robot, q, qd)
    sigma_d = _vector(target, 4, "platform target", name)
    v_d = _vector(velocity, 4, "velocity", name)
    a_d = _vector(acceleration, 4, "acceleration", name)
    rows = [0, 1, 2, 5]
    pose = robot.pose(q, frame)
    sigma = np.concatenate([pose[:3, 3], [_planar_yaw(pose)]])
    J = robot.jacobian(q, frame)[rows]
    k_d, k_p = gains(poles, 4, name=name)
    J_dot = _jdot(J, J_prev, dt, lambda: robot.jacobian_dot(q, qd, frame)[rows], name)
    error = sigma_d - sigma
    error[3] = wrap_angle(error[3])
    rhs = _clik_rhs(J, J_dot, qd, sigma, error, k_d, k_p, v_d, a_d)
    info = {"value": sigma, "error": error, "position_error": float(np.linalg.norm(error[:3])),
            "orientation_error": abs(float(error[3]))}
    mask = _column_mask(columns, robot.n, name)
    return _finish("equality", name, J, rhs, priority, mask, return_info, info)


def platform_target_from_ee(robot, ee_position, q_arm, *, yaw: float = 0.0,
                            platform_frame="platform", frame=-1, point=None) -> np.ndarray:
    r"""Platform target :math:`\sigma_p^d = (x, y, z, \psi)` for an end-effector target, (102).

    It puts the end effector on ``ee_position`` with the arm in the nominal configuration
    ``q_arm``.

    The thesis offsets the desired platform pose from the end-effector target "the distance of
    the arm workspace". Here: with the platform at the origin with yaw :math:`\psi` and the
    arm at ``q_arm``, the end effector sits at :math:`r = p_{ee} - p_{pl}`; the platform
    target is :math:`p_{pl}^d = p_{ee}^d - r`, :math:`\psi_d = \psi`. At that pose the arm's
    nominal configuration reaches the target, so in manipulation mode the arm only has to
    correct small errors. Assumes the first four joints are the platform's
    :math:`(x, y, z, \psi)` (the Kinton model).

    Returns
    -------
    ndarray, shape (4,)
    """
    q_arm = np.asarray(q_arm, dtype=float).reshape(-1)
    q = np.concatenate([[0.0, 0.0, 0.0, yaw], q_arm])
    q = robot.check_q(q)
    reach = robot.position(q, frame, point) - robot.position(q, platform_frame)
    ee_position = np.asarray(ee_position, dtype=float).reshape(3)
    return np.concatenate([ee_position - reach, [yaw]])


def arm_pose_tracking(robot, q, qd, *, arm_columns, **kwargs):
    r"""End-effector pose tracking with only the arm joints, (100).

    The platform columns of :math:`J_p` are set to zero (thesis 4.1.3, "End-effector pose
    tracking"); ``arm_columns`` lists the arm joints.

    The right-hand side keeps the full :math:`J_p\dot q` and :math:`\dot J_p\dot q` (the
    end effector's real velocity and drift, platform included); the platform's own
    acceleration, decided by the platform task, then acts on the end-effector error as a
    disturbance that vanishes as the platform settles.
    """
    kwargs.setdefault("name", "ee_pose")
    return pose_tracking(robot, q, qd, columns=arm_columns, **kwargs)


# ---------------------------------------------------------------------------- CoG
def cog_alignment(
    robot,
    q,
    qd,
    *,
    poles,
    form: str = "vector",
    columns=None,
    priority: int = 1,
    name: str = "arm_cog",
    J_prev=None,
    dt: float | None = None,
    return_info: bool = False,
):
    r"""Align the arm's CoG with the platform's vertical axis, (103)-(104).

    The offset :math:`e(q) \in \mathbb{R}^2` is the horizontal position of the arm CoG relative
    to the platform centre, in the platform's yaw frame, with its Jacobian :math:`J_e` and
    :math:`\dot J_e` from the robot (``cog_offset``, ``cog_offset_jacobian``,
    ``cog_offset_jacobian_dot`` of :class:`~lexsdp_teach.robots.Kinton`, where they are
    derived). It is the thesis's :math:`e_{cog} = p_{cog,b} - p_{cog,a}` with the opposite sign,
    which does not matter for a task whose goal is :math:`e = 0`.

    ``form="vector"`` (the default, used by the scenarios): the 2-row equality task
    :math:`e = 0` with (61) and :math:`\sigma_d = 0`,

    .. math:: J_e \ddot q = -\dot J_e\dot q - K_D J_e\dot q - K_P e .

    ``form="squared"`` (the thesis's (103)-(104), for comparison): the scalar
    :math:`\sigma_{cog} = \|e\|^2 = 0` with :math:`J = 2 e^\top J_e`,
    :math:`\dot J = 2(\dot e^\top J_e + e^\top \dot J_e)`, :math:`\dot e = J_e\dot q`,

    .. math:: J\ddot q = -\dot J\dot q - (\lambda_1+\lambda_2) J\dot q
              - \lambda_1\lambda_2\sigma_{cog}.

    Erratum (104): (i) :math:`J_{cog} = -2e_{cog}^\top J_{cog}\dot q` uses one symbol for
    two things (the task's 1-row Jacobian on the left, the 2-row CoG Jacobian on the right) and,
    as in (88), carries a stray :math:`\dot q`: the task Jacobian is
    :math:`-2e_{cog}^\top J_{cog,a}` (= :math:`2e^\top J_e` here). (ii) The term
    :math:`+\lambda_1\lambda_2\sigma_{cog}` must be :math:`-\lambda_1\lambda_2\sigma_{cog}`:
    (61) with :math:`\sigma_d = 0` gives :math:`K_P(0 - \sigma_{cog})`; with the printed sign
    the error would grow. (iii) The squared form is ill-posed: its Jacobian vanishes at the
    goal :math:`e = 0`, so near alignment the task loses its direction and a least-squares level
    asks for ever larger accelerations (the imposed :math:`\ddot\sigma` stays of the order of
    :math:`K_P\sigma` while :math:`\|J\|` shrinks like :math:`\|e\|`); and one row constrains
    only the component of the offset along :math:`e`. In the UAM mission it stalls about 1 cm
    from alignment with the arm chattering at 1-4 rad/s^2, where the vector form gets below
    0.1 mm with accelerations of 0.01 rad/s^2 (``tests/test_sim.py``). The vector form has
    full row rank wherever :math:`J_e` has, and imposes (54) on both components.

    Parameters
    ----------
    robot
        A robot with ``cog_offset(q)`` (2,), ``cog_offset_jacobian(q)`` (2, n) and
        ``cog_offset_jacobian_dot(q, qd)`` (2, n).
    form : {"vector", "squared"}
    columns
        Joints the task may use (the scenario passes the arm joints: thesis 4.1.4, "the arm
        joints work in favor of this alignment").

    Returns
    -------
    Task
        Equality task, shape (2, n) (``"vector"``) or (1, n) (``"squared"``). Info:
        ``"value"`` (:math:`e` or :math:`\|e\|^2`), ``"error"``, ``"offset"`` (:math:`\|e\|`).
    """
    q, qd = _state(robot, q, qd)
    if form not in ("vector", "squared"):
        raise TaskError(f"form must be 'vector' or 'squared', got {form!r}", task=name)
    e = np.asarray(robot.cog_offset(q), dtype=float)
    J_e = np.asarray(robot.cog_offset_jacobian(q), dtype=float)
    if form == "vector":
        J = J_e
        sigma = e
        k_d, k_p = gains(poles, 2, name=name)
        J_dot = _jdot(J, J_prev, dt, lambda: robot.cog_offset_jacobian_dot(q, qd), name)
        rhs = _clik_rhs(J, J_dot, qd, sigma, -sigma, k_d, k_p, np.zeros(2), np.zeros(2))
    else:
        sigma = np.array([e @ e])
        J = (2.0 * e @ J_e)[None, :]
        k_d, k_p = gains(poles, 1, name=name)

        def analytic():
            J_e_dot = robot.cog_offset_jacobian_dot(q, qd)
            return (2.0 * ((J_e @ qd) @ J_e + e @ J_e_dot))[None, :]

        J_dot = _jdot(J, J_prev, dt, analytic, name)
        rhs = _clik_rhs(J, J_dot, qd, sigma, -sigma, k_d, k_p, np.zeros(1), np.zeros(1))
    info = {"value": sigma, "error": -sigma, "offset": float(np.linalg.norm(e))}
    mask = _column_mask(columns, robot.n, name)
    return _finish("equality", name, J, rhs, priority, mask, return_info, info)


# ---------------------------------------------------------------------------- planar arms
def planar_angle(robot, q, frame=-1) -> float:
    r"""Absolute angle :math:`\phi = \operatorname{atan2}(R_{21}, R_{11})` of a frame (rad).

    For a planar arm with the base at angle 0, :math:`\phi = \sum_i q_i` (mod :math:`2\pi`).
    """
    return _planar_yaw(robot.pose(q, frame))


def planar_position_tracking(robot, q, qd, *, position, poles, velocity=None,
                             acceleration=None, **kwargs):
    r"""End-effector position tracking of a planar arm: 2 rows :math:`(x, y)`, (61).

    :math:`\sigma = (x, y)`, :math:`J` the first two rows of the geometric Jacobian, the
    reference :math:`(\sigma_d, \dot\sigma_d, \ddot\sigma_d)` from a path (e.g.
    :class:`~lexsdp_teach.paths.TrapezoidalPath`). Appendix B: :math:`K_D = \mathrm{diag}(8,
    11)`, :math:`K_P = \mathrm{diag}(3, 30.25)` (give them through :func:`poles_from_gains`).
    """
    kwargs.setdefault("name", "position")
    return position_tracking(robot, q, qd, position=position, poles=poles, axes=(0, 1),
                             velocity=velocity, acceleration=acceleration, **kwargs)


def planar_orientation_tracking(
    robot,
    q,
    qd,
    *,
    angle: float,
    poles,
    angle_rate: float = 0.0,
    angle_acceleration: float = 0.0,
    form: str = "angle",
    frame=-1,
    priority: int = 1,
    name: str = "orientation",
    J_prev=None,
    dt: float | None = None,
    return_info: bool = False,
):
    r"""Orientation tracking of a planar arm's end effector, two ways.

    The absolute angle is :math:`\phi(q)` (:func:`planar_angle`; :math:`\sum q_i` for a planar
    arm) with :math:`J_\phi = \partial\phi/\partial q` (the :math:`\omega_z` row; :math:`[1
    \cdots 1]` for a planar arm).

    * ``form="angle"`` (well posed): :math:`\sigma = \phi`, :math:`e =
      \mathrm{wrap}(\phi_d - \phi)`, :math:`J = J_\phi`.
    * ``form="cos"`` (as the thesis's Appendix B code): :math:`\sigma = \cos\phi`,
      :math:`\sigma_d = \cos\phi_d`, :math:`J = -\sin\phi\, J_\phi`,
      :math:`\dot J = -\cos\phi\,\dot\phi\, J_\phi - \sin\phi\,\dot J_\phi`, and the reference
      rates :math:`\dot\sigma_d = -\sin\phi_d\dot\phi_d`,
      :math:`\ddot\sigma_d = -\cos\phi_d\dot\phi_d^2 - \sin\phi_d\ddot\phi_d`. Its Jacobian
      vanishes at :math:`\phi = 0, \pi` (the task cannot act there); at the Appendix B
      reference :math:`\phi_d = 90°` the Jacobian is fine (:math:`-1\cdot J_\phi`) but
      :math:`\cos` is not injective: :math:`\phi = -90°` fulfils the task just as well, so the
      task does not say which way the link should point.

    Returns
    -------
    Task
        Equality task, shape (1, n). Info: ``"value"`` (:math:`\sigma`), ``"error"``,
        ``"angle"`` (:math:`\phi`) and ``"angle_error"`` (wrapped :math:`\phi_d - \phi`).
    """
    q, qd = _state(robot, q, qd)
    if form not in ("angle", "cos"):
        raise TaskError(f"form must be 'angle' or 'cos', got {form!r}", task=name)
    for label, v in (("angle", angle), ("angle_rate", angle_rate),
                     ("angle_acceleration", angle_acceleration)):
        if not isinstance(v, Real) or not np.isfinite(v):
            raise TaskError(f"{label} must be a finite number (rad), got {v!r}", task=name)
    phi = planar_angle(robot, q, frame)
    J_phi = robot.jacobian(q, frame)[5]
    k_d, k_p = gains(poles, 1, name=name)
    if form == "angle":
        J = J_phi[None, :]

        def analytic():
            return robot.jacobian_dot(q, qd, frame)[5][None, :]

        sigma = phi
        error = wrap_angle(angle - phi)
        vel_d, acc_d = angle_rate, angle_acceleration
    else:
        J = (-np.sin(phi) * J_phi)[None, :]

        def analytic():
            phi_dot = J_phi @ qd
            Jd_phi = robot.jacobian_dot(q, qd, frame)[5]
            return (-np.cos(phi) * phi_dot * J_phi - np.sin(phi) * Jd_phi)[None, :]

        sigma = np.cos(phi)
        error = np.cos(angle) - sigma
        vel_d = -np.sin(angle) * angle_rate
        acc_d = -np.cos(angle) * angle_rate**2 - np.sin(angle) * angle_acceleration
    J_dot = _jdot(J, J_prev, dt, analytic, name)
    rhs = _clik_rhs(J, J_dot, qd, np.array([sigma]), np.array([error]), k_d, k_p,
                    np.array([vel_d]),
                    np.array([acc_d]))
    info = {"value": np.array([sigma]), "error": np.array([error]), "angle": phi,
            "angle_error": wrap_angle(angle - phi)}
    return _finish("equality", name, J, rhs, priority, None, return_info, info)
