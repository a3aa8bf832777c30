r"""Checkers for the exercises of notebook 10 (the UAM mission, thesis 4.2.2-4.3, Table 2).

Each checker calls the student's function on inputs it draws itself (random lever arms and
accelerations, random robot states, random task stacks) and compares with a reference computed
inside the checker; the feedback names the kind of mistake and never prints the expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..api import solve
from ..linalg import rank
from ..robots.kinton import Kinton
from ..rotations import so3_exp
from ..tasks import Kind, Task
from ._feedback import Feedback, Verdict, call_own, compare

__all__ = ["check_tilt_shift", "check_camera_task", "check_dof_after_levels"]

GRAVITY = 9.81


def _tilt_vector(
    a: np.ndarray, g: float, vertical: bool = True, degrees: bool = False
) -> np.ndarray:
    # angle * axis of the turn taking the body's z axis onto the thrust direction a + g e_z;
    # the keywords build the typical wrong variants
    horizontal = np.array([a[0], a[1], 0.0])
    size = np.linalg.norm(horizontal)
    if size == 0.0:
        return np.zeros(3)
    angle = np.arctan2(size, g + (a[2] if vertical else 0.0))
    if degrees:
        angle = np.degrees(angle)
    return angle * np.cross([0.0, 0.0, 1.0], horizontal / size)


def _tilt_rotation(a: np.ndarray, g: float, sign: float = 1.0, **variant: bool) -> np.ndarray:
    return so3_exp(sign * _tilt_vector(a, g, **variant))


def _tilt_shift(lever: np.ndarray, accel: np.ndarray, g: float) -> np.ndarray:
    return (_tilt_rotation(accel, g) - np.eye(3)) @ lever


def _tilt_cases(rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray, float]]:
    cases = []
    for _ in range(4):
        lever = rng.normal(size=3)
        lever *= rng.uniform(0.15, 0.4) / np.linalg.norm(lever)
        accel = np.r_[rng.uniform(-3.0, 3.0, 2), rng.uniform(-1.0, 1.0)]
        cases.append((lever, accel, float(rng.choice([9.81, 3.71]))))
    cases.append((np.array([0.05, 0.0, -0.29]), np.array([0.0, 0.0, 0.4]), 9.81))  # no tilt
    return cases


def check_tilt_shift(func: Callable) -> Verdict:
    r"""Check ``func(lever, accel, g)``: the fingertip shift caused by the platform's tilt.

    A quadrotor produces a horizontal acceleration by tilting its thrust: with the commanded
    acceleration :math:`a` (world frame) the thrust axis points along :math:`a + g e_z`, so the
    body turns about :math:`k = e_z \times a_h / \|a_h\|` by
    :math:`\theta = \operatorname{atan2}(\|a_h\|, g + a_z)`. The arm turns with it about the
    platform's centre, and the fingertip at lever :math:`r = p_{ee} - p_{platform}` moves by
    :math:`\Delta p = (R(k, \theta) - I)\, r`.

    Parameters
    ----------
    func : callable
        ``func(lever, accel, g) -> ndarray`` of shape (3,), in metres; ``lever`` and ``accel``
        of shape (3,) (m, m/s²), ``g`` in m/s².

    Returns
    -------
    Verdict
    """
    fb = Feedback("fingertip shift from the platform tilt")
    for lever, accel, g in _tilt_cases(np.random.default_rng()):
        out = call_own(
            fb,
            func,
            lever.copy(),
            accel.copy(),
            g,
            forbidden=[_tilt_shift],
            returns="the (3,) shift of the fingertip in metres",
        )
        if not fb.ok:
            return fb.done()
        if not compare(
            fb,
            out,
            _tilt_shift(lever, accel, g),
            "the shift",
            [
                (
                    (_tilt_rotation(accel, g, sign=-1.0) - np.eye(3)) @ lever,
                    "the body tilts the wrong way",
                    "the thrust leans towards the horizontal acceleration it produces",
                ),
                (
                    (_tilt_rotation(accel, g, vertical=False) - np.eye(3)) @ lever,
                    "your angle ignores the vertical acceleration",
                    "the thrust carries g + a_z vertically and a_h horizontally",
                ),
                (
                    (_tilt_rotation(accel, g, degrees=True) - np.eye(3)) @ lever,
                    "the angle is in degrees",
                    "rotations take radians",
                ),
                (
                    _tilt_rotation(accel, g) @ lever,
                    "this is the rotated lever, not its shift",
                    "subtract the lever before the tilt",
                ),
                (
                    np.cross(_tilt_vector(accel, g), lever),
                    "this is the small-angle (linearised) shift",
                    "use the exact rotation: the tilt reaches several degrees",
                ),
            ],
            (
                "the shift is not (R - I) r for the tilt of the thrust axis",
                "find the axis (horizontal, perpendicular to a_h), the angle, then rotate",
            ),
            atol=1e-9,
            rtol=1e-6,
        ):
            return fb.done()
    return fb.done("Correct: the shift grows with the lever and the commanded acceleration.")


def _camera_sigma(robot: Kinton, q: np.ndarray, target: np.ndarray) -> np.ndarray:
    T = robot.pose(q)
    return (T[:3, :3].T @ (target - T[:3, 3]))[:2]


def _fd_jacobian(f: Callable, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    cols = []
    for j in range(q.size):
        dq = np.zeros_like(q)
        dq[j] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.array(cols).T


def _camera_task(
    robot: Kinton, q: np.ndarray, qd: np.ndarray, target: np.ndarray, poles: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The camera task's J and rhs (61), J and J_dot q_dot by central differences."""
    l1, l2 = poles
    sigma = _camera_sigma(robot, q, target)

    def jac(x: np.ndarray) -> np.ndarray:
        return _fd_jacobian(lambda y: _camera_sigma(robot, y, target), x)

    J = jac(q)
    h = 1e-5
    jdot_qd = (jac(q + h * qd) - jac(q - h * qd)) / (2 * h) @ qd
    return J, -jdot_qd - (l1 + l2) * (J @ qd) - l1 * l2 * sigma


