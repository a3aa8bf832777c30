r"""Checkers for the exercises of notebook 00 (start here): the arm on a rail.

Three exercises:

* :func:`check_rail_arm_jacobian` — the rail arm's (3, 3) planar Jacobian;
* :func:`check_free_dof` — the free directions left after each level of a 3-task stack;
* :func:`check_stack` — that stack built with :class:`~lexsdp_teach.Task` at :data:`RAIL_Q`.

The robot of these exercises is not one of the course's: a planar arm whose base slides on a
rail along :math:`x` (a prismatic joint, :math:`d`), followed by two revolute joints
:math:`q_1, q_2` with links :math:`l_1, l_2`. Its joint vector is :math:`(d, q_1, q_2)` and its
tip sits at

.. math::

    p = \begin{bmatrix} d + l_1 c_1 + l_2 c_{12} \\ l_1 s_1 + l_2 s_{12} \end{bmatrix},
    \qquad \varphi = q_1 + q_2 .
"""

from __future__ import annotations

import numpy as np

from ..api import solve
from ..tasks import Kind, Task
from ._feedback import Feedback, Verdict, as_array, call, compare, numbers, task_list

__all__ = [
    "RAIL_LENGTHS",
    "RAIL_Q",
    "RAIL_SPEED",
    "RAIL_V_DES",
    "check_free_dof",
    "check_rail_arm_jacobian",
    "check_stack",
    "rail_arm_tip",
]

RAIL_LENGTHS = (0.5, 0.4)
"""Link lengths :math:`l_1, l_2` (m) of the rail arm used by :func:`check_stack`."""

RAIL_Q = (0.3, 0.4, 1.1)
"""Configuration :math:`(d, q_1, q_2)` (m, rad, rad) used by :func:`check_stack`."""

RAIL_V_DES = (0.1, -0.05)
"""Desired tip velocity (m/s) used by :func:`check_stack`."""

RAIL_SPEED = 0.2
"""Desired rail speed (m/s) used by :func:`check_stack`."""


def rail_arm_tip(q, l1: float, l2: float) -> np.ndarray:
    r"""Return the tip pose :math:`(x, y, \varphi)` of the rail arm, shape ``(3,)``."""
    d, q1, q2 = np.asarray(q, dtype=float)
    return np.array([d + l1 * np.cos(q1) + l2 * np.cos(q1 + q2),
                     l1 * np.sin(q1) + l2 * np.sin(q1 + q2),
                     q1 + q2])


def _reference_jacobian(q, l1: float, l2: float) -> np.ndarray:
    _, q1, q2 = np.asarray(q, dtype=float)
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    return np.array([[1.0, -l1 * s1 - l2 * s12, -l2 * s12],
                     [0.0, l1 * c1 + l2 * c12, l2 * c12],
                     [0.0, 1.0, 1.0]])


