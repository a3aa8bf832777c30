r"""Checkers for the exercises of notebook 04, slack variables (thesis Appendix A.1).

Each exercise asks for a function of the data of a one-unknown level like (111): an equality
:math:`a x = b`, soft inequality rows :math:`c_k x \le d_k` (one slack each) and the hard bound
:math:`x \le u` handed down by priority 1, with the level cost
:math:`(a x - b)^2 + \rho \|w\|^2` ((112) with the slack weight :math:`\rho`). The checker calls
the function on levels it draws at random and compares with a reference it computes itself:

* :func:`check_level_optimum` — the optimum :math:`[x^*, w^*]` of such a level;
* :func:`check_qp_113` — its QP data :math:`H, f, A, b` in the form (113);
* :func:`check_rho_threshold` — the largest :math:`\rho` at which the optimum of the family of
  variant 2 still sits on the hard bound.

The feedback names the kind of mistake and never prints the expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import Task, solve, solve_qp
from ..methods.lexqp import build_level_qp
from ._feedback import Feedback, Verdict, as_array, call_own

__all__ = ["check_level_optimum", "check_qp_113", "check_rho_threshold"]

_FORBIDDEN = [solve, solve_qp, build_level_qp]


def _random_levels(rng: np.random.Generator, count: int = 5):
    """Levels (a, b, C, d, u, rho) with some soft rows violated at the optimum, some not."""
    levels = [
        (0.5, 2.0, np.array([-1.0, 1.0]), np.array([-5.0, 1.0]), 4.0, 1.0),
        (0.5, 2.0, np.array([-1.0, 1.0]), np.array([-5.0, 3.5]), 3.0, 0.5),
        (-1.2, -3.0, np.array([1.0]), np.array([4.0]), 1.5, 2.0),
    ]
    for _ in range(count - 1):
        m = int(rng.integers(1, 4))
        a = float(rng.uniform(0.3, 1.5)) * rng.choice([-1.0, 1.0])
        C = rng.choice([-1.0, 1.0], size=m) * rng.uniform(0.5, 2.0, size=m)
        d = rng.normal(scale=2.0, size=m)
        levels.append(
            (
                a,
                float(rng.normal(scale=2.0)),
                C,
                d,
                float(rng.uniform(0.0, 3.0)),
                float(rng.choice([0.25, 0.5, 2.0, 3.0])),
            )
        )
    return levels


def _call(fb: Feedback, func: object, level: tuple, returns: str) -> object:
    """Call ``func(a, b, C, d, u, rho)`` on a copy of ``level``, refusing the package's solvers."""
    a, b, C, d, u, rho = level
    return call_own(
        fb, func, a, b, C.copy(), d.copy(), u, rho, forbidden=_FORBIDDEN, returns=returns
    )


def _level_tasks(a: float, b: float, C: np.ndarray, d: np.ndarray, u: float) -> list[Task]:
    return [
        Task.inequality("hard", [1.0], u, priority=1),
        Task.equality("eq", [a], b, priority=2),
    ] + [Task.inequality(f"row{k}", [C[k]], d[k], priority=2) for k in range(len(C))]


