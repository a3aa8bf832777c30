r"""Checkers for the exercises of notebook 03 (the QP approaches, thesis 2.4.2, (33)-(47)).

Four exercises, three of them functions the checker calls on inputs it draws:

* :func:`check_normalisation` — the normalisation factor :math:`h_i` of the weighted QP (36);
* :func:`check_band_task` — a two-sided bound :math:`l \le J x \le u` as one
  :meth:`Task.inequality`;
* :func:`check_line_stack` — an equality above a level of half-planes, for any data;
* :func:`check_slack_prediction` — what the slacks of the notebook's example do (multiple
  choice).

No message names the expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..api import solve
from ..errors import LexError
from ..methods.wqp import build_wqp
from ..tasks import Kind, Task
from ._feedback import (
    Feedback,
    Verdict,
    call,
    call_own,
    compare,
    multiple_choice,
    numbers,
    task_list,
)

__all__ = [
    "SLACK_CHOICES",
    "check_band_task",
    "check_line_stack",
    "check_normalisation",
    "check_slack_prediction",
]


def check_normalisation(func: Callable) -> Verdict:
    r"""Check ``func(J)``: the normalisation factor :math:`h_i` of the weighted QP (36).

    :math:`h_i` is the spectral norm of the task's Hessian :math:`H_i = 2 J_i^\top J_i`.

    Parameters
    ----------
    func : callable
        Returns one number for a task Jacobian ``J`` of shape ``(r, n)``.

    Returns
    -------
    Verdict
        True when the value is right for every test Jacobian.
    """
    fb = Feedback("nb03, exercise 1: the normalisation h_i")
    rng = np.random.default_rng()
    tests = [
        np.array([[3.0, 0.0, 0.0], [0.0, 0.1, 0.0]]),
        rng.normal(size=(2, 4)),
        rng.normal(size=(1, 3)) * 5.0,
        rng.normal(size=(3, 3)),
    ]
    for J in tests:
        out = call_own(fb, func, J.copy(), forbidden=[build_wqp], returns="one number")
        if not fb.ok:
            return fb.done()
        arr = numbers(fb, out, 1, "one number: a norm of a matrix is a single number", "your h")
        if arr is None:
            return fb.done()
        h = float(arr[0])
        s = np.linalg.svd(J, compute_uv=False)
        ref = 2.0 * s[0] ** 2
        if compare(
            fb,
            h,
            ref,
            "your h",
            [
                (
                    s[0] ** 2,
                    "your h is ||J^T J||_2: the factor 2 of H = 2 J^T J is missing",
                    "H is the Hessian of ||J x - b||^2, see (34)-(35)",
                ),
                (
                    s[0],
                    "your h is ||J||_2, the norm of the Jacobian, not of the Hessian",
                    "h_i = ||H_i||_2 with H_i = 2 J_i^T J_i",
                ),
                (
                    np.linalg.norm(2.0 * J.T @ J, "fro"),
                    "your h is the Frobenius norm of H",
                    "the spectral norm is the largest singular value: np.linalg.norm(H, 2)",
                ),
                (
                    ref**2,
                    "your h is the largest eigenvalue of H^T H, without the square root",
                    "the spectral norm is the square root of it",
                ),
            ],
            (
                f"for J = {np.round(J, 3).tolist()} your h is wrong",
                "build H = 2 J^T J and take its spectral norm",
            ),
            rtol=1e-8,
        ):
            continue
        return fb.done()
    return fb.done(
        "Correct: h_i = ||2 J^T J||_2 = 2 sigma_max(J)^2, so scaling a task's J and "
        "rhs by c leaves its term (w_i/h_i) ||J x - b||^2 unchanged."
    )


def _row_kind(row: np.ndarray, rhs: float, J_row: np.ndarray, lower: float, upper: float) -> str:
    """Which half-space a row ``row . x <= rhs`` is, compared with the band's two sides."""
    scale = np.linalg.norm(row)
    if scale == 0:
        return "zero"
    row, rhs = row / scale, rhs / scale
    norm = np.linalg.norm(J_row)
    unit, up, lo = J_row / norm, upper / norm, lower / norm
    for kind, (r, d) in {
        "upper": (unit, up),
        "lower": (-unit, -lo),
        "lower, wrong side": (unit, lo),
        "lower, J only": (-unit, lo),
        "lower, rhs only": (unit, -lo),
        "upper, wrong side": (-unit, -up),
    }.items():
        if np.allclose(row, r, atol=1e-9) and np.isclose(rhs, d, atol=1e-9):
            return kind
    return "other"


