r"""Checkers for the exercises of notebook 01 (the task Jacobian, thesis 2.2-2.3, (1)-(10)).

Four exercises:

* :func:`check_dimensions` — :math:`(m, j, r)` of a 7-joint arm placing its tool in 3-D;
* :func:`check_jacobian3` — the (3, 3) planar Jacobian of a 3-link arm;
* :func:`check_manipulability` — :math:`\sqrt{\det(J_v J_v^\top)}` of its positioning task;
* :func:`check_singular_configs` — which of :data:`SINGULAR_CANDIDATES` are singular.
"""

from __future__ import annotations

import numpy as np

from ..robots.planar import PlanarArm
from ._feedback import Feedback, Verdict, as_array, call, compare, missing, numbers

__all__ = [
    "check_dimensions",
    "check_jacobian3",
    "check_manipulability",
    "SINGULAR_CANDIDATES",
    "SINGULAR_LENGTHS",
    "check_singular_configs",
]


def check_dimensions(answer) -> Verdict:
    r"""Check :math:`(m, j, r)` for a 7-joint arm in 3-D space that only positions its tool.

    Parameters
    ----------
    answer : tuple of int
        ``(m, j, r)``: operational-space, joint-space and task dimensions (thesis 2.2).
    """
    fb = Feedback("nb01, exercise 1: the dimensions m, j, r")
    arr = numbers(fb, answer, 3, "three numbers (m, j, r)")
    if arr is None:
        return fb.done()
    m, j, r = arr
    if m != 6:
        hint = ("m counts the coordinates of a rigid body's pose in the space the robot moves "
                "in: in 3-D, 3 positions and 3 orientations")
        if m == 3:
            hint = "3 is the planar case (x, y, angle); " + hint
        fb.fail(f"m = {m:g} is not the operational-space dimension", hint)
    if j != 7:
        fb.fail(f"j = {j:g} is not the joint-space dimension", "j is the number of joints")
    if r != 3:
        hint = "r counts only what the task asks: the tool's position, not its orientation"
        if r == 6:
            hint = "6 would be position and orientation; " + hint
        fb.fail(f"r = {r:g} is not the task dimension", hint)
    success = ("Correct: j > m (kinematic redundancy, 1 extra DoF) and j > r (4 DoF left "
               "for other tasks).")
    return fb.done(success)


def _reference_jacobian3(q, lengths) -> np.ndarray:
    return PlanarArm(lengths).planar_jacobian(q)


def check_jacobian3(func) -> Verdict:
    r"""Check ``func(q, lengths)``: the planar Jacobian (3, 3) of a 3-link revolute arm.

    Rows :math:`[v_x, v_y, \omega_z]` of the tip, columns :math:`\dot q_1, \dot q_2,
    \dot q_3`; ``lengths = (l1, l2, l3)``.

    Parameters
    ----------
    func : callable
    """
    fb = Feedback("nb01, exercise 2: the 3-link Jacobian")
    rng = np.random.default_rng(1)
    cases = [(np.array([0.3, -0.7, 1.1]), np.array([1.0, 0.8, 0.5]))]
    cases += [(rng.uniform(-np.pi, np.pi, 3), rng.uniform(0.2, 1.5, 3)) for _ in range(4)]
    for q, lengths in cases:
        out = call(fb, func, q.copy(), lengths.copy(), returns="a numpy array of shape (3, 3)")
        if not fb.ok:
            return fb.done()
        J = as_array(fb, out, name="the Jacobian")
        if J is None:
            return fb.done()
        if J.shape == (2, 3):
            fb.fail("the Jacobian has 2 rows: the rotation row omega_z is missing",
                    "the tip's angle is q1 + q2 + q3; add its row of derivatives")
            return fb.done()
        ref = _reference_jacobian3(q, lengths)
        if compare(fb, J, ref, "the Jacobian"):
            continue
        if not fb.ok:
            return fb.done()
        if np.allclose(J[:2], -ref[:2], atol=1e-8):
            fb.fail("the position rows have the wrong sign",
                    "d/dq cos(q) = -sin(q), d/dq sin(q) = +cos(q)")
            return fb.done()
        wrong_rows = [name for k, name in enumerate(("vx", "vy", "omega_z"))
                      if not np.allclose(J[k], ref[k], atol=1e-8)]
        wrong_cols = [k + 1 for k in range(3) if not np.allclose(J[:, k], ref[:, k], atol=1e-8)]
        hint = ("joint k turns every link from k on: its column sums the terms of links k..3; "
                "compare with finite differences of your forward kinematics")
        if wrong_rows == ["omega_z"]:
            hint = "each revolute joint adds its rate to the tip's angle: the row is [1, 1, 1]"
        fb.fail(f"at q = {np.round(q, 3)}, lengths = {np.round(lengths, 3)}: row(s) "
                f"{', '.join(wrong_rows)} and column(s) of joint(s) "
                f"{', '.join(map(str, wrong_cols))} are wrong", hint)
        return fb.done()
    return fb.done("Correct: your Jacobian matches the reference at five configurations.")


