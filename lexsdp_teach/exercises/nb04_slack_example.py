r"""Checkers for the exercises of notebook 04, the slack-variable example (thesis Appendix A.1).

Three exercises:

* :func:`check_modified_example` — optimum ``[x, w1, w2]`` of a modified version of (111);
* :func:`check_qp_matrices` — the QP data ``H, f, A, b`` of (113)-(114) for variant 2 of the
  example, with the cost (112) taken literally (slacks weighted like the equality);
* :func:`check_rho_threshold` — the largest slack weight for which variant 2's optimum still
  sits on the hard constraint :math:`x \le 3`.

The problem data are available as :func:`exercise_tasks` and :func:`variant2_tasks`, so the
notebook and the checker use the same numbers.
"""

from __future__ import annotations

import numpy as np

from .. import Task, solve
from ..methods.lexqp import build_level_qp
from ..problems import LevelProblem
from ._feedback import Feedback, Verdict, as_array, close, compare, missing

__all__ = [
    "exercise_tasks",
    "variant2_tasks",
    "check_modified_example",
    "check_qp_matrices",
    "check_rho_threshold",
]


def exercise_tasks() -> list[Task]:
    r"""Return the modified example of exercise 1.

    Priority 1: :math:`x - 4 \le 0`. Priority 2: :math:`0.5 x - 2 = 0`, :math:`-x + 5 \le 0`
    (slack :math:`w_1`), :math:`x - 1 \le 0` (slack :math:`w_2`). Slack weight 1, i.e. the cost
    (112) as printed: :math:`\|0.5x - 2\|^2 + \|w\|^2`.
    """
    return [
        Task.inequality("hard", [1.0], 4.0, priority=1),
        Task.equality("eq", [0.5], 2.0, priority=2),
        Task.inequality("w1", [-1.0], -5.0, priority=2),
        Task.inequality("w2", [1.0], 1.0, priority=2),
    ]


def variant2_tasks(upper: float = 0.0) -> list[Task]:
    r"""Return variant 2 of (111), with :math:`x \le` ``upper`` as the last task.

    The thesis replaces :math:`x - 3.5 \le 0` by :math:`x \le 0` (``upper = 0``).
    """
    return [
        Task.inequality("hard", [1.0], 3.0, priority=1),
        Task.equality("eq", [0.5], 2.0, priority=2),
        Task.inequality("w1", [-1.0], -5.0, priority=2),
        Task.inequality("w2", [1.0], upper, priority=2),
    ]


def _optimum(tasks: list[Task], slack_weight: float) -> np.ndarray:
    """Return ``[x, w1, w2]`` of the lexicographic optimum of a 1-unknown slack example."""
    sol = solve(tasks, method="lexqp", slack_weight=slack_weight)
    lv = sol.levels[1]
    return np.array([sol.x[0], lv.slacks["w1"][0], lv.slacks["w2"][0]])


def check_modified_example(answer) -> Verdict:
    r"""Check ``[x, w1, w2]``, the optimum of the second level of :func:`exercise_tasks`.

    Parameters
    ----------
    answer
        Three numbers: :math:`x^*` and the two slacks :math:`w_1^*, w_2^*` at the optimum.

        Whether the answer is right (to 1e-4).
    """
    fb = Feedback("nb04, exercise 1: the modified slack example")
    if missing(fb, answer):
        return fb.done()
    y = as_array(fb, answer, (3,), "your answer [x, w1, w2]")
    if y is None:
        return fb.done()
    tasks = exercise_tasks()
    ref = _optimum(tasks, 1.0)
    x, w = y[0], y[1:]
    tol = 1e-4
    if not abs(x - ref[0]) <= tol:
        half = _optimum(tasks, 0.5)
        eq_only = solve(tasks[:2], method="lexqp").x[0]
        if x > 4 + tol:
            fb.fail(f"x = {x:.4g} violates the priority-1 task x - 4 <= 0",
                    "priority 1 is a hard constraint for level 2: it never gets a slack")
        elif abs(x - half[0]) <= tol:
            fb.fail(f"x = {x:.4g} is the optimum with the slacks weighted by 1/2, as in (113)",
                    "this exercise takes (112) literally: ||0.5x - 2||^2 + ||w||^2, slack "
                    "weight 1")
        elif abs(x - eq_only) <= tol:
            fb.fail(f"x = {x:.4g} minimises the equality task alone",
                    "the violated inequalities of priority 2 add w1^2 + w2^2 to the cost; "
                    "they pull x away from 4")
        else:
            fb.fail(f"x = {x:.4g} is not the optimum",
                    "on the interval where both inequalities are violated, w1 = 5 - x and "
                    "w2 = x - 1; set the derivative of (0.5x - 2)^2 + w1^2 + w2^2 to zero "
                    "and check the result against the hard constraint")
    if np.any(w < -tol):
        fb.fail(f"the slacks {np.round(w, 4)} contain a negative entry",
                "at the optimum a slack is w = max(J x - b, 0) >= 0; check the sign of "
                "-x + 5 <= 0 and x - 1 <= 0")
    else:
        consistent = np.maximum(np.array([-x + 5.0, x - 1.0]), 0.0)
        if not close(w, consistent, tol):
            fb.fail(f"the slacks {np.round(w, 4)} do not match your x = {x:.4g}: the smallest "
                    f"admissible slacks there are {np.round(consistent, 4)}",
                    "w1 >= -x + 5 and w2 >= x - 1, and minimising ||w||^2 makes each as small "
                    "as allowed")
        elif fb.ok is False and close(w, ref[1:], tol):
            fb.note("your slacks are right; only x is off")
    return fb.done(f"Correct: x* = {ref[0]:.4f}, w* = {np.round(ref[1:], 4)}; both "
                   "inequalities are violated and both rows would be locked for lower levels.")