def check_band_task(func: Callable) -> Verdict:
    r"""Check ``func(name, J, lower, upper)``: the band :math:`l \le J x \le u` as one task.

    The package writes every inequality as :math:`J x \le b` (the convention of
    notebook 03 for (33)), so the band is one :meth:`Task.inequality` with :math:`2r` rows:
    :math:`J x \le u` and :math:`-J x \le -l` (rows may be scaled by positive numbers). The
    checker draws the Jacobians and bounds.

    Parameters
    ----------
    func : callable
        ``func(name, J, lower, upper)`` with ``J`` of shape ``(r, n)`` and ``lower``,
        ``upper`` of shape ``(r,)``; returns one :class:`~lexsdp_teach.Task`.

    Returns
    -------
    Verdict
        True when the task allows exactly the band, for every test input.
    """
    fb = Feedback("nb03, exercise 2: a two-sided bound as one task")
    rng = np.random.default_rng()
    for r, n in [(1, 2), (3, 4), (2, 5)]:
        J = rng.normal(size=(r, n))
        lower = rng.uniform(-2.0, 0.0, r)
        upper = lower + rng.uniform(0.5, 2.0, r)
        task = call(
            fb,
            func,
            "band",
            J.copy(),
            lower.copy(),
            upper.copy(),
            returns="one Task built with Task.inequality",
        )
        if not fb.ok:
            return fb.done()
        if not isinstance(task, Task):
            fb.fail(
                f"the answer is a {type(task).__name__}, not a Task",
                "build it with Task.inequality(name, J_rows, rhs)",
            )
            return fb.done()
        if task.n != n:
            fb.fail(f"the task has {task.n} columns for x of size {n}")
            return fb.done()
        if task.kind is Kind.EQUALITY:
            fb.fail(
                "the task is an equality: it pins J x to one value instead of a band",
                "use Task.inequality(...)",
            )
            return fb.done()
        found: dict[int, list[str]] = {}
        for k in range(task.rows):
            for j in range(r):
                kind = _row_kind(task.J[k], task.rhs[k], J[j], lower[j], upper[j])
                if kind != "other":
                    found.setdefault(j, []).append(kind)
                    break
        problems = [kind for kinds_j in found.values() for kind in kinds_j]
        if "lower, wrong side" in problems:
            fb.fail(
                "a lower-bound row reads J x <= l: it allows everything below the lower bound",
                "write J x >= l as -J x <= -l: negate both sides",
            )
        elif "lower, J only" in problems:
            fb.fail(
                "a lower-bound row negates J but not the bound", "negate both sides: -J x <= -l"
            )
        elif "lower, rhs only" in problems:
            fb.fail(
                "a lower-bound row negates the bound but not J", "negate both sides: -J x <= -l"
            )
        elif "upper, wrong side" in problems:
            fb.fail("an upper-bound row points the wrong way", "the upper side is J x <= u")
        elif task.rows == r:
            fb.fail(
                f"the task has {r} row(s) for {r} bounded coordinate(s): only one side of the band",
                "stack the upper rows and the lower rows: 2r rows",
            )
        elif task.rows != 2 * r or any(
            sorted(found.get(j, [])) != ["lower", "upper"] for j in range(r)
        ):
            fb.fail(
                f"with J of shape {J.shape} the task's rows do not say "
                "'lower <= J x <= upper', one upper and one lower row per coordinate",
                "stack J over -J, and upper over -lower",
            )
        if not fb.ok:
            return fb.done()
    return fb.done(
        "Correct: one inequality task with 2r rows, [J; -J] x <= [u; -l]. Joint "
        "limits are written this way."
    )


