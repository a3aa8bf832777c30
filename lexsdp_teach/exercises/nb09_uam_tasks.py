r"""Checkers for the exercises of notebook 09 (the UAM tasks, thesis 4.1-4.2.1, (87)-(106))."""

from __future__ import annotations

import numpy as np

from ..robots.kinton import Kinton
from ..rotations import rpy, so3_exp, so3_log
from ._feedback import Feedback, as_array

__all__ = ["check_obstacle_rhs", "check_floor_jacobian", "check_so3_error"]


def _call(fb: Feedback, func, name: str, *args):
    """Call the student's function; record a problem and return None if it raises."""
    if not callable(func):
        fb.fail(f"{name} is not a function (got {type(func).__name__})",
                "pass the function itself, without calling it")
        return None
    try:
        out = func(*args)
    except Exception as exc:  # noqa: BLE001 - any error of the student's code is feedback
        fb.fail(f"{name} raised {type(exc).__name__}: {exc}",
                "run your function on a test input yourself and fix the error")
        return None
    if out is None:
        fb.fail(f"{name} returned None", "write the body of the function and return the result")
    return out


def _obstacle_cases():
    rng = np.random.default_rng(9)
    cases = [(0.05, -0.2, 0.1, 2.0, 3.0), (-0.3, 0.4, -0.2, 10.0, 10.0)]
    for _ in range(4):
        cases.append((*rng.normal(size=3), *rng.uniform(0.5, 10.0, 2)))
    return cases


def check_obstacle_rhs(func) -> bool:
    r"""Check ``func(sigma, sigma_dot, jdot_qd, lam1, lam2)``: the corrected rhs of (89).

    The obstacle row is :math:`J_o \ddot q \le b` with :math:`\sigma_o \le 0`; the answer is the
    scalar :math:`b` given :math:`\sigma_o`, :math:`\dot\sigma_o = J_o\dot q`,
    :math:`\dot J_o\dot q` and the two poles.

    Parameters
    ----------
    func : callable

    Returns
    -------
    bool
    """
    fb = Feedback("obstacle rhs (89)")
    for s, sd, jq, l1, l2 in _obstacle_cases():
        out = _call(fb, func, "your function", s, sd, jq, l1, l2)
        if not fb.ok:
            return fb.done()
        val = as_array(fb, out, name="your rhs")
        if val is None:
            return fb.done()
        if val.size != 1:
            fb.fail(f"your rhs has {val.size} entries; the obstacle task has one row",
                    "return a single number")
            return fb.done()
        b = float(val.reshape(-1)[0])
        ref = -jq - (l1 + l2) * sd - l1 * l2 * s
        if abs(b - ref) <= 1e-8 * (1 + abs(ref)):
            continue
        if abs(b - (-jq - (l1 + l2) * sd + l1 * l2 * s)) <= 1e-8 * (1 + abs(ref)):
            fb.fail("this is the rhs as printed in (89), with +lambda1*lambda2*sigma",
                    "Gronwall twice on sigma <= 0 gives sigma_ddot + (l1+l2) sigma_dot + "
                    "l1 l2 sigma <= 0; move every term but J q_ddot to the right")
        elif abs(b - (-(l1 + l2) * sd - l1 * l2 * s)) <= 1e-8 * (1 + abs(ref)):
            fb.fail("the drift term J_dot q_dot is missing",
                    "sigma_ddot = J_dot q_dot + J q_ddot (88): the J_dot q_dot part moves to "
                    "the right-hand side")
        elif abs(b + ref) <= 1e-8 * (1 + abs(ref)):
            fb.fail("your rhs has the opposite sign of every term",
                    "the task is J q_ddot <= b: isolate J q_ddot on the left")
        else:
            fb.fail(f"for sigma={s:.3g}, sigma_dot={sd:.3g}, Jdot_qdot={jq:.3g}, "
                    f"poles=({l1:.3g}, {l2:.3g}) your rhs is {b:.4g}",
                    "start from sigma_ddot + (l1+l2) sigma_dot + l1 l2 sigma <= 0")
        return fb.done()
    return fb.done("Correct: inside the safety region (sigma > 0) the bound pushes the "
                   "robot out.")


def _floor_reference(robot, q) -> np.ndarray:
    return -robot.jacobian(q)[2:3]