def _reference_qp(slack_weight: float = 1.0):
    """Return (H, f, A, b) of variant 2 in the thesis's row order, from the package."""
    problem = LevelProblem(
        priority=2, task_names=("eq", "w1", "w2"),
        A=np.array([[0.5]]), b=np.array([2.0]),
        C=np.array([[-1.0], [1.0]]), d=np.array([-5.0, 0.0]),
        C_hard=np.array([[1.0]]), d_hard=np.array([3.0]),
        E_lock=np.zeros((0, 1)), g_lock=np.zeros(0),
        x0=np.zeros(1), N=np.eye(1), slack_weight=slack_weight,
    )
    qp = build_level_qp(problem)
    order = [2, 0, 1]  # the package puts slack rows first; (114) puts the hard row first
    return qp.H, qp.f, qp.C[order], qp.d[order]


def _rows_match(A, b, A_ref, b_ref, tol=1e-6) -> bool:
    """Return whether [A | b] and [A_ref | b_ref] hold the same rows (any order and scale)."""
    M = np.column_stack([A, b])
    M_ref = np.column_stack([A_ref, b_ref])

    def normalise(rows):
        norms = np.linalg.norm(rows, axis=1)
        norms[norms == 0] = 1.0
        return rows / norms[:, None]

    M, M_ref = normalise(M), normalise(M_ref)
    used = set()
    for row in M:
        hit = [i for i in range(len(M_ref)) if i not in used and close(row, M_ref[i], tol)]
        if not hit:
            return False
        used.add(hit[0])
    return len(used) == len(M_ref)