def check_rail_arm_jacobian(func) -> Verdict:
    r"""Check a function ``func(q, l1, l2)`` returning the rail arm's planar Jacobian.

    The expected answer is the (3, 3) matrix with rows :math:`[v_x, v_y, \omega_z]` and
    columns :math:`(\dot d, \dot q_1, \dot q_2)`.

    Parameters
    ----------
    func : callable
        ``func(q, l1, l2)`` with ``q = (d, q1, q2)``.

        Whether the function is right at every test configuration.
    """
    fb = Feedback("nb00, exercise 1: the rail arm's Jacobian")
    rng = np.random.default_rng(0)
    cases = [((0.0, 0.0, 0.0), 0.5, 0.4)]
    cases += [(tuple(rng.uniform(-2, 2, 3)), *rng.uniform(0.2, 1.5, 2)) for _ in range(4)]
    for q, l1, l2 in cases:
        out = call(fb, func, np.array(q), float(l1), float(l2),
                   returns="a numpy array of shape (3, 3)")
        if not fb.ok:
            return fb.done()
        J = as_array(fb, out, name="the Jacobian")
        if J is None:
            return fb.done()
        if J.shape == (2, 3):
            fb.fail("the Jacobian has 2 rows: the rotation row omega_z is missing",
                    "add the row that maps the joint rates to the tip's angular velocity")
            return fb.done()
        ref = _reference_jacobian(q, l1, l2)
        if compare(fb, J, ref, "the Jacobian"):
            continue
        if not fb.ok:
            return fb.done()
        if np.allclose(J[:2], ref[:2], atol=1e-8):
            if np.allclose(J[2], [1.0, 1.0, 1.0]):
                fb.fail("the rotation row is [1, 1, 1]: sliding on the rail does not turn "
                        "the tip",
                        "a prismatic joint adds 0 to the angular velocity")
            else:
                fb.fail(f"the rotation row is {np.round(J[2], 4)}, expected the tip's angle "
                        "rate phi_dot = q1_dot + q2_dot",
                        "differentiate phi = q1 + q2 with respect to (d, q1, q2)")
            return fb.done()
        wrong_cols = [k for k in range(3) if not np.allclose(J[:2, k], ref[:2, k], atol=1e-8)]
        names = ["d (the rail)", "q1", "q2"]
        if 0 in wrong_cols:
            fb.fail("the column of the rail joint d is wrong",
                    "moving the base by delta d moves the tip by delta d along x: the column "
                    "is [1, 0, 0]")
        else:
            fb.fail(f"the position rows are wrong in the column(s) of "
                    f"{', '.join(names[k] for k in wrong_cols)} at q = {np.round(q, 3)}",
                    "differentiate x = d + l1 cos q1 + l2 cos(q1+q2) and "
                    "y = l1 sin q1 + l2 sin(q1+q2); compare with finite differences")
        return fb.done()
    return fb.done("Correct: the rail column is [1, 0, 0], the revolute columns are those of "
                   "the 2-link arm.")


def check_free_dof(answer) -> Verdict:
    r"""Check the free degrees of freedom left after each level of the rail-arm stack.

    The stack is the one of :func:`check_stack`: priority 1 the tip velocity (2 rows),
    priority 2 the rail speed (:math:`\dot d` = a value, 1 row), priority 3 the elbow held
    still (:math:`\dot q_2 = 0`, 1 row), for the 3-joint rail arm at a regular configuration.

    Parameters
    ----------
    answer : sequence of int
        Free DoF after level 1, 2 and 3.
    """
    fb = Feedback("nb00, exercise 2: free DoF level by level")
    arr = numbers(fb, answer, 3, "3 numbers: the free DoF after levels 1, 2 and 3")
    if arr is None:
        return fb.done()
    ref = np.array([1, 0, 0])
    if np.any(arr < 0):
        fb.fail("a count of free directions cannot be negative",
                "once no freedom is left, a lower level gets nothing: its count stays 0 "
                "(its task is simply not met)")
    elif np.any(np.diff(arr) > 0):
        fb.fail("the count grows from one level to the next",
                "each level can only use up freedom, never give it back")
    elif not np.array_equal(arr, ref):
        if arr[0] != 1:
            fb.fail(f"after level 1 you have {arr[0]:g} free DoF",
                    "3 joints minus the 2 independent rows of the position task")
        if arr[1] != 0:
            fb.fail(f"after level 2 you have {arr[1]:g} free DoF",
                    "the rail row [1, 0, 0] is independent of the two position rows")
        if arr[2] != 0:
            fb.fail(f"after level 3 you have {arr[2]:g} free DoF",
                    "nothing was left for level 3")
    return fb.done("Correct: 3 -> 1 -> 0 -> 0. Level 3 gets no freedom, so the elbow task is "
                   "only met by chance.")


def _reference_stack() -> list[Task]:
    l1, l2 = RAIL_LENGTHS
    J = _reference_jacobian(RAIL_Q, l1, l2)
    return [Task.equality("tip", J[:2], RAIL_V_DES, priority=1),
            Task.equality("rail", [[1.0, 0.0, 0.0]], [RAIL_SPEED], priority=2),
            Task.equality("elbow", [[0.0, 0.0, 1.0]], [0.0], priority=3)]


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


