r"""Checkers for the exercises of notebook 01 (the task Jacobian, thesis 2.2-2.3, (1)-(10)).

Five exercises:

* :func:`check_dimensions` — :math:`(m, j, r)` of a 7-joint arm placing its tool in 3-D;
* :func:`check_jacobian3` — the (3, 3) planar Jacobian of a 3-link arm, as a function;
* :func:`check_manipulability` — :math:`\sqrt{\det(J_v J_v^\top)}` of its positioning task;
* :func:`check_why_not_det` — why :math:`|\det J_v|` does not apply to it (multiple choice);
* :func:`check_is_singular` — a test for singular configurations of that task.

The functions are called at configurations and link lengths the checkers draw; the
package's own robot Jacobians are refused, and no message names the expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..robots.base import Robot
from ..robots.planar import PlanarArm, two_link_jacobian
from ._feedback import (
    Feedback,
    Verdict,
    as_array,
    call_own,
    compare,
    derived,
    multiple_choice,
    numbers,
)

__all__ = [
    "WHY_NOT_DET",
    "check_dimensions",
    "check_is_singular",
    "check_jacobian3",
    "check_manipulability",
    "check_why_not_det",
]

_PACKAGE_JACOBIANS = [Robot.jacobian, two_link_jacobian]


def check_dimensions(answer: tuple[int, int, int] | None) -> Verdict:
    r"""Check :math:`(m, j, r)` for a 7-joint arm in 3-D space that only positions its tool.

    Parameters
    ----------
    answer : tuple of int
        ``(m, j, r)``: operational-space, joint-space and task dimensions (thesis 2.2).

    Returns
    -------
    Verdict
        True when all three numbers are right.
    """
    fb = Feedback("nb01, exercise 1: the dimensions m, j, r")
    arr = numbers(fb, answer, 3, "three numbers (m, j, r)")
    if arr is None:
        return fb.done()
    m, j, r = arr
    if m != 6:
        hint = (
            "m counts the numbers that fix a rigid body's pose (where it is and how it is "
            "turned) in the space the robot moves in"
        )
        if m == 3:
            hint = "3 is the planar case; " + hint
        fb.fail(f"m = {m:g} is not the operational-space dimension", hint)
    if j != 7:
        fb.fail(f"j = {j:g} is not the joint-space dimension", "j is the number of joints")
    if r != 3:
        hint = "r counts only what the task prescribes: the tool's orientation is left free"
        if r == m:
            hint = "r = m would prescribe the whole pose; " + hint
        fb.fail(f"r = {r:g} is not the task dimension", hint)
    return fb.done(
        "Correct: j > m (kinematic redundancy) and j > r (freedom left for other tasks)."
    )


def _jacobian3(q, lengths) -> np.ndarray:
    """The checkers' reference: the planar Jacobian (3, n) of the package's arm model."""
    return PlanarArm(lengths).planar_jacobian(q)


def _random_cases(rng, count: int) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(rng.uniform(-np.pi, np.pi, 3), rng.uniform(0.2, 1.5, 3)) for _ in range(count)]


def _call(fb: Feedback, func: object, q: np.ndarray, lengths: np.ndarray, returns: str) -> object:
    """Call ``func(q, lengths)`` on copies, refusing every Jacobian the package or checker has."""
    return call_own(
        fb,
        func,
        q.copy(),
        lengths.copy(),
        forbidden=[*_PACKAGE_JACOBIANS, _jacobian3],
        returns=returns,
    )


def check_jacobian3(func: Callable) -> Verdict:
    r"""Check ``func(q, lengths)``: the planar Jacobian (3, 3) of a 3-link revolute arm.

    Rows :math:`[v_x, v_y, \omega_z]` of the tip, columns :math:`\dot q_1, \dot q_2,
    \dot q_3`; ``lengths = (l1, l2, l3)``. Checked at five configurations drawn at random.

    Parameters
    ----------
    func : callable
        ``func(q, lengths)`` returning an array of shape (3, 3).

    Returns
    -------
    Verdict
        True when the Jacobian is right at every configuration.
    """
    fb = Feedback("nb01, exercise 2: the 3-link Jacobian")
    for q, lengths in _random_cases(np.random.default_rng(), 5):
        out = _call(fb, func, q, lengths, "a numpy array of shape (3, 3)")
        if not fb.ok:
            return fb.done()
        J = as_array(fb, out, name="the Jacobian")
        if J is None:
            return fb.done()
        if J.shape == (2, 3):
            fb.fail(
                "the Jacobian has 2 rows: the rotation row omega_z is missing",
                "the tip's angle is q1 + q2 + q3; add its row of derivatives",
            )
            return fb.done()
        ref = _jacobian3(q, lengths)
        if compare(fb, J, ref, "the Jacobian"):
            if not derived(fb, J, ref, "the Jacobian"):
                return fb.done()
            continue
        if not fb.ok:
            return fb.done()
        if np.allclose(J[:2], -ref[:2], atol=1e-8):
            fb.fail(
                "the position rows have the wrong sign",
                "d/dq cos(q) = -sin(q), d/dq sin(q) = +cos(q)",
            )
            return fb.done()
        wrong_rows = [
            name
            for k, name in enumerate(("vx", "vy", "omega_z"))
            if not np.allclose(J[k], ref[k], atol=1e-8)
        ]
        wrong_cols = [k + 1 for k in range(3) if not np.allclose(J[:, k], ref[:, k], atol=1e-8)]
        hint = (
            "joint k turns every link from k on: its column sums the terms of links k..3; "
            "compare with finite differences of your forward kinematics"
        )
        if wrong_rows == ["omega_z"]:
            hint = "each revolute joint adds its own rate to the tip's angle"
        fb.fail(
            f"at q = {np.round(q, 3).tolist()}, lengths = {np.round(lengths, 3).tolist()}: "
            f"row(s) {', '.join(wrong_rows)} and column(s) of joint(s) "
            f"{', '.join(map(str, wrong_cols))} are wrong",
            hint,
        )
        return fb.done()
    return fb.done("Correct: your Jacobian is right at five random configurations.")


def check_manipulability(func: Callable) -> Verdict:
    r"""Check ``func(q, lengths)``: the manipulability of the 3-link arm's positioning task.

    The task is the tip position, :math:`J_v` the first two rows of the planar Jacobian
    (shape (2, 3)), and the manipulability :math:`w = \sqrt{\det(J_v J_v^\top)}`.

    Parameters
    ----------
    func : callable
        ``func(q, lengths)`` with ``q = (q1, q2, q3)``, ``lengths = (l1, l2, l3)``, returning
        one number.

    Returns
    -------
    Verdict
        True when the value is right at every configuration.
    """
    fb = Feedback("nb01, exercise 3: the manipulability of a 3-link arm")
    for q, lengths in _random_cases(np.random.default_rng(), 5):
        out = _call(fb, func, q, lengths, "one number")
        if not fb.ok:
            return fb.done()
        arr = numbers(fb, out, 1, "one scalar (one number per configuration)", "your value")
        if arr is None:
            return fb.done()
        value = float(arr[0])
        J = _jacobian3(q, lengths)
        Jv = J[:2]
        ref = float(np.sqrt(np.linalg.det(Jv @ Jv.T)))
        if np.isclose(value, ref, rtol=1e-8, atol=1e-10):
            continue
        if np.isclose(value, ref**2, rtol=1e-8, atol=1e-10):
            fb.fail("your value is det(J_v J_v^T), without the square root")
        elif np.isclose(abs(value), abs(np.linalg.det(J)), rtol=1e-8, atol=1e-10):
            fb.fail(
                "your value is |det J| of the full 3 x 3 Jacobian",
                "the task is the position only: use the rows vx, vy, a 2 x 3 matrix J_v",
            )
        elif abs(value) < 1e-5 and ref > 1e-2:
            fb.fail(
                "your value is 0 at a regular configuration",
                "J_v^T J_v is 3 x 3 of rank 2, so its determinant is always 0: take "
                "J_v J_v^T (2 x 2) instead",
            )
        else:
            fb.fail(
                f"at q = {np.round(q, 3).tolist()}, lengths = "
                f"{np.round(lengths, 3).tolist()} your value is wrong",
                "build J_v (the two position rows) and take sqrt(det(J_v @ J_v.T))",
            )
        return fb.done()
    return fb.done(
        "Correct. For a wide J_v, sqrt(det(J_v J_v^T)) is the product of its two singular values."
    )


WHY_NOT_DET = {
    "a": "det J_v is zero at every configuration of a 3-link arm",
    "b": "|det J_v| exists, but it gives another number than sqrt(det(J_v J_v^T))",
    "c": "J_v is a 2 x 3 matrix, and only a square matrix has a determinant",
    "d": "the 3-link arm has no singular configurations, so nothing needs measuring",
}
"""The choices of :func:`check_why_not_det`: why :math:`|\\det J_v|` does not apply."""

_WHY_NOT_DET_WRONG = {
    "a": (
        "a determinant that is 'always zero' would have to exist first: J_v has 2 rows and "
        "3 columns",
        "which matrices have a determinant?",
    ),
    "b": (
        "|det J_v| is not another number: it is not defined for this J_v",
        "which matrices have a determinant? For the square J_v of the 2-link arm the two "
        "formulas agree",
    ),
    "d": (
        "the 3-link arm has singular configurations (exercise 5 finds them), and the "
        "manipulability still measures how far it is from them",
        None,
    ),
}


def check_why_not_det(choice: str | None) -> Verdict:
    r"""Check the answer to "why does :math:`|\det J_v|` not apply to the 3-link arm?".

    Parameters
    ----------
    choice : str
        One key of :data:`WHY_NOT_DET`.

    Returns
    -------
    Verdict
        True for the right choice.
    """
    fb = Feedback("nb01, exercise 4: why not |det J_v|")
    multiple_choice(fb, choice, WHY_NOT_DET, _WHY_NOT_DET_WRONG)
    return fb.done(
        "Correct: det needs a square matrix. sqrt(det(J_v J_v^T)) works for any "
        "full-row-rank J_v and equals |det J_v| when J_v is square."
    )


def _singular_cases(rng) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(kind, q, lengths) for the 3-link positioning task, one of each kind.

    Whether each is singular is decided on the reference Jacobian with the tolerance the hints
    name, not by its kind: that is the decision the student's function is asked to make.
    """
    lengths = [rng.uniform(0.3, 1.5, 3) for _ in range(7)]
    lengths[2][:2] = rng.uniform(0.3, 0.6), rng.uniform(0.9, 1.5)  # folded: joint 3 off the base
    q1 = rng.uniform(-np.pi, np.pi, 7)
    bend = rng.choice([-1, 1], 7) * rng.uniform(0.4, 2.6, 7)
    flips = [(0.0, 0.0), (0.0, np.pi), (np.pi, 0.0), (np.pi, np.pi)]
    f2, f3 = flips[rng.integers(4)]
    return [
        ("a generic configuration", np.array([q1[0], bend[0], bend[1]]), lengths[0]),
        (
            "a configuration with every link on one line through the base",
            np.array([q1[1], f2, f3]),
            lengths[1],
        ),
        (
            "a configuration where only links 1 and 2 are aligned",
            np.array([q1[2], f2, bend[2]]),
            lengths[2],
        ),
        (
            "a configuration where only links 2 and 3 are aligned",
            np.array([q1[3], bend[3], f3]),
            lengths[3],
        ),
        (
            "a configuration 0.01 rad away from every link lined up",
            np.array([q1[4], 0.0, 0.01]),
            lengths[4],
        ),
        (
            "another configuration with every link on one line",
            np.array([q1[5], np.pi, np.pi]),
            lengths[5],
        ),
        ("a stretched-out arm", np.array([q1[6], 0.0, 0.0]), lengths[6]),
    ] + [
        # more lined-up arms: round-off makes each look exactly singular only now and then
        (
            "another configuration with every link on one line",
            np.array([rng.uniform(-np.pi, np.pi), *flips[rng.integers(4)]]),
            rng.uniform(0.3, 1.5, 3),
        )
        for _ in range(7)
    ]