def check_level_optimum(func: Callable) -> Verdict:
    r"""Check ``func(a, b, C, d, u, rho) -> [x, w_1, ..., w_m]``, the optimum of one level.

    The level minimises :math:`(a x - b)^2 + \rho \sum_k w_k^2` subject to
    :math:`c_k x - w_k \le d_k` and the hard :math:`x \le u`.

    Parameters
    ----------
    func : callable
        ``func(a, b, C, d, u, rho)`` with floats ``a, b, u, rho`` and arrays ``C, d`` of shape
        ``(m,)``; returns ``m + 1`` numbers.

    Returns
    -------
    Verdict
        True when every generated level is answered right (to 1e-5).
    """
    fb = Feedback("nb04, exercise 1: the optimum of a level with slacks")

    def optimum(a, b, C, d, u, rho):
        sol = solve(_level_tasks(a, b, C, d, u), method="lexqp", slack_weight=rho)
        return np.concatenate([sol.x, [sol.levels[1].slacks[f"row{k}"][0] for k in range(len(C))]])

    for a, b, C, d, u, rho in _random_levels(np.random.default_rng(41)):
        out = _call(fb, func, (a, b, C, d, u, rho), "[x, w_1, ..., w_m]")
        if out is None:
            return fb.done()
        if isinstance(out, tuple | list) and len(out) == 2 and np.ndim(out[1]) == 1:
            try:  # (x, w) with w an array says the same as [x, w_1, ..., w_m]
                out = np.concatenate(
                    [np.ravel(np.asarray(out[0], dtype=float)), np.asarray(out[1], dtype=float)]
                )
            except (TypeError, ValueError):
                pass
        y = as_array(fb, out, None, "your answer")
        if y is None:
            return fb.done()
        y = y.reshape(-1)
        if y.size != len(C) + 1:
            fb.fail(
                f"for a level with {len(C)} soft rows you returned {y.size} numbers",
                "return x followed by one slack per soft row",
            )
            return fb.done()
        ref = optimum(a, b, C, d, u, rho)
        if np.allclose(y, ref, atol=1e-5):
            continue
        x, w = y[0], y[1:]
        tol = 1e-5
        if x > u + tol:
            fb.fail(
                "x breaks the hard bound x <= u of priority 1",
                "a row handed down from priority 1 is hard: it gets no slack",
            )
        elif np.any(w < -tol):
            fb.fail("a slack is negative", "at the optimum each slack is w_k = max(c_k x - d_k, 0)")
        elif not np.allclose(w, np.maximum(C * x - d, 0.0), atol=tol):
            fb.fail(
                "the slacks do not match your x",
                "for a given x the smallest admissible slacks are max(c_k x - d_k, 0), and "
                "the cost makes them that small",
            )
        elif rho != 1.0 and np.isclose(x, optimum(a, b, C, d, u, 1.0)[0], atol=tol):
            fb.fail(
                "x is the optimum for slack weight 1: rho is not used",
                "the cost is (a x - b)^2 + rho * sum w_k^2",
            )
        elif np.isclose(x, optimum(a, b, C, d, u, rho / 2)[0], atol=tol):
            fb.fail(
                "x is the optimum with the slacks weighted by rho / 2",
                "the 1/2 of 1/2 y^T H y belongs to the QP form (113), not to the cost (112)",
            )
        elif np.isclose(x, min(b / a, u), atol=tol) and not np.isclose(x, ref[0], atol=tol):
            fb.fail(
                "x minimises the equality task alone",
                "the violated soft rows add rho * w_k^2 to the cost and pull x away",
            )
        else:
            fb.fail(
                "x is not the optimum",
                "the cost is a convex piecewise quadratic in x: on each interval between "
                "the breakpoints d_k / c_k set its derivative to zero, then respect x <= u",
            )
        return fb.done()
    return fb.done("Correct: the optimum of every level, slacks max(c_k x - d_k, 0).")


def _rows_match(
    A: np.ndarray, b: np.ndarray, A_ref: np.ndarray, b_ref: np.ndarray, tol: float = 1e-6
) -> bool:
    """Return whether [A | b] and [A_ref | b_ref] hold the same rows (any order, positive scale)."""

    def normalise(rows):
        norms = np.linalg.norm(rows, axis=1)
        norms[norms == 0] = 1.0
        return rows / norms[:, None]

    M, M_ref = normalise(np.column_stack([A, b])), normalise(np.column_stack([A_ref, b_ref]))
    if M.shape != M_ref.shape:
        return False
    used: set[int] = set()
    for row in M:
        hit = [
            i for i in range(len(M_ref)) if i not in used and np.allclose(row, M_ref[i], atol=tol)
        ]
        if not hit:
            return False
        used.add(hit[0])
    return True