def check_stack(tasks) -> Verdict:
    r"""Check a task stack for the rail arm: tip velocity, then rail speed, then elbow still.

    At :data:`RAIL_Q` with :data:`RAIL_LENGTHS`: first the tip moves with :data:`RAIL_V_DES`;
    then, with the freedom left, the rail slides at :data:`RAIL_SPEED`; last, the elbow joint
    :math:`q_2` stays still. The three tasks have 4 rows for 3 joints, so the order matters.

    Parameters
    ----------
    tasks : list of Task
        The stack, built with :meth:`Task.equality`.
    """
    fb = Feedback("nb00, exercise 3: a stack for the rail arm")
    tasks = task_list(fb, tasks, 3)
    if tasks is None:
        return fb.done()
    if any(t.kind is Kind.INEQUALITY for t in tasks):
        fb.fail("one of your tasks is an inequality; all three tasks here are equalities",
                "use Task.equality(...)")
        return fb.done()
    if len(tasks) != 3:
        fb.fail(f"the stack has {len(tasks)} task(s), expected 3 (tip, rail, elbow)")
        return fb.done()
    l1, l2 = RAIL_LENGTHS
    J = _reference_jacobian(RAIL_Q, l1, l2)
    tip = [t for t in tasks if t.rows == 2]
    rail = [t for t in tasks if _is_row(t, 0)]
    elbow = [t for t in tasks if _is_row(t, 2)]
    if len(tip) != 1:
        fb.fail("no task has the two rows (vx, vy) of the tip velocity",
                "the tip task is Task.equality('tip', J[:2], v_des, priority=1)")
        return fb.done()
    tip = tip[0]
    if not np.allclose(tip.J, J[:2], atol=1e-6):
        if np.allclose(tip.J, J[:2, ::-1], atol=1e-6):
            hint = "keep the column order (d, q1, q2) and one row per tip coordinate"
        else:
            hint = "use the rows vx, vy of the rail arm's Jacobian (the rail column is [1, 0])"
        fb.fail(f"the tip task's J is not the rail arm's position Jacobian at q = {RAIL_Q}",
                hint)
    elif not np.allclose(tip.rhs, RAIL_V_DES, atol=1e-9):
        fb.fail(f"the tip task's right-hand side is {np.round(tip.rhs, 4)}, expected the "
                f"desired velocity {RAIL_V_DES}")
    if len(rail) != 1:
        fb.fail("no task acts on the rail joint alone",
                "the rail task has J = [[1, 0, 0]] and rhs = [the rail speed]")
    elif not np.isclose(_asked_rate(rail[0], 0), RAIL_SPEED, atol=1e-9):
        fb.fail(f"the rail task asks d_dot = {_asked_rate(rail[0], 0):.4g}, "
                f"expected {RAIL_SPEED}")
    if len(elbow) != 1:
        fb.fail("no task acts on the elbow joint q2 alone",
                "the elbow task has J = [[0, 0, 1]] and rhs = [0]")
    elif not np.isclose(_asked_rate(elbow[0], 2), 0.0, atol=1e-12):
        fb.fail(f"the elbow task asks q2_dot = {_asked_rate(elbow[0], 2):.4g}; keeping it still "
                "means 0")
    if not fb.ok:
        return fb.done()
    p_tip, p_rail, p_elbow = tip.priority, rail[0].priority, elbow[0].priority
    if len({p_tip, p_rail, p_elbow}) < 3:
        fb.fail("two or more tasks share a priority, so they form one level and are traded "
                "against each other",
                "give three different priorities: tip 1, rail 2, elbow 3")
    elif p_tip > min(p_rail, p_elbow):
        fb.fail("the tip task is not on top",
                "priority 1 is the highest; the tip velocity must have the smallest number")
    elif p_rail > p_elbow:
        fb.fail("the rail and elbow tasks are swapped: the elbow task is above the rail task",
                "the rail speed comes before keeping the elbow still")
    if not fb.ok:
        return fb.done()
    x = solve(tasks, method="ls").x
    x_ref = solve(_reference_stack(), method="ls").x
    if not np.allclose(x, x_ref, atol=1e-8):
        fb.fail(f"your stack gives q_dot = {np.round(x, 4)}, not the answer of the stack asked "
                "for", "compare each task's J and rhs with the statement")
    return fb.done("Correct: the tip and the rail get what they ask; the elbow gets no "
                   "freedom, so q2 moves.")
