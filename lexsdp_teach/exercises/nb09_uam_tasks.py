r"""Checkers for the exercises of notebook 09 (the UAM tasks, thesis 4.1-4.2.1, (87)-(106)).

Each checker calls the student's function on cases it draws afresh (states, poles, robot
configurations, rotations), compares with a reference computed inside the check, names the
kind of mistake and never prints the expected value; a function that calls the package's own
implementation is refused.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..robot_tasks.base import RobotTask
from ..robot_tasks.obstacle import PointObstacleAvoidance
from ..robots.kinton import Kinton
from ..rotations import rpy, so3_exp, so3_log
from ._feedback import Feedback, Verdict, as_array, call_own, compare, numbers
from ._feedback import fresh_rng as _rng

__all__ = ["check_obstacle_rhs", "check_floor_jacobian", "check_so3_error"]

_PACKAGE_RHS = [
    RobotTask.right_hand_side,
    PointObstacleAvoidance.jacobian_dot,
    PointObstacleAvoidance.drift,
]


def _obstacle_cases(rng: np.random.Generator) -> list[tuple[float, ...]]:
    # sigma of both signs (outside and inside the safety region), poles of several sizes
    cases = []
    for sign in (-1.0, 1.0, -1.0, 1.0, -1.0, 1.0):
        sigma = sign * rng.uniform(0.05, 1.0)
        sigma_dot, jdot_qd = rng.normal(size=2)
        cases.append(
            (float(sigma), float(sigma_dot), float(jdot_qd), *map(float, rng.uniform(0.5, 10.0, 2)))
        )
    return cases


def check_obstacle_rhs(func: Callable | None) -> Verdict:
    r"""Check ``func(sigma, sigma_dot, jdot_qd, lam1, lam2)``: the corrected rhs of (89).

    The obstacle row is :math:`J_o \ddot q \le b` with :math:`\sigma_o \le 0`; the answer is the
    scalar :math:`b` given :math:`\sigma_o`, :math:`\dot\sigma_o = J_o\dot q`,
    :math:`\dot J_o\dot q` and the two poles.

    Parameters
    ----------
    func : callable or None
        The student's ``obstacle_rhs(sigma, sigma_dot, jdot_qd, lam1, lam2)``.

    Returns
    -------
    Verdict
        True when every drawn case matches.
    """
    fb = Feedback("obstacle rhs (89)")
    for s, sd, jq, l1, l2 in _obstacle_cases(_rng(1)):
        out = call_own(fb, func, s, sd, jq, l1, l2, forbidden=_PACKAGE_RHS, returns="one number")
        if not fb.ok:
            return fb.done()
        val = numbers(fb, out, 1, "one number: the obstacle task has one row", "your rhs")
        if val is None:
            return fb.done()
        b = float(val[0])
        ref = -jq - (l1 + l2) * sd - l1 * l2 * s
        # The tolerance is relative to the right answer, also for the typical wrong ones.
        tol = 1e-8 * (1 + abs(ref))
        if compare(
            fb,
            b,
            ref,
            "your rhs",
            [
                (
                    -jq - (l1 + l2) * sd + l1 * l2 * s,
                    "this is the rhs as printed in (89), with +lambda1*lambda2*sigma",
                    "Gronwall twice on sigma <= 0 gives sigma_ddot + (l1+l2) sigma_dot + "
                    "l1 l2 sigma <= 0; move every term but J q_ddot to the right",
                ),
                (
                    -(l1 + l2) * sd - l1 * l2 * s,
                    "the drift term J_dot q_dot is missing",
                    "sigma_ddot = J_dot q_dot + J q_ddot (88): the J_dot q_dot part moves to "
                    "the right-hand side",
                ),
                (
                    -ref,
                    "your rhs has the opposite sign of every term",
                    "the task is J q_ddot <= b: isolate J q_ddot on the left",
                ),
            ],
            (
                f"for sigma={s:.3g}, sigma_dot={sd:.3g}, Jdot_qdot={jq:.3g}, "
                f"poles=({l1:.3g}, {l2:.3g}) your rhs is {b:.4g}",
                "start from sigma_ddot + (l1+l2) sigma_dot + l1 l2 sigma <= 0",
            ),
            atol=tol,
            rtol=0,
        ):
            continue
        return fb.done()
    return fb.done("Correct: inside the safety region (sigma > 0) the bound pushes the robot out.")


def check_floor_jacobian(func: Callable | None) -> Verdict:
    r"""Check ``func(robot, q)``: the (1, 10) Jacobian of :math:`\sigma_f = h_{min} - z_{ee}`.

    The task keeps the Kinton's end effector above a height :math:`h_{min}`,
    :math:`\sigma_f \le 0`.

    Parameters
    ----------
    func : callable or None
        The student's ``floor_jacobian(robot, q)``.

    Returns
    -------
    Verdict
        True when every drawn configuration matches.
    """
    fb = Feedback("floor-clearance Jacobian")
    robot = Kinton.from_data()
    rng = _rng(2)
    for _ in range(4):
        q = np.concatenate([rng.uniform(-1, 1, 2), rng.uniform(0.5, 2.0, 1), rng.uniform(-1, 1, 7)])
        out = call_own(
            fb,
            func,
            robot,
            q.copy(),
            forbidden=[PointObstacleAvoidance.jacobian],
            returns="a (1, 10) array",
        )
        if not fb.ok:
            return fb.done()
        J = as_array(fb, out, name="your Jacobian")
        if J is None:
            return fb.done()
        if J.size == robot.n:
            J = J.reshape(1, robot.n)
        ref = -robot.jacobian(q)[2:3]
        if compare(
            fb,
            J,
            ref,
            "your Jacobian",
            [
                (
                    -ref,
                    "your Jacobian has the wrong sign",
                    "sigma_f = h_min - z_ee decreases when the end effector rises",
                ),
                (
                    -robot.jacobian(q, "platform")[2:3],
                    "this is the platform's height, not the end effector's",
                    "take the Jacobian of the 'ee' frame",
                ),
            ],
        ):
            continue
        if not fb.ok:
            return fb.done()
        if np.allclose(J[0, :4], ref[0, :4], atol=1e-8):
            fb.fail(
                "the platform columns are right but the arm columns are not",
                "the arm joints move the end effector's height too: use row 2 of the "
                "end effector's geometric Jacobian",
            )
        else:
            fb.fail(
                "your Jacobian does not match the derivative of h_min - z_ee",
                "compare it with a finite difference of robot.position(q)[2]",
            )
        return fb.done()
    return fb.done(
        "Correct: J_f = -(row z of J_ee); only the z column of the platform is "
        "nonzero among the first four."
    )


def check_so3_error(func: Callable | None) -> Verdict:
    r"""Check ``func(R, R_d)``: the world-frame rotation error :math:`\log(R_d R^\top)^\vee`.

    Parameters
    ----------
    func : callable or None
        The student's ``so3_error(R, R_d)``: two (3, 3) rotation matrices in, the rotation
        vector (3,) out, written without the package's ``so3_log``.

    Returns
    -------
    Verdict
        True when every drawn pair matches.
    """
    fb = Feedback("SO(3) orientation error")
    rng = _rng(3)
    cases = [(np.eye(3), so3_exp(rng.uniform(0.1, 0.5) * np.eye(3)[rng.integers(3)]))]
    for angle in (0.4, 1.5, 2.8):
        axis = rng.normal(size=3)
        R = so3_exp(rng.normal(size=3))
        cases.append((R, so3_exp(angle * axis / np.linalg.norm(axis)) @ R))
    for R, R_d in cases:
        out = call_own(
            fb, func, R.copy(), R_d.copy(), forbidden=[so3_log], returns="the rotation vector (3,)"
        )
        if not fb.ok:
            return fb.done()
        e = numbers(fb, out, 3, "3 numbers (a rotation vector)", "your error")
        if e is None:
            return fb.done()
        M = R_d @ R.T
        ref = so3_log(M)
        if compare(
            fb,
            e,
            ref,
            "your error",
            [
                (
                    -ref,
                    "your error points the wrong way (it is log(R R_d^T))",
                    "the error goes from the current to the desired orientation",
                ),
                (
                    so3_log(R.T @ R_d),
                    "this is the error in the end effector's own frame (log(R^T R_d))",
                    "the rows J_omega give the angular velocity in world coordinates: use R_d R^T",
                ),
                (
                    rpy(R_d) - rpy(R),
                    "this is the RPY difference of (96), not the SO(3) error",
                    None,
                ),
                (
                    0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]]),
                    "this is the vee of the skew part, sin(angle) * axis: right only for small "
                    "angles",
                    "scale it by angle / sin(angle), angle = arccos((tr R - 1) / 2)",
                ),
            ],
            (
                "your error is not the rotation vector of R_d R^T",
                "check: exp of your vector times R should give R_d",
            ),
            atol=1e-6,
        ):
            continue
        return fb.done()
    return fb.done("Correct: no singularity and no wrap-around, unlike RPY angles.")