def check_qp_113(func: Callable) -> Verdict:
    r"""Check ``func(a, b, C, d, u, rho) -> (H, f, A, bvec)``, the QP (113) of one level.

    Unknown :math:`y = [x, w_1, \dots, w_m]`; cost :math:`\tfrac12 y^\top H y + f^\top y`, equal
    to :math:`(a x - b)^2 + \rho\|w\|^2` up to a constant; constraints :math:`A y - b_{vec} \le 0`:
    the hard row :math:`x \le u` and one row :math:`c_k x - w_k \le d_k` per soft row (any order,
    any positive scaling of a row).

    Parameters
    ----------
    func : callable
        Same arguments as in :func:`check_level_optimum`; returns ``H`` ``(m+1, m+1)``, ``f``
        ``(m+1,)``, ``A`` ``(m+1, m+1)``, ``bvec`` ``(m+1,)``.

    Returns
    -------
    Verdict
        True when every generated level is answered right.
    """
    fb = Feedback("nb04, exercise 2: the QP data (113)")
    for a, b, C, d, u, rho in _random_levels(np.random.default_rng(42)):
        out = _call(fb, func, (a, b, C, d, u, rho), "H, f, A, bvec")
        if out is None:
            return fb.done()
        try:
            H, f, A, bvec = out
        except (TypeError, ValueError):
            fb.fail("the function does not return four arrays", "return H, f, A, bvec")
            return fb.done()
        k = len(C) + 1
        rows = np.shape(A)[0] if np.ndim(A) == 2 else None
        if rows is not None and rows != k:
            fb.fail(
                f"for a level with {len(C)} soft rows A has {rows} rows",
                "one row per inequality: the hard row and one relaxed row per soft row; "
                "no rows w >= 0 are needed, the cost keeps each slack as small as its row "
                "allows"
                if rows > k
                else "one row per inequality: the hard row and one relaxed row per soft row",
            )
            return fb.done()
        # a column (k, 1) or a row (1, k) says the same as a vector (k,)
        f, bvec = (
            np.reshape(v, -1) if np.size(v) == k and np.ndim(v) == 2 else v for v in (f, bvec)
        )
        arrays = [
            as_array(fb, v, shape, name)
            for v, shape, name in [
                (H, (k, k), "H"),
                (f, (k,), "f"),
                (A, (k, k), "A"),
                (bvec, (k,), "bvec"),
            ]
        ]
        if any(v is None for v in arrays):
            return fb.done()
        H, f, A, bvec = arrays
        H_ref = np.diag([2 * a * a] + [2 * rho] * len(C))
        f_ref = np.concatenate([[-2 * a * b], np.zeros(len(C))])
        A_ref = np.vstack([np.eye(1, k), np.column_stack([C, -np.eye(len(C))])])
        b_ref = np.concatenate([[u], d])
        if not np.allclose(H, H_ref, atol=1e-9):
            if np.allclose(H, H_ref / 2, atol=1e-9):
                fb.fail(
                    "H is half of what it should be",
                    "the cost is 1/2 y^T H y: H is twice the matrix of the quadratic form",
                )
            elif np.allclose(np.diag(H)[1:], rho, atol=1e-9) and np.isclose(H[0, 0], 2 * a * a):
                fb.fail(
                    "the slack entries of H weight the slacks by rho / 2, as (114) does",
                    "rho * w^2 = 1/2 * (2 rho) w^2: the slack diagonal holds 2 rho",
                )
            else:
                fb.fail(
                    "H is not the Hessian of the level cost",
                    "differentiate the cost twice in each unknown: x appears only in the "
                    "equality's square, each w_k only in its own rho w_k^2",
                )
        elif not np.allclose(f, f_ref, atol=1e-9):
            if np.allclose(f, -f_ref, atol=1e-9):
                fb.fail(
                    "f has the wrong sign (the sign printed in (114))",
                    "the linear term of (a x - b)^2 is -2 a b x, as l = -2 A^T b in (34)",
                )
            else:
                fb.fail(
                    "f is not the linear term of the level cost",
                    "only x has a linear term; the slacks have none",
                )
        elif not _rows_match(A, bvec, A_ref, b_ref):
            if _rows_match(A, -bvec, A_ref, b_ref):
                fb.fail(
                    "the rows of A are right but bvec has the wrong sign (the sign printed in "
                    "(114))",
                    "with A y - bvec <= 0 the row x <= u needs bvec = +u",
                )
            elif _rows_match(A * np.concatenate([[1.0], -np.ones(len(C))]), bvec, A_ref, b_ref):
                fb.fail(
                    "the slack columns of A have the wrong sign",
                    "a slack relaxes its row, c x - w <= d: its column holds -1",
                )
            elif not np.any(np.all(np.abs(A[:, 1:]) < 1e-12, axis=1)):
                fb.fail(
                    "no row of A is free of slacks",
                    "the hard row x <= u has zeros in the slack columns",
                )
            else:
                fb.fail(
                    "the rows [A | bvec] do not encode the hard row and the relaxed rows",
                    "one row per inequality, written as row . y - bvec <= 0",
                )
        if not fb.ok:
            return fb.done()
    return fb.done("Correct: (113) with the signs of (34) and the slack weight of the cost.")


