r"""Checkers for the exercises of notebook 00 (start here): the arm on a rail.

Three exercises, each a function the student writes and the checker calls on inputs it makes:

* :func:`check_rail_arm_jacobian` — the rail arm's (3, 3) planar Jacobian;
* :func:`check_free_dof` — the free directions left after each level of a stack of Jacobians;
* :func:`check_rail_stack` — the rail arm's 3-task stack (tip, rail, elbow) at any
  configuration.

The robot of these exercises is not one of the course's: a planar arm whose base slides on a
rail along :math:`x` (a prismatic joint, :math:`d`), followed by two revolute joints
:math:`q_1, q_2` with links :math:`l_1, l_2`. Its joint vector is :math:`(d, q_1, q_2)` and its
tip sits at

.. math::

    p = \begin{bmatrix} d + l_1 c_1 + l_2 c_{12} \\ l_1 s_1 + l_2 s_{12} \end{bmatrix},
    \qquad \varphi = q_1 + q_2 .

No message names the expected matrix, count or joint rates: the feedback names the kind of
mistake and where it shows (which column, which level, which input).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..api import solve
from ..methods.ls import solve_ls
from ..robots.base import Robot
from ..tasks import Kind, Task
from ._feedback import Feedback, Verdict, as_array, call_own, compare, derived, task_list

__all__ = ["check_free_dof", "check_rail_arm_jacobian", "check_rail_stack", "rail_arm_tip"]

_PACKAGE_SOLVERS = [solve, solve_ls]


def rail_arm_tip(q: np.ndarray, l1: float, l2: float) -> np.ndarray:
    r"""Return the tip pose :math:`(x, y, \varphi)` of the rail arm.

    Parameters
    ----------
    q : array_like, shape (3,)
        :math:`(d, q_1, q_2)` in m, rad, rad.
    l1, l2 : float
        Link lengths (m).

    Returns
    -------
    numpy.ndarray, shape (3,)
        :math:`x, y` (m) and :math:`\varphi = q_1 + q_2` (rad), for finite differences.
    """
    d, q1, q2 = np.asarray(q, dtype=float)
    return np.array(
        [
            d + l1 * np.cos(q1) + l2 * np.cos(q1 + q2),
            l1 * np.sin(q1) + l2 * np.sin(q1 + q2),
            q1 + q2,
        ]
    )


def _jacobian(q, l1: float, l2: float) -> np.ndarray:
    _, q1, q2 = np.asarray(q, dtype=float)
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    return np.array(
        [
            [1.0, -l1 * s1 - l2 * s12, -l2 * s12],
            [0.0, l1 * c1 + l2 * c12, l2 * c12],
            [0.0, 1.0, 1.0],
        ]
    )


def check_rail_arm_jacobian(func: Callable) -> Verdict:
    r"""Check a function ``func(q, l1, l2)`` returning the rail arm's planar Jacobian.

    The answer is the (3, 3) matrix with rows :math:`[v_x, v_y, \omega_z]` and columns
    :math:`(\dot d, \dot q_1, \dot q_2)`, checked at five configurations and link lengths the
    checker draws; the package's own robot Jacobian is refused.

    Parameters
    ----------
    func : callable
        ``func(q, l1, l2)`` with ``q = (d, q1, q2)``, returning an array of shape (3, 3).

    Returns
    -------
    Verdict
        True when the function is right at every test configuration.
    """
    fb = Feedback("nb00, exercise 1: the rail arm's Jacobian")
    rng = np.random.default_rng()
    cases = [((0.0, 0.0, 0.0), 0.5, 0.4)]
    cases += [(tuple(rng.uniform(-2, 2, 3)), *rng.uniform(0.2, 1.5, 2)) for _ in range(4)]
    for q, l1, l2 in cases:
        out = call_own(
            fb,
            func,
            np.array(q),
            float(l1),
            float(l2),
            forbidden=[Robot.jacobian, _jacobian],
            returns="a numpy array of shape (3, 3)",
        )
        if not fb.ok:
            return fb.done()
        J = as_array(fb, out, name="the Jacobian")
        if J is None:
            return fb.done()
        if J.shape == (2, 3):
            fb.fail(
                "the Jacobian has 2 rows: the rotation row omega_z is missing",
                "add the row that maps the joint rates to the tip's angular velocity",
            )
            return fb.done()
        ref = _jacobian(q, l1, l2)
        if compare(fb, J, ref, "the Jacobian"):
            if not derived(fb, J, ref, "the Jacobian"):
                return fb.done()
            continue
        if not fb.ok:
            return fb.done()
        where = f"at q = {np.round(q, 3).tolist()}, l1 = {l1:.3f}, l2 = {l2:.3f}"
        if np.allclose(J[:2], ref[:2], atol=1e-8):
            if np.isclose(J[2, 0], 1.0) and np.allclose(J[2, 1:], ref[2, 1:]):
                fb.fail(
                    "the rotation row gives the rail joint an angular rate: sliding on the "
                    "rail does not turn the tip",
                    "a prismatic joint adds nothing to the tip's angle",
                )
            else:
                fb.fail(
                    f"{where} the rotation row is wrong",
                    "differentiate phi = q1 + q2 with respect to (d, q1, q2)",
                )
            return fb.done()
        wrong_cols = [k for k in range(3) if not np.allclose(J[:2, k], ref[:2, k], atol=1e-8)]
        names = ["d (the rail)", "q1", "q2"]
        if wrong_cols == [0]:
            fb.fail(
                "the column of the rail joint d is wrong",
                "differentiate x and y with respect to d: what does moving the base by a "
                "small delta along the rail do to the tip?",
            )
        else:
            fb.fail(
                f"{where} the position rows are wrong in the column(s) of "
                f"{', '.join(names[k] for k in wrong_cols)}",
                "differentiate x = d + l1 cos q1 + l2 cos(q1+q2) and "
                "y = l1 sin q1 + l2 sin(q1+q2); compare with finite differences of "
                "ex.rail_arm_tip",
            )
        return fb.done()
    return fb.done(
        "Correct: the rail translates the tip without turning it; the revolute "
        "columns are those of the 2-link arm."
    )


def _stack(n: int, rows: list[int], dependent: list[bool], rng) -> list[np.ndarray]:
    """Random Jacobians; a ``dependent`` level repeats a combination of the rows above."""
    jacobians: list[np.ndarray] = []
    for r, dep in zip(rows, dependent, strict=True):
        if dep and jacobians:
            above = np.vstack(jacobians)
            J = rng.normal(size=(r, above.shape[0])) @ above
        else:
            J = rng.normal(size=(r, n))
        jacobians.append(J)
    return jacobians


def _free_dof(jacobians: list[np.ndarray]) -> list[int]:
    n = jacobians[0].shape[1]
    return [
        n - int(np.linalg.matrix_rank(np.vstack(jacobians[: k + 1]), tol=1e-9))
        for k in range(len(jacobians))
    ]


def _matches(answer: np.ndarray, counts: np.ndarray) -> bool:
    """True when ``answer`` is ``counts``, or ``counts`` with negative entries clipped to 0."""
    return np.array_equal(answer, counts) or np.array_equal(answer, np.maximum(counts, 0))


def check_free_dof(func: Callable) -> Verdict:
    r"""Check ``func(jacobians)``: the free DoF left after each level of a stack.

    After level :math:`k` the free directions are :math:`n - \operatorname{rank}
    [J_1; \dots; J_k]`: a row that repeats a direction of the levels above takes no freedom.
    The checker draws stacks on 3 to 7 joints, with levels independent of, partly dependent on
    and wholly dependent on the levels above; the package's solver is refused.

    Parameters
    ----------
    func : callable
        ``func(jacobians)`` with a list of arrays of shape ``(r_i, n)``, highest priority
        first; returns one integer per level.

    Returns
    -------
    Verdict
        True when every count is right.
    """
    fb = Feedback("nb00, exercise 2: free DoF level by level")
    rng = np.random.default_rng()
    deficient = _stack(7, [2, 3, 1], [False] * 3, rng)
    deficient[1][2] = deficient[1][0] + deficient[1][1]  # 3 rows of rank 2
    cases = [
        ("three independent levels", _stack(6, [2, 1, 2], [False] * 3, rng)),
        ("a level whose own rows are dependent", deficient),
        (
            "a level that only repeats directions of the levels above",
            _stack(5, [2, 2, 1, 1], [False, False, True, False], rng),
        ),
        ("more rows than joints", _stack(3, [2, 1, 2], [False] * 3, rng)),
    ]
    for label, jacobians in cases:
        ref = _free_dof(jacobians)
        out = call_own(
            fb,
            func,
            [J.copy() for J in jacobians],
            forbidden=[*_PACKAGE_SOLVERS, _free_dof],
            returns="a list with one integer per level",
        )
        if not fb.ok:
            return fb.done()
        arr = as_array(fb, out, name="your counts")
        if arr is None:
            return fb.done()
        arr = arr.reshape(-1)
        if arr.size != len(jacobians):
            fb.fail(
                f"for {len(jacobians)} levels you return {arr.size} numbers",
                "return one count per level, after that level",
            )
            return fb.done()
        if np.array_equal(arr, ref):
            continue
        n = jacobians[0].shape[1]
        by_rows = n - np.cumsum([J.shape[0] for J in jacobians])
        by_ranks = n - np.cumsum([np.linalg.matrix_rank(J) for J in jacobians])

        if _matches(arr, by_ranks):
            fb.fail(
                f"on a stack with {label}, a repeated direction still uses up freedom "
                "in your counts: either you subtract the ranks of the "
                "levels one by one, or you project each level (J_k P) and measure its rank "
                "with a tolerance relative to that projected matrix, whose entries are all "
                "round-off there",
                "take the rank of the stacked Jacobians [J_1; ...; J_k], or measure the "
                "projected rank with an absolute tolerance such as 1e-9",
            )
        elif _matches(arr, by_rows):
            fb.fail(
                f"on a stack with {label}, you subtract the number of rows",
                "a row that repeats a direction already fixed takes no freedom: count "
                "independent rows, the rank of all the Jacobians so far, stacked",
            )
        elif np.any(arr < 0):
            fb.fail(
                f"on a stack with {label}, a count is negative",
                "once no freedom is left, a lower level gets none: its count stays 0",
            )
        elif np.any(np.diff(arr) > 0):
            fb.fail(
                f"on a stack with {label}, a count grows from one level to the next",
                "a level can only use up freedom, never give it back",
            )
        else:
            fb.fail(
                f"on a stack with {label}, your counts are wrong at level(s) "
                f"{[int(k) + 1 for k in np.flatnonzero(arr != ref)]}",
                "free DoF after level k = number of joints - rank of [J_1; ...; J_k]",
            )
        return fb.done()
    return fb.done(
        "Correct: the freedom left is the number of joints minus the rank of "
        "everything above, so a repeated direction costs nothing and a level "
        "that finds no freedom gets none."
    )


def _reference_stack(q, lengths, v_des, rail_speed) -> list[Task]:
    J = _jacobian(q, *lengths)
    return [
        Task.equality("tip", J[:2], v_des, priority=1),
        Task.equality("rail", [[1.0, 0.0, 0.0]], [rail_speed], priority=2),
        Task.equality("elbow", [[0.0, 0.0, 1.0]], [0.0], priority=3),
    ]


def _is_row(task: Task, k: int) -> bool:
    """True when ``task`` is one row acting on joint ``k`` alone (any nonzero scale)."""
    if task.rows != 1:
        return False
    J = task.J[0]
    others = np.delete(J, k)
    return bool(J[k] != 0 and np.allclose(others, 0.0, atol=1e-12 * abs(J[k])))


def _asked_rate(task: Task, k: int) -> float:
    """The joint rate a one-row task on joint ``k`` asks for."""
    return float(task.rhs[0] / task.J[0, k])


def _stack_problems(fb: Feedback, tasks: list[Task], q, lengths, v_des, rail_speed) -> None:
    """Record what is wrong with one stack built for these inputs (nothing when it is right)."""
    if any(t.kind is Kind.INEQUALITY for t in tasks):
        fb.fail(
            "one of your tasks is an inequality; all three tasks here are equalities",
            "use Task.equality(...)",
        )
        return
    if len(tasks) != 3:
        fb.fail(f"the stack has {len(tasks)} task(s), expected 3 (tip, rail, elbow)")
        return
    J = _jacobian(q, *lengths)
    where = f"at q = {np.round(q, 3).tolist()}, lengths = {np.round(lengths, 3).tolist()}"
    tip = [t for t in tasks if t.rows == 2]
    rail = [t for t in tasks if _is_row(t, 0)]
    elbow = [t for t in tasks if _is_row(t, 2)]
    if len(tip) != 1:
        fb.fail(
            "no task has the two rows (vx, vy) of the tip velocity",
            "the tip task is Task.equality('tip', J_position, v_des, priority=...)",
        )
        return
    tip = tip[0]
    if not np.allclose(tip.J, J[:2], atol=1e-6):
        if np.allclose(tip.J, J[:2, ::-1], atol=1e-6):
            hint = "keep the column order (d, q1, q2) and one row per tip coordinate"
        elif np.allclose(tip.J, J[[0, 2]], atol=1e-6) or np.allclose(tip.J, J[1:], atol=1e-6):
            hint = "the tip velocity task uses the rows vx and vy, not the rotation row"
        else:
            hint = "use the rows vx, vy of your rail-arm Jacobian, evaluated at q and lengths"
        fb.fail(f"{where} the tip task's J is not the rail arm's position Jacobian", hint)
    elif not np.allclose(tip.rhs, v_des, atol=1e-9):
        fb.fail(
            "the tip task's right-hand side is not the desired tip velocity v_des",
            "pass v_des itself as the right-hand side",
        )
    if len(rail) != 1:
        fb.fail(
            "no task acts on the rail joint alone", "the rail task has one row that selects d_dot"
        )
    elif not np.isclose(_asked_rate(rail[0], 0), rail_speed, atol=1e-9):
        fb.fail(
            "the rail task does not ask d_dot = rail_speed",
            "its right-hand side, divided by the row's entry, must be rail_speed",
        )
    if len(elbow) != 1:
        fb.fail(
            "no task acts on the elbow joint q2 alone",
            "the elbow task has one row that selects q2_dot",
        )
    elif not np.isclose(_asked_rate(elbow[0], 2), 0.0, atol=1e-12):
        fb.fail("the elbow task asks the elbow to move; keeping it still asks q2_dot = 0")
    if not fb.ok:
        return
    p_tip, p_rail, p_elbow = tip.priority, rail[0].priority, elbow[0].priority
    if len({p_tip, p_rail, p_elbow}) < 3:
        fb.fail(
            "two or more tasks share a priority, so they form one level and are traded "
            "against each other",
            "give the three tasks three different priorities",
        )
    elif p_tip > min(p_rail, p_elbow):
        fb.fail(
            "the tip task is not on top",
            "priority 1 is the highest; the tip velocity must have the smallest number",
        )
    elif p_rail > p_elbow:
        fb.fail(
            "the rail and elbow tasks are swapped: the elbow task is above the rail task",
            "the rail speed comes before keeping the elbow still",
        )
    if not fb.ok:
        return
    x = solve(tasks, method="ls").x
    x_ref = solve(_reference_stack(q, lengths, v_des, rail_speed), method="ls").x
    if not np.allclose(x, x_ref, atol=1e-8):
        fb.fail(
            f"{where} your stack asks for something else than the statement",
            "compare each task's J and rhs with the statement",
        )


def check_rail_stack(func: Callable) -> Verdict:
    r"""Check ``func(q, lengths, v_des, rail_speed)``: the rail arm's task stack.

    At configuration ``q`` with links ``lengths``: first the tip moves with ``v_des``
    (2 rows); then, with the freedom left, the rail slides at ``rail_speed`` (1 row); last,
    the elbow joint :math:`q_2` stays still (1 row). The checker calls the function at
    configurations, lengths and speeds it draws, and compares what each stack asks.

    Parameters
    ----------
    func : callable
        ``func(q, lengths, v_des, rail_speed)`` returning a list of three
        :class:`~lexsdp_teach.Task` built with :meth:`Task.equality`.

    Returns
    -------
    Verdict
        True when the stack is right for every input.
    """
    fb = Feedback("nb00, exercise 3: a stack for the rail arm")
    rng = np.random.default_rng()
    for _ in range(4):
        q = rng.uniform(-1.5, 1.5, 3)
        q[2] = rng.choice([-1, 1]) * rng.uniform(0.4, 2.5)  # away from the singularity
        lengths = rng.uniform(0.3, 1.0, 2)
        v_des, rail_speed = rng.uniform(-0.3, 0.3, 2), float(rng.uniform(-0.3, 0.3))
        out = call_own(
            fb,
            func,
            q.copy(),
            lengths.copy(),
            v_des.copy(),
            rail_speed,
            forbidden=[_reference_stack, _jacobian],
            returns="a list of three Task objects",
        )
        if not fb.ok:
            return fb.done()
        tasks = task_list(fb, out, 3)
        if tasks is None:
            return fb.done()
        _stack_problems(fb, tasks, q, lengths, v_des, rail_speed)
        if not fb.ok:
            return fb.done()
    return fb.done(
        "Correct: the tip and the rail get what they ask; the elbow finds no "
        "freedom left, so q2 moves whatever level 3 asks."
    )