def check_manipulability(func) -> Verdict:
    r"""Check ``func(q, lengths)``: the manipulability of the 3-link arm's positioning task.

    The task is the tip position, :math:`J_v` the first two rows of the planar Jacobian
    (shape (2, 3)), and the manipulability :math:`w = \sqrt{\det(J_v J_v^\top)}`.

    Parameters
    ----------
    func : callable
        ``func(q, lengths)`` with ``q = (q1, q2, q3)``, ``lengths = (l1, l2, l3)``.
    """
    fb = Feedback("nb01, exercise 3: the manipulability of a 3-link arm")
    rng = np.random.default_rng(2)
    cases = [(np.array([0.4, 1.2, -0.6]), np.array([1.0, 0.8, 0.5]))]
    cases += [(rng.uniform(-np.pi, np.pi, 3), rng.uniform(0.3, 1.5, 3)) for _ in range(4)]
    for q, lengths in cases:
        out = call(fb, func, q.copy(), lengths.copy(), returns="one number")
        if not fb.ok:
            return fb.done()
        arr = numbers(fb, out, 1, "one scalar (one number per configuration)", "your value")
        if arr is None:
            return fb.done()
        value = float(arr[0])
        J = _reference_jacobian3(q, lengths)
        Jv = J[:2]
        ref = float(np.sqrt(np.linalg.det(Jv @ Jv.T)))
        if np.isclose(value, ref, rtol=1e-8, atol=1e-10):
            continue
        if np.isclose(value, ref**2, rtol=1e-8, atol=1e-10):
            fb.fail("your value is det(J_v J_v^T), without the square root")
        elif np.isclose(abs(value), abs(np.linalg.det(J)), rtol=1e-8, atol=1e-10):
            fb.fail("your value is |det J| of the full 3 x 3 Jacobian",
                    "the task is the position only: use the rows vx, vy, a 2 x 3 matrix J_v")
        elif abs(value) < 1e-5 and ref > 1e-2:
            fb.fail("your value is 0 at a regular configuration",
                    "J_v^T J_v is 3 x 3 of rank 2, so its determinant is always 0: take "
                    "J_v J_v^T (2 x 2) instead")
        else:
            fb.fail(f"at q = {np.round(q, 3)}, lengths = {np.round(lengths, 3)} you return "
                    f"{value:.6g}",
                    "build J_v (the two position rows) and take sqrt(det(J_v @ J_v.T))")
        return fb.done()
    return fb.done("Correct. For a wide J_v, sqrt(det(J_v J_v^T)) is the product of its two "
                   "singular values; det(J_v) itself does not exist.")


SINGULAR_CANDIDATES = (
    (0.0, 0.0, 0.0),
    (0.7, 0.0, np.pi),
    (0.3, 1.2, -0.5),
    (0.0, 0.0, np.pi / 2),
    (1.0, np.pi, 0.0),
    (0.0, 2.0, np.pi),
)
"""Candidate configurations :math:`(q_1, q_2, q_3)` (rad) for :func:`check_singular_configs`."""

SINGULAR_LENGTHS = (1.0, 1.0, 1.0)
"""Link lengths of the 3-link arm of :func:`check_singular_configs`."""

_WHY = (
    "all three links lie on one line through the base",
    "link 3 is folded back onto link 2, which continues link 1: all on one line",
    "no two links are aligned",
    "links 1 and 2 are aligned, but link 3 is not, so joint 3 still moves the tip across the "
    "line of links 1-2",
    "link 2 is folded back onto link 1 and link 3 continues it: all on one line",
    "link 3 is folded back onto link 2 (the tip sits on joint 2), but link 1 is not aligned "
    "with them: joints 1 and 3 still move the tip in two independent directions",
)


def check_singular_configs(flags) -> Verdict:
    r"""Check which :data:`SINGULAR_CANDIDATES` make the 3-link positioning Jacobian singular.

    The task is the tip position (the rows :math:`v_x, v_y`, shape (2, 3)) of the 3-link arm
    with :data:`SINGULAR_LENGTHS`; singular means rank below 2.

    Parameters
    ----------
    flags : sequence of bool
        One per candidate, ``True`` for singular.
    """
    fb = Feedback("nb01, exercise 4: which configurations are singular")
    if missing(fb, flags,
               hint=f"give a list of {len(SINGULAR_CANDIDATES)} booleans, True for singular"):
        return fb.done()
    try:
        flags = [bool(f) for f in flags]
    except TypeError:
        fb.fail("the answer is not a list of booleans")
        return fb.done()
    if len(flags) != len(SINGULAR_CANDIDATES):
        fb.fail(f"your list has {len(flags)} entries, expected {len(SINGULAR_CANDIDATES)} (one "
                "per candidate)")
        return fb.done()
    arm = PlanarArm(SINGULAR_LENGTHS)
    for k, (q, flag) in enumerate(zip(SINGULAR_CANDIDATES, flags, strict=True)):
        s = np.linalg.svd(arm.planar_jacobian(q)[:2], compute_uv=False)
        singular = bool(s[-1] < 1e-9)
        if flag != singular:
            verdict = "singular" if singular else "regular"
            fb.fail(f"candidate {k} {np.round(q, 3).tolist()} is {verdict}: {_WHY[k]}",
                    "compute the singular values of the 2 x 3 position Jacobian; the rank "
                    "drops where the smallest is 0 (up to round-off, about 1e-16)")
    return fb.done("Correct: with three joints for two coordinates, the tip loses a direction "
                   "only when every link lines up with the base.")