def check_floor_jacobian(func) -> bool:
    r"""Check ``func(robot, q)``: the (1, 10) Jacobian of :math:`\sigma_f = h_{min} - z_{ee}`.

    The task keeps the Kinton's end effector above a height :math:`h_{min}`,
    :math:`\sigma_f \le 0`.

    Parameters
    ----------
    func : callable

    Returns
    -------
    bool
    """
    fb = Feedback("floor-clearance Jacobian")
    robot = Kinton.from_data()
    rng = np.random.default_rng(3)
    for _ in range(4):
        q = np.concatenate([rng.uniform(-1, 1, 2), [1.0], rng.uniform(-1, 1, 7)])
        out = _call(fb, func, "your function", robot, q.copy())
        if not fb.ok:
            return fb.done()
        J = as_array(fb, out, name="your Jacobian")
        if J is None:
            return fb.done()
        if J.size == robot.n:
            J = J.reshape(1, robot.n)
        if J.shape != (1, robot.n):
            fb.fail(f"your Jacobian has shape {J.shape}, expected (1, {robot.n})",
                    "one row (sigma is a scalar), one column per joint")
            return fb.done()
        ref = _floor_reference(robot, q)
        if np.allclose(J, ref, atol=1e-8):
            continue
        if np.allclose(J, -ref, atol=1e-8):
            fb.fail("your Jacobian has the wrong sign",
                    "sigma_f = h_min - z_ee decreases when the end effector rises")
        elif np.allclose(J, -robot.jacobian(q, "platform")[2:3], atol=1e-8):
            fb.fail("this is the platform's height, not the end effector's",
                    "take the Jacobian of the 'ee' frame")
        elif np.allclose(J[0, :4], ref[0, :4], atol=1e-8):
            fb.fail("the platform columns are right but the arm columns are not",
                    "the arm joints move the end effector's height too: use row 2 of the "
                    "end effector's geometric Jacobian")
        else:
            fb.fail("your Jacobian does not match the derivative of h_min - z_ee",
                    "compare it with a finite difference of robot.position(q)[2]")
        return fb.done()
    return fb.done("Correct: J_f = -(row z of J_ee); only the z column of the platform is "
                   "nonzero among the first four.")


def check_so3_error(func) -> bool:
    r"""Check ``func(R, R_d)``: the world-frame rotation error :math:`\log(R_d R^\top)^\vee`.

    Parameters
    ----------
    func : callable
        Takes two (3, 3) rotation matrices and returns the rotation vector (3,).

    Returns
    -------
    bool
    """
    fb = Feedback("SO(3) orientation error")
    rng = np.random.default_rng(5)
    cases = [(np.eye(3), so3_exp([0.0, 0.0, 0.3]))]
    for angle in (0.4, 1.5, 2.8):
        axis = rng.normal(size=3)
        R = so3_exp(rng.normal(size=3))
        cases.append((R, so3_exp(angle * axis / np.linalg.norm(axis)) @ R))
    for R, R_d in cases:
        out = _call(fb, func, "your function", R.copy(), R_d.copy())
        if not fb.ok:
            return fb.done()
        e = as_array(fb, out, name="your error")
        if e is None:
            return fb.done()
        if e.size != 3:
            fb.fail(f"your error has {e.size} entries, expected 3 (a rotation vector)")
            return fb.done()
        e = e.reshape(3)
        ref = so3_log(R_d @ R.T)
        if np.allclose(e, ref, atol=1e-6):
            continue
        if np.allclose(e, -ref, atol=1e-6):
            fb.fail("your error points the wrong way (it is log(R R_d^T))",
                    "the error goes from the current to the desired orientation")
        elif np.allclose(e, so3_log(R.T @ R_d), atol=1e-6):
            fb.fail("this is the error in the end effector's own frame (log(R^T R_d))",
                    "the rows J_omega give the angular velocity in world coordinates: "
                    "use R_d R^T")
        elif np.allclose(e, rpy(R_d) - rpy(R), atol=1e-6):
            fb.fail("this is the RPY difference of (96), not the SO(3) error")
        else:
            vee = 0.5 * np.array([(R_d @ R.T)[2, 1] - (R_d @ R.T)[1, 2],
                                  (R_d @ R.T)[0, 2] - (R_d @ R.T)[2, 0],
                                  (R_d @ R.T)[1, 0] - (R_d @ R.T)[0, 1]])
            if np.allclose(e, vee, atol=1e-6):
                fb.fail("this is the vee of the skew part, sin(angle) * axis: right only "
                        "for small angles",
                        "scale it by angle / sin(angle), angle = arccos((tr R - 1) / 2)")
            else:
                fb.fail("your error is not the rotation vector of R_d R^T",
                        "check: exp of your vector times R should give R_d")
        return fb.done()
    return fb.done("Correct: no singularity and no wrap-around, unlike RPY angles.")