def check_qp_matrices(H, f, A, b) -> Verdict:
    r"""Check the QP data of variant 2 written in the form (113).

    The unknown is :math:`y = [x, w_1, w_2]`; the cost is
    :math:`\tfrac12 y^\top H y + f^\top y`, equal to (112) *as printed*,
    :math:`\|0.5x - 2\|^2 + \|w\|^2`, up to a constant; the constraints are
    :math:`A y - b \le 0`, one row per inequality (the hard one first, as in (114); any order
    and any positive scaling of a row is accepted).

    Parameters
    ----------
    H, f, A, b
        Shapes ``(3, 3)``, ``(3,)``, ``(3, 3)``, ``(3,)``.

        Whether the data are right.
    """
    fb = Feedback("nb04, exercise 2: the QP data (113)-(114) of variant 2")
    if missing(fb, H, f, A, b):
        return fb.done()
    H = as_array(fb, H, (3, 3), "H")
    f = as_array(fb, f, (3,), "f")
    A = as_array(fb, A, (3, 3), "A")
    b = as_array(fb, b, (3,), "b")
    if any(v is None for v in (H, f, A, b)):
        return fb.done()
    H_ref, f_ref, A_ref, b_ref = _reference_qp(1.0)
    compare(fb, H, H_ref, "H", [
        (_reference_qp(0.5)[0],
         "H = diag(0.5, 1, 1) is the thesis's (114): it weights the slacks by 1/2",
         "with 1/2 y^T H y, the term ||w||^2 of (112) needs 2 on the slack diagonal"),
        (H_ref / 2, "H is half of what it should be",
         "the cost is 1/2 y^T H y + f^T y, so H is twice the matrix of the quadratic form: "
         "(0.5x)^2 = 1/2 * (2 * 0.25) x^2")],
        (f"H = {np.round(H, 4).tolist()} is not the Hessian of (112)",
         "H is twice the matrix of the quadratic part of (112): expand the squares"),
        atol=1e-6, rtol=0)
    compare(fb, f, f_ref, "f", [
        (-f_ref, "f has the wrong sign (the sign printed in (114))",
         "expand (0.5x - 2)^2 = 0.25x^2 - 2x + 4: the linear term is -2x, so f = [-2, 0, 0]")],
        (f"f = {np.round(f, 4).tolist()} is not the linear term of (112)",
         "f = -2 L^T m for the least-squares form ||L y - m||^2 (thesis (34)); the slacks "
         "have no linear term"), atol=1e-6, rtol=0)
    if not _rows_match(A, b, A_ref, b_ref):
        if _rows_match(A, -b, A_ref, b_ref):
            fb.fail("the rows of A are right but b has the wrong sign (the sign printed in "
                    "(114))",
                    "with A y - b <= 0 the hard row x - 3 <= 0 needs b = +3, and -x - w1 + 5 <= 0 "
                    "needs b = -5")
        elif _rows_match(A * np.array([1.0, -1.0, -1.0]), b, A_ref, b_ref):
            fb.fail("the slack columns of A have the wrong sign",
                    "a slack relaxes its row: c x - w <= d, so the slack column holds -1")
        elif not np.any(np.all(np.abs(A[:, 1:]) < 1e-12, axis=1)):
            fb.fail("no row of A is free of slack variables",
                    "the priority-1 task is a hard constraint: its row has zeros in the slack "
                    "columns")
        else:
            fb.fail("the constraint rows [A | b] do not encode the three inequalities",
                    "one row per inequality (the hard one and the two relaxed by a slack), "
                    "each written as (row) . [x, w1, w2] - b <= 0")
    return fb.done("Correct: these are (113)-(114) with the signs fixed and the slack weight "
                   "of (112).")


def _x_of_rho(rho: float) -> float:
    return float(solve(variant2_tasks(), method="lexqp", slack_weight=rho).x[0])


def _threshold(lo: float = 1e-3, hi: float = 10.0, iters: int = 45) -> float:
    """Bisection on the slack weight: the largest rho with x*(rho) = 3."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        if _x_of_rho(mid) >= 3.0 - 1e-9:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def check_rho_threshold(rho) -> Verdict:
    r"""Check the largest slack weight :math:`\rho` at which variant 2 has :math:`x^* = 3`.

    At and below it the hard constraint :math:`x \le 3` is active.

    Parameters
    ----------
    rho
        A positive number.

        Whether ``rho`` is the threshold (to 1e-4).
    """
    fb = Feedback("nb04, exercise 3: the slack weight at which x* leaves the hard constraint")
    if missing(fb, rho):
        return fb.done()
    v = as_array(fb, rho, (), "rho")
    if v is None:
        return fb.done()
    rho = float(v)
    ref = _threshold()
    if rho <= 0:
        fb.fail(f"rho = {rho:g} is not a valid slack weight", "the slack weight is positive")
    elif abs(rho - ref) > 1e-4:
        x = _x_of_rho(rho)
        if x >= 3.0 - 1e-9:
            fb.fail(f"at rho = {rho:g} the optimum is still x* = 3: the threshold is larger",
                    "the slacks pull x down towards the middle of 0 and 5 more strongly as rho "
                    "grows")
        else:
            fb.fail(f"at rho = {rho:g} the optimum is x* = {x:.4f} < 3 already: the threshold "
                    "is smaller",
                    "write x*(rho) from the derivative of (0.5x - 2)^2 + rho[(5 - x)^2 + x^2] "
                    "and solve x*(rho) = 3")
    return fb.done(f"Correct: rho = {ref:.4f}. Below it the hard row x <= 3 is active; above "
                   "it the optimum moves towards 2.5 as rho grows.")