def check_camera_task(builder: Callable) -> Verdict:
    r"""Check ``builder(robot, q, qd, target, poles)``: the camera-pointing :class:`Task`.

    The camera looks along the :math:`z` axis of the ``ee`` frame. The task drives
    :math:`\sigma = S R_{ee}^\top (p_t - p_{ee}) \in \mathbb{R}^2` (the target's coordinates
    across the optical axis) to zero with the CLIK law (61), :math:`\sigma_d = 0`, poles
    ``(lambda_1, lambda_2)``.

    Parameters
    ----------
    builder : callable
        Returns an equality :class:`~lexsdp_teach.Task` with 2 rows and 10 columns.

    Returns
    -------
    Verdict
    """
    fb = Feedback("camera-pointing task")
    robot = Kinton.from_data()
    rng = np.random.default_rng()
    for _ in range(3):
        q = np.concatenate([rng.uniform(-1, 1, 2), [1.0], rng.uniform(-1.5, 1.5, 7)])
        qd = rng.uniform(-0.3, 0.3, 10)
        target = q[:3] + np.r_[rng.uniform(-0.3, 0.3, 2), -rng.uniform(0.3, 0.8)]
        poles = (float(rng.uniform(1.0, 3.0)), float(rng.uniform(1.0, 3.0)))
        task = call_own(
            fb,
            builder,
            robot,
            q.copy(),
            qd.copy(),
            target.copy(),
            poles,
            forbidden=[_camera_task],
            what="your builder",
            returns="Task.equality(name, J, rhs)",
        )
        if not fb.ok:
            return fb.done()
        if isinstance(task, tuple):
            task = task[0]
        if not isinstance(task, Task):
            fb.fail(
                f"your builder returned {type(task).__name__}, not a Task",
                "build it with Task.equality(name, J, rhs)",
            )
            return fb.done()
        if task.kind != Kind.EQUALITY:
            fb.fail("the task is an inequality", "pointing is a goal, sigma = 0: an equality")
            return fb.done()
        J_ref, rhs_ref = _camera_task(robot, q, qd, target, poles)
        J_world = _fd_jacobian(lambda y, p=target: (p - robot.position(y))[:2], q)
        if not compare(
            fb,
            task.J,
            J_ref,
            "the Jacobian",
            [
                (
                    -J_ref,
                    "the Jacobian has the wrong sign",
                    "sigma is target minus camera; moving the camera towards the target "
                    "decreases it",
                ),
                (
                    J_world,
                    "your Jacobian ignores the camera's rotation (world-frame difference)",
                    "sigma uses R_ee^T: turning the camera moves the target in the image",
                ),
            ],
            atol=1e-5,
        ):
            if not fb.ok:
                return fb.done()
            if np.allclose(task.J[:, :4], J_ref[:, :4], atol=1e-5):
                fb.fail(
                    "the platform columns are right, the arm columns are not",
                    "d/dt R^T v = R^T([v]x J_w - J_v) q_dot, v = p_t - p_ee",
                )
            else:
                fb.fail(
                    "the Jacobian does not match the derivative of sigma",
                    "check it against finite differences of sigma(q)",
                )
            return fb.done()
        l1, l2 = poles
        sigma = _camera_sigma(robot, q, target)
        if not compare(
            fb,
            task.rhs,
            rhs_ref,
            "the rhs",
            [
                (
                    rhs_ref + 2 * l1 * l2 * sigma,
                    "the K_P term has the wrong sign",
                    "(61) with sigma_d = 0 gives K_P (0 - sigma)",
                ),
                (
                    -(l1 + l2) * (J_ref @ qd) - l1 * l2 * sigma,
                    "the drift term -J_dot q_dot is missing from the rhs",
                    "use a finite difference of J along q_dot, or the analytic J_dot",
                ),
            ],
            (
                "the Jacobian is right but the rhs is not (61)",
                "rhs = -J_dot q_dot - (l1 + l2) J q_dot - l1 l2 sigma",
            ),
            atol=1e-4,
        ):
            return fb.done()
    return fb.done(
        "Correct: add it to the mission's tasks and give it a priority in both "
        "rows of the manager's table."
    )