def _oriented(c: np.ndarray, d: float, sense: str) -> tuple[np.ndarray, float]:
    """The row of ``c . x (sense) d`` in the package's form ``row . x <= rhs``."""
    return (c, d) if sense == "<=" else (-c, -d)


def _reference_line_stack(line, halfplanes) -> list[Task]:
    a, b = line
    tasks = [Task.equality("line", [a], [b], priority=1)]
    rows = [_oriented(np.asarray(c, float), float(d), sense) for c, d, sense in halfplanes]
    tasks.append(
        Task.inequality("half-planes", [r for r, _ in rows], [d for _, d in rows], priority=2)
    )
    return tasks


def _line_stack_data(rng) -> tuple[tuple, list]:
    a = rng.normal(size=2)
    line = (a, float(rng.normal()))
    halfplanes = []
    for sense in rng.permutation(["<=", ">=", ">=", "<="]):
        c = rng.normal(size=2)
        halfplanes.append((c, float(rng.normal()), str(sense)))
    return line, halfplanes


def _same_halfplane(row, rhs, ref_row, ref_rhs) -> bool:
    s, t = np.linalg.norm(row), np.linalg.norm(ref_row)
    return bool(
        s > 0
        and np.allclose(row / s, ref_row / t, atol=1e-9)
        and np.isclose(rhs / s, ref_rhs / t, atol=1e-9)
    )


def check_line_stack(func: Callable) -> Verdict:
    r"""Check ``func(line, halfplanes)``: an equality above one level of half-planes.

    ``line = (a, b)`` asks :math:`a^\top x = b`; ``halfplanes`` is a list of
    ``(c, d, sense)`` with ``sense`` ``"<="`` or ``">="``, asking :math:`c^\top x \le d` or
    :math:`c^\top x \ge d`. The stack puts the line first and every half-plane on one level
    below it ((46)-(47)). The checker draws the data in 2-D, solves the student's stack and
    its own with ``method="lexqp"`` and compares the level costs.

    Parameters
    ----------
    func : callable
        ``func(line, halfplanes)`` returning a list of :class:`~lexsdp_teach.Task`.

    Returns
    -------
    Verdict
        True when every stack asks what the statement asks.
    """
    fb = Feedback("nb03, exercise 3: a line above a level of half-planes")
    rng = np.random.default_rng()
    for _ in range(3):
        line, halfplanes = _line_stack_data(rng)
        out = call_own(
            fb,
            func,
            (line[0].copy(), line[1]),
            [(c.copy(), d, sense) for c, d, sense in halfplanes],
            forbidden=[_reference_line_stack],
            returns="a list of Task objects",
        )
        if not fb.ok:
            return fb.done()
        tasks = task_list(fb, out, 2)
        if tasks is None:
            return fb.done()
        eqs = [t for t in tasks if t.kind is Kind.EQUALITY]
        ineqs = [t for t in tasks if t.kind is Kind.INEQUALITY]
        if sum(t.rows for t in eqs) != 1:
            fb.fail(
                f"the stack has {sum(t.rows for t in eqs)} equality rows; only the line "
                "is an equality",
                "the half-planes are inequalities (Task.inequality)",
            )
            return fb.done()
        rows = [(t.J[k], t.rhs[k]) for t in ineqs for k in range(t.rows)]
        if len(rows) != len(halfplanes):
            fb.fail(f"the stack has {len(rows)} inequality rows for {len(halfplanes)} half-planes")
            return fb.done()
        eq = eqs[0]
        if not (
            _same_halfplane(eq.J[0], eq.rhs[0], line[0], line[1])
            or _same_halfplane(-eq.J[0], -eq.rhs[0], line[0], line[1])
        ):
            fb.fail("the equality is not the line a . x = b")
        for c, d, sense in halfplanes:
            want = _oriented(np.asarray(c), d, sense)
            if any(_same_halfplane(r, h, *want) for r, h in rows):
                continue
            if any(_same_halfplane(-r, -h, *want) for r, h in rows):
                fb.fail(
                    f"a half-plane with sense {sense!r} points the wrong way",
                    "the package asks J x <= rhs: write c . x >= d as -c . x <= -d",
                )
            else:
                fb.fail(f"no inequality row asks one of the half-planes with sense {sense!r}")
            break
        if not fb.ok:
            return fb.done()
        wanted = [_oriented(np.asarray(c), d, sense) for c, d, sense in halfplanes]
        if not all(
            any(np.allclose(r, c, atol=1e-9) and np.isclose(h, d, atol=1e-9) for r, h in rows)
            for c, d in wanted
        ):
            fb.fail(
                "a half-plane row is scaled (normalised, say): it allows the same points, "
                "but its slack is scaled too, so the level weighs that row's violation "
                "differently from the stack asked for",
                "use c and d as given, negated for '>='",
            )
            return fb.done()
        levels = {t.priority for t in ineqs}
        if len(levels) > 1:
            fb.fail(
                "the half-planes are on different levels",
                "give them one priority, so that they share a level (and its slack cost)",
            )
        elif eq.priority == min(levels):
            fb.fail(
                "the line and the half-planes share a level, so the line can be traded "
                "against the slacks",
                "put the line on a level of its own, above",
            )
        elif eq.priority > min(levels):
            fb.fail(
                "the priorities are swapped: the half-planes are above the line",
                "the line has the highest priority (the smallest number)",
            )
        if not fb.ok:
            return fb.done()
        try:
            costs = solve(tasks, method="lexqp").costs
        except LexError as exc:
            fb.fail(f"solve(...) failed on your stack: {exc}")
            return fb.done()
        ref = solve(_reference_line_stack(line, halfplanes), method="lexqp").costs
        if not np.allclose(costs, ref, atol=1e-6, rtol=1e-5):
            fb.fail(
                "your stack's level costs differ from those of the stack asked for",
                "compare each task with the statement",
            )
            return fb.done()
    return fb.done(
        "Correct: the line first, all half-planes on one level; the slacks of the "
        "rows that cannot hold on the line share the violation."
    )


