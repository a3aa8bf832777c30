r"""Checkers for the exercises of notebook 08 (the 4-link planar arm of thesis Appendix B).

Each checker calls the student's function on cases it draws afresh (random segments, obstacle
centres, Jacobians and arms), so that no number copied from the notebook fits, compares it with
a reference computed inside the check and names the kind of mistake without printing the
expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..robot_tasks.obstacle import LinkObstacleAvoidance, segment_distance, segment_distances
from ..robot_tasks.pose import PlanarOrientationTracking
from ._feedback import Feedback, Verdict, as_array, call_own, compare, numbers
from ._feedback import fresh_rng as _rng

__all__ = ["check_closest_point", "check_link_obstacle_row", "check_cos_jacobian_dot"]

_PACKAGE_SEGMENT = [
    segment_distance,
    segment_distances,
    LinkObstacleAvoidance._closest_points,
    LinkObstacleAvoidance.jacobian,
]


def _segment_cases(rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    # one centre beside the segment's interior, one beyond each end, in 2-D and 3-D
    cases = []
    for dims in (2, 2, 2, 3, 3):
        a, b = rng.normal(size=dims), rng.normal(size=dims)
        cases.append((a, b, a + rng.uniform(0.2, 0.8) * (b - a) + 0.5 * rng.normal(size=dims)))
    for s in (rng.uniform(-1.5, -0.3), rng.uniform(1.3, 2.5)):
        a, b = rng.normal(size=2), rng.normal(size=2)
        normal = np.array([a[1] - b[1], b[0] - a[0]])
        cases.append((a, b, a + s * (b - a) + rng.uniform(-0.3, 0.3) * normal))
    return cases


def _closest(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[float, float]:
    u = b - a
    raw = float((c - a) @ u) / float(u @ u)
    s = min(max(raw, 0.0), 1.0)
    return s, float(np.linalg.norm(a + s * u - c))


def check_closest_point(func: Callable | None) -> Verdict:
    r"""Check ``func(a, b, c)``: the closest parameter :math:`s^*` and the distance.

    The link is the segment :math:`p(s) = a + s(b - a)`, :math:`s \in [0, 1]`; the answer is
    the pair :math:`(s^*, \|p(s^*) - c\|)` minimising the distance to the obstacle centre
    :math:`c` (2-D or 3-D).

    Parameters
    ----------
    func : callable or None
        The student's ``closest_point(a, b, c) -> (s, distance)``.

    Returns
    -------
    Verdict
        True when every drawn case matches.
    """
    fb = Feedback("closest point of a link")
    for a, b, c in _segment_cases(_rng(1)):
        out = call_own(
            fb,
            func,
            a.copy(),
            b.copy(),
            c.copy(),
            forbidden=_PACKAGE_SEGMENT,
            returns="the pair (s, distance)",
        )
        if not fb.ok:
            return fb.done()
        answer = numbers(fb, out, 2, "two numbers (s, distance)", "your result")
        if answer is None:
            return fb.done()
        s, distance = _closest(a, b, c)
        u = b - a
        raw = float((c - a) @ u) / float(u @ u)
        unclipped = (raw, float(np.linalg.norm(a + raw * u - c)))
        if compare(
            fb,
            answer,
            (s, distance),
            "your (s, distance)",
            [
                ((distance, s), "the two numbers are swapped", "first s, then the distance"),
                (
                    unclipped,
                    "s is not clipped to [0, 1]: beyond an end of the link the closest "
                    "point is that end",
                    "clip s to [0, 1] before computing the distance",
                ),
                (
                    (float((c - a) @ u) / float(np.linalg.norm(u)), distance),
                    "s is divided by |b - a| once instead of |b - a|^2",
                    "s is the projection of c - a on b - a divided by (b - a).(b - a)",
                ),
                ((s, distance**2), "the distance is squared", "take the norm, not its square"),
            ],
            (
                "your (s, distance) does not match on a drawn link",
                "minimise |a + s (b - a) - c|^2 over s, then clip s to [0, 1]",
            ),
            atol=1e-8,
        ):
            continue
        return fb.done()
    return fb.done(
        "Correct: each link's closest point, clipped to the link, is what "
        'guard="links" keeps outside the margin.'
    )


def check_link_obstacle_row(func: Callable | None) -> Verdict:
    r"""Check ``func(a, b, J_a, J_b, c, d_min)``: one link's row :math:`(J_o, \sigma_o)`.

    With :math:`s^*` the closest parameter of the segment :math:`[a, b]` to :math:`c` and
    :math:`e_o = a + s^*(b - a) - c`, the answer is the (1, n) row of the guarded material point
    and the value :math:`\sigma_o = d_{min}^2 - \|e_o\|^2`; ``J_a``, ``J_b`` (d, n) are the
    Jacobians of the two ends.

    Parameters
    ----------
    func : callable or None
        The student's ``link_obstacle_row(a, b, J_a, J_b, c, d_min) -> (J_o, sigma_o)``.

    Returns
    -------
    Verdict
        True when every drawn case matches.
    """
    fb = Feedback("obstacle row of one link")
    rng = _rng(2)
    for a, b, c in _segment_cases(rng):
        n = int(rng.integers(3, 7))
        J_a, J_b = rng.normal(size=(a.size, n)), rng.normal(size=(a.size, n))
        d_min = float(rng.uniform(0.3, 1.5))
        out = call_own(
            fb,
            func,
            a.copy(),
            b.copy(),
            J_a.copy(),
            J_b.copy(),
            c.copy(),
            d_min,
            forbidden=_PACKAGE_SEGMENT,
            returns="the pair (J_o, sigma_o)",
        )
        if not fb.ok:
            return fb.done()
        if not isinstance(out, tuple | list) or len(out) != 2:
            fb.fail("return two things: the (1, n) row J_o and the number sigma_o")
            return fb.done()
        row = as_array(fb, out[0], name="your J_o")
        sigma = numbers(fb, out[1], 1, "one number sigma_o", "your sigma_o")
        if row is None or sigma is None:
            return fb.done()
        if row.shape == (n,):
            row = row.reshape(1, n)
        s, _ = _closest(a, b, c)
        e = a + s * (b - a) - c
        J_p = (1.0 - s) * J_a + s * J_b
        ref = (-2.0 * e @ J_p)[None, :]
        if not compare(
            fb,
            row,
            ref,
            "your J_o",
            [
                (
                    -ref,
                    "the sign of J_o is wrong",
                    "sigma_o = d_min^2 - |e_o|^2 falls when the point moves away from c",
                ),
                ((-e @ J_p)[None, :], "the factor 2 of d|e|^2 is missing", None),
                (
                    (-2.0 * e @ J_a)[None, :],
                    "that is the row of end a: the guarded point is the closest one",
                    "interpolate the Jacobians: (1 - s) J_a + s J_b",
                ),
                (
                    (-2.0 * e @ (s * J_a + (1.0 - s) * J_b))[None, :],
                    "the weights of J_a and J_b are swapped",
                    "at s = 0 the point is a",
                ),
            ],
            (
                "your J_o does not match on a drawn link",
                "J_o = d sigma_o / dq at fixed s: the chain rule through e_o",
            ),
            atol=1e-8,
        ):
            return fb.done()
        sigma_ref = d_min**2 - float(e @ e)
        if compare(
            fb,
            sigma,
            [sigma_ref],
            "your sigma_o",
            [
                (
                    [-sigma_ref],
                    "the sign of sigma_o is wrong",
                    "sigma_o <= 0 must mean outside the margin",
                ),
                ([d_min - float(np.linalg.norm(e))], "sigma_o is not squared", "(87) squares it"),
            ],
            ("your sigma_o does not match", "sigma_o = d_min^2 - |e_o|^2 (87)"),
            atol=1e-8,
        ):
            continue
        return fb.done()
    return fb.done(
        "Correct: moving s* does not change the distance to first order, so the row "
        "is that of the material point."
    )


def check_cos_jacobian_dot(func: Callable | None) -> Verdict:
    r"""Check ``func(q, qd)``: the (1, n) time derivative of the cos task's Jacobian.

    The task is :math:`\sigma = \cos\varphi` with :math:`\varphi = \sum_i q_i` for a planar arm
    of any number of joints; the answer is :math:`\dot J` of shape (1, n).

    Parameters
    ----------
    func : callable or None
        The student's ``my_jdot(q, qd)``.

    Returns
    -------
    Verdict
        True when every drawn arm matches.
    """
    fb = Feedback("J_dot of the cos orientation task")
    rng = _rng(3)
    for n in (4, int(rng.integers(2, 4)), int(rng.integers(5, 8))):
        q, qd = rng.uniform(-1.5, 1.5, size=n), rng.uniform(-1.0, 1.0, size=n)
        out = call_own(
            fb,
            func,
            q.copy(),
            qd.copy(),
            forbidden=[PlanarOrientationTracking.jacobian_dot],
            returns=f"a (1, {n}) array",
        )
        if not fb.ok:
            return fb.done()
        arr = as_array(fb, out, name="your result")
        if arr is None:
            return fb.done()
        if arr.shape == (n,):
            fb.note(f"you returned shape ({n},); a task Jacobian row is (1, {n}), reshape it")
            arr = arr.reshape(1, n)
        phi, phi_dot, ones = float(np.sum(q)), float(np.sum(qd)), np.ones((1, n))
        ref = -np.cos(phi) * phi_dot * ones
        if compare(
            fb,
            arr,
            ref,
            "your result",
            [
                (-ref, "the sign is wrong", "differentiate -sin(phi) with care"),
                (
                    -np.cos(phi) * ones,
                    "a factor of the chain rule is missing",
                    "phi depends on time through every joint",
                ),
                (-np.sin(phi) * phi_dot * ones, "sin is differentiated into sin", None),
                (-np.sin(phi) * ones, "that is J itself, not its time derivative", None),
                (
                    -np.cos(phi) * qd[None, :],
                    "each joint's own speed is used instead of phi_dot",
                    "J has the same entry in every column, so J_dot has too",
                ),
            ],
            (
                "your J_dot does not match on a drawn arm",
                "write J(q) first, then differentiate it along q(t)",
            ),
            rtol=0,
        ):
            continue
        return fb.done()
    return fb.done("Correct: with it, J_dot q_dot is the drift term of the CLIK law (59).")