def _random_levels(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    # full-rank rows, rows repeating directions already taken, an inactive (empty) level
    first = rng.normal(size=(int(rng.integers(2, 4)), n))
    repeated = rng.normal(size=(2, first.shape[0])) @ first
    mixed = np.vstack([rng.normal(size=(1, first.shape[0])) @ first, rng.normal(size=(2, n))])
    rest = rng.normal(size=(n, n))
    return [first, repeated, np.zeros((0, n)), mixed, rest]


def check_dof_after_levels(func: Callable) -> Verdict:
    r"""Check ``func(jacobians, n)``: the free directions left after each level.

    Level :math:`i` (equality rows :math:`J_i`) acts only in the directions the levels above
    left free, so the dimension left after it is
    :math:`n - \operatorname{rank}[J_1; \dots; J_i]`: rows that repeat directions already
    taken take nothing more, and a level without rows takes nothing.

    Parameters
    ----------
    func : callable
        ``func(jacobians, n) -> list of int``, one entry per level; ``jacobians`` a list of
        arrays of shape (r_i, n), highest priority first (r_i may be 0).

    Returns
    -------
    Verdict
    """
    fb = Feedback("free directions after each level")
    rng = np.random.default_rng()
    for n in (6, 10):
        levels = _random_levels(rng, n)
        out = call_own(
            fb,
            func,
            [J.copy() for J in levels],
            n,
            forbidden=[solve],
            returns="a list of whole numbers, one per level",
        )
        if not fb.ok:
            return fb.done()
        stacked = [np.vstack(levels[: i + 1]) for i in range(len(levels))]
        expected = np.array([n - rank(J) for J in stacked], dtype=float)
        rows = np.cumsum([J.shape[0] for J in levels])
        if not compare(
            fb,
            out,
            expected,
            "your list",
            [
                (
                    np.maximum(n - rows, 0),
                    "you counted rows, not independent directions",
                    "rows that repeat directions the levels above took take nothing more",
                ),
                (
                    np.array([n - rank(J) for J in levels], dtype=float),
                    "each level is counted alone",
                    "a level only gets what the levels above left: stack their rows",
                ),
                (
                    np.r_[n, expected[:-1]],
                    "these are the directions entering each level",
                    "give what is left after the level",
                ),
            ],
            (
                "the counts are not those of the stacked levels",
                "dof after level i = n - rank of the rows of levels 1..i",
            ),
            atol=0.0,
            rtol=0.0,
        ):
            return fb.done()
    return fb.done("Correct: compare with dof_after of the solver's LevelResult in section 7.")