SLACK_CHOICES = {
    "a": "all three slacks are zero: the line crosses the region where the three hold",
    "b": "the rows x1 >= 2 and x2 >= 0 share the violation; x1 <= 3 holds",
    "c": "only x1 >= 2 is violated; the other two slacks are zero",
    "d": "the level is infeasible: no point of the line satisfies all three rows",
}
"""The choices of :func:`check_slack_prediction`, for the line :math:`x_1 + x_2 = 1` above
:math:`x_1 \\ge 2`, :math:`x_2 \\ge 0`, :math:`x_1 \\le 3`."""

_SLACK_WRONG = {
    "a": (
        "on the line x2 = 1 - x1, so x1 >= 2 forces x2 <= -1: the first two rows cannot hold "
        "together there",
        "draw the line and the three half-planes",
    ),
    "c": (
        "putting all the violation on one row costs more than sharing it",
        "the level minimises the sum of squared slacks: compare w = (1, 0) with two smaller "
        "slacks that add up to the same violation",
    ),
    "d": (
        "with slacks the level is always feasible: a large enough w satisfies every row",
        "see (43)-(44)",
    ),
}


def check_slack_prediction(choice: str | None) -> Verdict:
    r"""Check the prediction of what the slacks do for the notebook's example stack.

    Parameters
    ----------
    choice : str
        One key of :data:`SLACK_CHOICES`.

    Returns
    -------
    Verdict
        True for the right choice.
    """
    fb = Feedback("nb03, exercise 4: what the slacks do")
    multiple_choice(fb, choice, SLACK_CHOICES, _SLACK_WRONG)
    return fb.done(
        "Correct: on the line the two rows pull in opposite directions; the sum of "
        "squares is smallest when they share the violation equally. Check it with "
        "your function of exercise 3."
    )
