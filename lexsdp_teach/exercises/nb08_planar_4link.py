r"""Checkers for the exercises of notebook 08 (the 4-link planar arm of thesis Appendix B)."""

from __future__ import annotations

import numpy as np

from ..robots.planar import PlanarArm, load_planar4_scenario
from ._feedback import Feedback, Verdict, as_array, call, close, compare, numbers, priority_table

__all__ = ["check_cos_jacobian_dot", "check_priority_table", "check_reach"]

TASKS = ("obstacle", "joint_limits", "position", "orientation")


def _reach_reference() -> tuple[float, float]:
    data = load_planar4_scenario()
    lengths = np.array(data["robot"]["link_lengths"], dtype=float)
    tip = np.array(data["start"]["position"], dtype=float)
    angle = np.deg2rad(data["start"]["angle_deg"])
    joint4 = tip - lengths[-1] * np.array([np.cos(angle), np.sin(angle)])
    return float(np.linalg.norm(joint4)), float(lengths[:-1].sum())


def check_reach(answer) -> Verdict:
    r"""Check ``(distance, reach)`` for the Appendix B start pose.

    Parameters
    ----------
    answer : tuple of float
        Distance (m) of joint 4 from the base when the tip is at (1.2, 0.8) pointing at 90 deg,
        and the reach (m) of links 1-3.
    """
    fb = Feedback("reach of the start pose")
    arr = numbers(fb, answer, 2, "two numbers (distance, reach) in metres")
    if arr is None:
        return fb.done()
    distance, reach = arr
    ref_d, ref_r = _reach_reference()
    tol = 2e-3
    if close(arr, (ref_d, ref_r), tol):
        return fb.done(f"Correct: {ref_d:.3f} m > {ref_r:.3f} m, so the pose is out of reach "
                       "and the orientation task starts with an error.")
    if close(arr, (ref_r, ref_d), tol):
        fb.fail("the two numbers are swapped", "first the distance, then the reach")
        return fb.done()
    if not close(distance, ref_d, tol):
        tip = np.hypot(1.2, 0.8)
        if abs(distance - tip) <= tol:
            fb.fail("that is the distance of the tip, not of joint 4",
                    "joint 4 is one link length (0.22 m) behind the tip, along the last link")
        elif abs(distance - np.hypot(1.2, 0.8 + 0.22)) <= tol:
            fb.fail("joint 4 is below the tip, not above it",
                    "the last link points up (90 deg), so joint 4 = tip - 0.22 * (0, 1)")
        else:
            fb.fail(f"distance = {distance:g} m is not right",
                    "joint 4 = tip - a_4 (cos 90, sin 90); take its norm")
    if not close(reach, ref_r, tol):
        if abs(reach - (ref_r + 0.22)) <= tol:
            fb.fail("the reach counts link 4 too", "only links 1-3 carry joint 4")
        else:
            fb.fail(f"reach = {reach:g} m is not right",
                    "the farthest joint 4 can be is with links 1-3 stretched in a line")
    return fb.done()


def check_priority_table(table) -> Verdict:
    r"""Check a priority table under which orientation wins over position (Table 3 style).

    Parameters
    ----------
    table : dict
        ``{"obstacle": p, "joint_limits": p, "position": p, "orientation": p}`` with positive
        integers (1 = highest, equal numbers share a level).
    """
    fb = Feedback("priority table")
    p = priority_table(fb, table, TASKS, optional=["acceleration"])
    if p is None:
        return fb.done()
    safety = max(p["obstacle"], p["joint_limits"])
    if p["orientation"] == p["position"]:
        fb.fail("orientation and position share a level, so neither wins",
                "on one level their errors are traded off; give orientation a smaller number")
    elif p["orientation"] > p["position"]:
        fb.fail("position is still above orientation (a smaller number is a higher priority)",
                "this is Simulation 1 of Table 3; swap the two numbers")
    if min(p["orientation"], p["position"]) <= safety:
        fb.fail("a tracking task is at or above the obstacle or the joint limits",
                "keep the safety tasks strictly on top: they must never give way to tracking")
    if fb.ok and p["obstacle"] != p["joint_limits"]:
        fb.note("obstacle and joint limits are on different levels; Table 3 puts both on "
                "level 1, which is fine too as long as both stay above the tracking tasks")
    return fb.done("Correct: this is Simulation 2 of Table 3 (Figure 25).")


def check_cos_jacobian_dot(func) -> Verdict:
    r"""Check ``func(q, qd)``: :math:`\dot J` (1, 4) of the task :math:`\sigma = \cos\varphi`.

    With :math:`\varphi = \sum_i q_i`, :math:`J = -\sin\varphi\,[1\,1\,1\,1]`, so
    :math:`\dot J = -\cos\varphi\,\dot\varphi\,[1\,1\,1\,1]`.

    Parameters
    ----------
    func : callable
    """
    fb = Feedback("J_dot of the cos orientation task")
    arm = PlanarArm.from_scenario()
    rng = np.random.default_rng(8)
    for _ in range(3):
        q, qd = rng.uniform(-1.5, 1.5, size=4), rng.uniform(-1.0, 1.0, size=4)
        out = call(fb, func, q.copy(), qd.copy(), returns="a (1, 4) array")
        if not fb.ok:
            return fb.done()
        arr = as_array(fb, out, name="your result")
        if arr is None:
            return fb.done()
        if arr.shape == (4,):
            fb.note("you returned shape (4,); a task Jacobian row is (1, 4), reshape it")
            arr = arr.reshape(1, 4)
        phi = float(np.sum(q))
        phi_dot = float(np.sum(qd))
        J_phi = arm.jacobian(q)[5][None, :]
        ref = -np.cos(phi) * phi_dot * J_phi
        if compare(fb, arr, ref, "your result", [
                (-ref, "the sign is wrong", "d/dt(-sin phi) = -cos phi * phi_dot"),
                (-np.cos(phi) * J_phi, "the factor phi_dot is missing",
                 "chain rule: d/dt sin(phi) = cos(phi) phi_dot"),
                (-np.sin(phi) * phi_dot * J_phi, "that differentiates sin into sin",
                 "d/dt(-sin phi) = -cos phi * phi_dot"),
                (-np.sin(phi) * J_phi, "that is J itself, not its time derivative", None)],
                ("your J_dot does not match on a random state",
                 "phi = q.sum(), phi_dot = qd.sum(); J_dot = -cos(phi) phi_dot [1 1 1 1]"),
                rtol=0):
            continue
        return fb.done()
    return fb.done("Correct: with it, J_dot q_dot = -cos(phi) phi_dot^2 is the drift of (59).")