def check_rho_threshold(func: Callable) -> Verdict:
    r"""Check ``func(u, c) -> rho``: where the optimum of variant 2 leaves the hard bound.

    The level of variant 2 with the hard bound :math:`x \le u` and the soft row :math:`x \le c`:
    :math:`(0.5x - 2)^2 + \rho(w_1^2 + w_2^2)`, :math:`-x - w_1 \le -5`, :math:`x - w_2 \le c`.
    The answer is the largest :math:`\rho` at which :math:`x^* = u` (for :math:`c < 2u - 5`,
    :math:`u < 4`, both soft rows violated at :math:`x = u`).

    Parameters
    ----------
    func : callable
        ``func(u, c)`` with floats; returns a float.

    Returns
    -------
    Verdict
        True when every generated pair is answered right (relative 1e-6).
    """
    fb = Feedback("nb04, exercise 3: the slack weight at which x* leaves the hard bound")
    rng = np.random.default_rng(43)
    pairs = [(3.2, -0.5)] + [
        (float(u), float(rng.uniform(-1.0, 2 * u - 5.2))) for u in rng.uniform(2.8, 3.8, size=4)
    ]
    for u, c in pairs:
        out = call_own(fb, func, u, c, forbidden=_FORBIDDEN, returns="a number rho")
        if out is None:
            return fb.done()
        v = as_array(fb, out, None, "rho")
        if v is None:
            return fb.done()
        if v.size != 1:
            fb.fail("return one number")
            return fb.done()
        rho = float(v.reshape(-1)[0])
        # d/dx of the cost at x = u is (0.5u - 2) + 2 rho (2u - 5 - c), zero at the threshold
        ref = (2.0 - 0.5 * u) / (2.0 * (2.0 * u - 5.0 - c))
        if np.isclose(rho, ref, rtol=1e-6, atol=0):
            continue
        if rho <= 0:
            fb.fail("rho is not positive", "a slack weight is positive")
        elif np.isclose(rho, 2 * ref, rtol=1e-6) or np.isclose(rho, ref / 2, rtol=1e-6):
            fb.fail(
                "off by a factor 2",
                "the derivative of (0.5x - 2)^2 is 2 * 0.5 * (0.5x - 2), and of rho w^2 it "
                "is 2 rho w dw/dx",
            )
        elif np.isclose(rho, -ref, rtol=1e-6):
            fb.fail("the sign is wrong", "x* stays at u while the cost still decreases there")
        else:
            fb.fail(
                "rho is not the threshold",
                "write the derivative of the cost at x = u (both soft rows violated) and "
                "find the rho that makes it zero",
            )
        return fb.done()
    return fb.done("Correct: below this rho the hard bound is active, above it x* moves inside.")
