r"""Checkers for the exercises of notebook 03 (the QP approaches, thesis 2.4.2, (33)-(47)).

Three exercises:

* :func:`check_normalisation` — the normalisation factor :math:`h_i` of the weighted QP (36);
* :func:`check_geq_task` — a ":math:`\ge`" task written as :meth:`Task.inequality`;
* :func:`check_stack` — an equality above three inequalities, solved by the lexicographic QP.
"""

from __future__ import annotations

import numpy as np

from ..api import solve
from ..errors import LexError
from ..tasks import Kind, Task
from ._feedback import Feedback, Verdict, call, compare, missing, numbers, task_list

__all__ = ["check_geq_task", "check_normalisation", "check_stack"]


def check_normalisation(func) -> Verdict:
    r"""Check ``func(J)``: the normalisation factor :math:`h_i` of the weighted QP (36).

    :math:`h_i` is the spectral norm of the task's Hessian :math:`H_i = 2 J_i^\top J_i`.

    Parameters
    ----------
    func : callable
        Returns one number for a task Jacobian ``J`` of shape ``(r, n)``.
    """
    fb = Feedback("nb03, exercise 1: the normalisation h_i")
    rng = np.random.default_rng(21)
    tests = [np.array([[3.0, 0.0, 0.0], [0.0, 0.1, 0.0]]), rng.normal(size=(2, 4)),
             rng.normal(size=(1, 3)) * 5.0, rng.normal(size=(3, 3))]
    for J in tests:
        out = call(fb, func, J.copy(), returns="one number")
        if not fb.ok:
            return fb.done()
        arr = numbers(fb, out, 1, "one number: a norm of a matrix is a single number", "your h")
        if arr is None:
            return fb.done()
        h = float(arr[0])
        s = np.linalg.svd(J, compute_uv=False)
        ref = 2.0 * s[0] ** 2
        if compare(fb, h, ref, "your h", [
                (s[0] ** 2, "your h is ||J^T J||_2: the factor 2 of H = 2 J^T J is missing",
                 "H is the Hessian of ||J x - b||^2, see (34)-(35)"),
                (s[0], "your h is ||J||_2, the norm of the Jacobian, not of the Hessian",
                 "h_i = ||H_i||_2 with H_i = 2 J_i^T J_i"),
                (np.linalg.norm(2.0 * J.T @ J, "fro"), "your h is the Frobenius norm of H",
                 "the spectral norm is the largest singular value: np.linalg.norm(H, 2)"),
                (ref**2, "your h is the largest eigenvalue of H^T H, without the square root",
                 "the spectral norm is the square root of it")],
                (f"for J = {np.round(J, 3).tolist()} you return {h:.6g}",
                 "build H = 2 J^T J and take its spectral norm"), rtol=1e-8):
            continue
        return fb.done()
    return fb.done("Correct: h_i = ||2 J^T J||_2 = 2 sigma_max(J)^2, so scaling a task's J and "
                   "rhs by c leaves its term (w_i/h_i) ||J x - b||^2 unchanged.")


def _normalised(task: Task):
    """The rows of a one-row task scaled to a unit normal: ``(J / |J|, rhs / |J|)``."""
    norm = np.linalg.norm(task.J[0])
    return task.J[0] / norm, task.rhs[0] / norm


def check_geq_task(task) -> Verdict:
    r"""Check a :class:`Task` that asks :math:`x_1 + 2 x_2 \ge 1`, for :math:`x \in \mathbb R^2`.

    The package writes every inequality task as :math:`J x \le b`.

    Parameters
    ----------
    task : Task
    """
    fb = Feedback("nb03, exercise 2: a >= task")
    if missing(fb, task, hint="pass one Task, built with Task.inequality(name, J, rhs)"):
        return fb.done()
    if not isinstance(task, Task):
        fb.fail(f"the answer is a {type(task).__name__}, not a Task",
                "build it with Task.inequality(name, J, rhs)")
        return fb.done()
    if task.n != 2:
        fb.fail(f"the task has {task.n} columns; x has 2 components")
        return fb.done()
    if task.rows != 1:
        fb.fail(f"the task has {task.rows} rows; one inequality is one row")
        return fb.done()
    if task.kind is Kind.EQUALITY:
        fb.fail("the task is an equality: it asks x1 + 2 x2 = 1, a line, not a half-plane",
                "use Task.inequality(...)")
        return fb.done()
    row, rhs = _normalised(task)
    ref_row, ref_rhs = np.array([-1.0, -2.0]) / np.sqrt(5.0), -1.0 / np.sqrt(5.0)
    if np.allclose(row, -ref_row) and np.isclose(rhs, -ref_rhs):
        fb.fail("your task asks x1 + 2 x2 <= 1: the other half-plane",
                "multiply both sides of x1 + 2 x2 >= 1 by -1 to get the <= form")
    elif np.allclose(row, ref_row) and np.isclose(rhs, -ref_rhs):
        fb.fail("J is right but the right-hand side has the wrong sign",
                "negate both sides: -x1 - 2 x2 <= -1")
    elif np.allclose(row, -ref_row) and np.isclose(rhs, ref_rhs):
        fb.fail("the right-hand side is negated but J is not",
                "negate both sides: -x1 - 2 x2 <= -1")
    elif not (np.allclose(row, ref_row) and np.isclose(rhs, ref_rhs)):
        fb.fail(f"your task asks {task.J[0].tolist()} x <= {task.rhs[0]:g}, another half-plane",
                "J x <= rhs must hold exactly where x1 + 2 x2 >= 1 does")
    return fb.done("Correct: -x1 - 2 x2 <= -1 (any positive multiple of it works too).")