def check_is_singular(func: Callable) -> Verdict:
    r"""Check ``func(q, lengths)``: whether the 3-link arm's positioning task is singular at q.

    Singular means that the (2, 3) position Jacobian :math:`J_v` has rank below 2. The checker
    draws configurations of every kind (generic, all links lined up, two links aligned, close
    to lined up) with random link lengths.

    Parameters
    ----------
    func : callable
        ``func(q, lengths)`` returning ``True`` for a singular configuration.

    Returns
    -------
    Verdict
        True when every configuration is classified right.
    """
    fb = Feedback("nb01, exercise 5: singular configurations")
    for kind, q, lengths in _singular_cases(np.random.default_rng()):
        singular = bool(np.linalg.svd(_jacobian3(q, lengths)[:2], compute_uv=False)[-1] < 1e-9)
        out = _call(fb, func, q, lengths, "True or False")
        if not fb.ok:
            return fb.done()
        if not isinstance(out, bool | np.bool_):
            fb.fail(
                f"your function returns a {type(out).__name__}, not True or False",
                "return a comparison, e.g. smallest_singular_value < tol",
            )
            return fb.done()
        if bool(out) == singular:
            continue
        if singular:
            fb.fail(
                f"it calls {kind} regular",
                "in floating point the rank loss shows as a singular value of about 1e-16, "
                "not an exact 0: compare with a small tolerance such as 1e-9 "
                "(np.linalg.matrix_rank's default tolerance is at round-off level itself: "
                "pass tol=1e-9). A test on sqrt(det(J_v J_v^T)) needs a looser one: the "
                "square root turns a round-off of about 1e-16 into about 1e-8 or more, "
                "so test the singular values of J_v instead",
            )
        elif "two" in kind or "only" in kind:
            fb.fail(
                f"it calls {kind} singular",
                "is the full 3 x 3 Jacobian used? The task is the position only: with "
                "three joints for two coordinates, one aligned pair still leaves a joint "
                "that moves the tip across the line",
            )
        elif "0.01" in kind:
            fb.fail(
                f"it calls {kind} singular: your tolerance is too loose",
                "near a singularity the smallest singular value is small but not round-off;"
                " use a tolerance near 1e-9, as the package does",
            )
        else:
            fb.fail(f"it calls {kind} singular", "compute the singular values of J_v")
        return fb.done()
    return fb.done(
        "Correct: with three joints for two coordinates, the tip loses a direction "
        "only when every link lies on one line through the base."
    )