STACK_EQUALITY = ([1.0, 1.0], 1.0)
r"""The equality task of :func:`check_stack`: :math:`x_1 + x_2 = 1`."""

STACK_INEQUALITIES = (([-1.0, 0.0], -2.0), ([0.0, -1.0], 0.0), ([1.0, 0.0], 3.0))
r"""The inequality tasks of :func:`check_stack` as rows :math:`c^\top x \le d`:
:math:`x_1 \ge 2`, :math:`x_2 \ge 0`, :math:`x_1 \le 3`."""


def _reference_stack() -> list[Task]:
    (a, b) = STACK_EQUALITY
    tasks = [Task.equality("line", [a], [b], priority=1)]
    for k, (row, d) in enumerate(STACK_INEQUALITIES):
        tasks.append(Task.inequality(f"ineq{k + 1}", [row], [d], priority=2))
    return tasks


def check_stack(tasks) -> Verdict:
    r"""Check the stack: the line :math:`x_1 + x_2 = 1` first, then three inequalities.

    At priority 2, all three of :math:`x_1 \ge 2`, :math:`x_2 \ge 0`, :math:`x_1 \le 3` (one
    level). The unknown is :math:`x \in \mathbb R^2`; the solver is ``method="lexqp"``.

    Parameters
    ----------
    tasks : list of Task
    """
    fb = Feedback("nb03, exercise 3: a line above three inequalities")
    tasks = task_list(fb, tasks, 2)
    if tasks is None:
        return fb.done()
    eqs = [t for t in tasks if t.kind is Kind.EQUALITY]
    ineqs = [t for t in tasks if t.kind is Kind.INEQUALITY]
    rows = [(t, k) for t in ineqs for k in range(t.rows)]
    if len(eqs) != 1 or eqs[0].rows != 1:
        n_eq = sum(t.rows for t in eqs)
        hint = "the only equality is the line x1 + x2 = 1"
        if n_eq > 1:
            hint += "; the three others are inequalities (Task.inequality)"
        fb.fail(f"the stack has {n_eq} equality rows, expected 1", hint)
        return fb.done()
    if len(rows) != 3:
        fb.fail(f"the stack has {len(rows)} inequality rows, expected 3")
        return fb.done()
    line = eqs[0]
    row, rhs = _normalised(line)
    ref_row = np.array(STACK_EQUALITY[0]) / np.sqrt(2.0)
    if not ((np.allclose(row, ref_row) and np.isclose(rhs, 1 / np.sqrt(2.0)))
            or (np.allclose(row, -ref_row) and np.isclose(rhs, -1 / np.sqrt(2.0)))):
        fb.fail(f"the equality asks {line.J[0].tolist()} x = {line.rhs[0]:g}, not x1 + x2 = 1")
    wanted = [(np.array(r) / np.linalg.norm(r), d / np.linalg.norm(r))
              for r, d in STACK_INEQUALITIES]
    labels = ["x1 >= 2", "x2 >= 0", "x1 <= 3"]
    found = []
    for t, k in rows:
        norm = np.linalg.norm(t.J[k])
        found.append((t.J[k] / norm, t.rhs[k] / norm))
    for (w_row, w_d), label in zip(wanted, labels, strict=True):
        if any(np.allclose(f_row, w_row) and np.isclose(f_d, w_d) for f_row, f_d in found):
            continue
        if any(np.allclose(f_row, -w_row) and np.isclose(f_d, -w_d) for f_row, f_d in found):
            fb.fail(f"the inequality {label} points the wrong way",
                    "the package asks J x <= rhs: write a >= b as -a <= -b")
        else:
            fb.fail(f"no inequality row says {label}")
    if not fb.ok:
        return fb.done()
    p_line = line.priority
    p_ineq = {t.priority for t in ineqs}
    if len(p_ineq) > 1:
        fb.fail("the three inequalities are on different levels",
                "give them one priority, so that they share a level (and its slack cost)")
    elif p_line == min(p_ineq):
        fb.fail("the line and the inequalities share a level, so the line can be traded "
                "against the slacks", "give the line priority 1 and the inequalities 2")
    elif p_line > min(p_ineq):
        fb.fail("the priorities are swapped: the inequalities are above the line",
                "priority 1 (the highest) goes to the line")
    if not fb.ok:
        return fb.done()
    try:
        x = solve(tasks, method="lexqp").x
    except LexError as exc:
        fb.fail(f"solve(...) failed on your stack: {exc}")
        return fb.done()
    x_ref = solve(_reference_stack(), method="lexqp").x
    if not np.allclose(x, x_ref, atol=1e-6):
        fb.fail(f"your stack gives x = {np.round(x, 4)}, not the answer of the stack asked for")
    return fb.done(f"Correct: x = {np.round(x_ref, 4)}. On the line, x1 >= 2 and x2 >= 0 "
                   "cannot both hold, so their slacks share the violation.")
