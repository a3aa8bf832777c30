r"""Checkers for the exercises of notebook 10 (the UAM mission, thesis 4.2.2-4.3, Table 2)."""

from __future__ import annotations

from numbers import Integral

import numpy as np

from ..datafiles import data_path
from ..priorities import load_priority_table
from ..robots.kinton import Kinton
from ..state import State
from ..tasks import Kind, Task
from ._feedback import Feedback, Verdict, call, compare, priority_table

__all__ = ["check_manipulation_table", "check_camera_task", "check_dof_after_ee"]


def check_manipulation_table(answer) -> Verdict:
    r"""Check the priority table of the manipulation phase (Table 2).

    Parameters
    ----------
    answer : dict
        Task name -> priority (1 = highest), for the six tasks of Table 2.
    """
    fb = Feedback("manipulation priorities (Table 2)")
    table = load_priority_table(data_path("table2_priorities.csv"))
    ref, nav = table["manipulation"], table["navigation"]
    answer = priority_table(fb, answer, sorted(ref))
    if answer is None:
        return fb.done()
    if answer == ref:
        return fb.done("Correct: safety first, then the end effector with the arm; the CoG "
                       "task is released to the lowest level.")
    if answer == nav:
        fb.fail("this is the navigation row", "in manipulation the arm serves the end effector")
        return fb.done()
    for name in ("obstacle", "joint_position_limits", "joint_velocity_limits"):
        if answer[name] != ref[name]:
            fb.fail(f"{name} has priority {answer[name]}",
                    "the manager keeps the platform's integrity and the limits on top in both "
                    "modes")
    if answer["arm_cog"] != max(answer.values()):
        fb.fail("arm_cog is not the lowest priority",
                "in manipulation the arm must be free: the CoG task goes to the bottom")
    if answer["ee_pose"] >= answer["platform_pose"]:
        fb.fail("ee_pose is not above platform_pose",
                "near the target the precise arm motion leads; the platform hovers")
    if fb.ok:
        fb.fail("the order is right but the numbers differ from Table 2",
                "number the levels 1..6 as in the table")
    return fb.done()


def _camera_sigma(robot, q, target):
    T = robot.pose(q)
    return (T[:3, :3].T @ (target - T[:3, 3]))[:2]


def _fd_jacobian(f, q, h=1e-6):
    cols = []
    for j in range(q.size):
        dq = np.zeros_like(q)
        dq[j] = h
        cols.append((f(q + dq) - f(q - dq)) / (2 * h))
    return np.array(cols).T


def _camera_reference(robot, q, qd, target, poles):
    l1, l2 = poles
    sigma = _camera_sigma(robot, q, target)

    def jac(x):
        return _fd_jacobian(lambda y: _camera_sigma(robot, y, target), x)

    J = jac(q)
    h = 1e-5
    jdot_qd = (jac(q + h * qd) - jac(q - h * qd)) / (2 * h) @ qd
    rhs = -jdot_qd - (l1 + l2) * (J @ qd) - l1 * l2 * sigma
    return J, rhs


def check_camera_task(builder) -> Verdict:
    r"""Check ``builder(robot, q, qd, target, poles)``: the camera-pointing :class:`Task`.

    The camera looks along the :math:`z` axis of the ``ee`` frame. The task drives
    :math:`\sigma = S R_{ee}^\top (p_t - p_{ee}) \in \mathbb{R}^2` (the target's coordinates
    across the optical axis) to zero with the CLIK law (61), :math:`\sigma_d = 0`, poles
    ``(lambda_1, lambda_2)``.

    Parameters
    ----------
    builder : callable
        Returns an equality :class:`~lexsdp_teach.Task` with 2 rows and 10 columns.
    """
    fb = Feedback("camera-pointing task")
    robot = Kinton.from_data()
    rng = np.random.default_rng(10)
    for k in range(3):
        q = np.concatenate([rng.uniform(-1, 1, 2), [1.0], rng.uniform(-1.5, 1.5, 7)])
        qd = rng.uniform(-0.3, 0.3, 10)
        target = np.array([0.6, -0.2, 0.3]) + 0.1 * k
        poles = (2.0, 3.0)
        task = call(fb, builder, robot, q.copy(), qd.copy(), target.copy(), poles,
                    what="your builder", returns="Task.equality(name, J, rhs)")
        if not fb.ok:
            return fb.done()
        if isinstance(task, tuple):
            task = task[0]
        if not isinstance(task, Task):
            fb.fail(f"your builder returned {type(task).__name__}, not a Task",
                    "build it with Task.equality(name, J, rhs)")
            return fb.done()
        if task.kind != Kind.EQUALITY:
            fb.fail("the task is an inequality", "pointing is a goal, sigma = 0: an equality")
            return fb.done()
        J_ref, rhs_ref = _camera_reference(robot, q, qd, target, poles)
        J_world = _fd_jacobian(lambda y, p=target: (p - robot.position(y))[:2], q)
        if not compare(fb, task.J, J_ref, "the Jacobian", [
                (-J_ref, "the Jacobian has the wrong sign",
                 "sigma is target minus camera; moving the camera towards the target "
                 "decreases it"),
                (J_world, "your Jacobian ignores the camera's rotation (world-frame difference)",
                 "sigma uses R_ee^T: turning the camera moves the target in the image")],
                atol=1e-5):
            if not fb.ok:
                return fb.done()
            if np.allclose(task.J[:, :4], J_ref[:, :4], atol=1e-5):
                fb.fail("the platform columns are right, the arm columns are not",
                        "d/dt R^T v = R^T([v]x J_w - J_v) q_dot, v = p_t - p_ee")
            else:
                fb.fail("the Jacobian does not match the derivative of sigma",
                        "check it against finite differences of sigma(q); "
                        f"T_ee z axis here is {np.round(robot.pose(q)[:3, 2], 3)}")
            return fb.done()
        l1, l2 = poles
        sigma = _camera_sigma(robot, q, target)
        if not compare(fb, task.rhs, rhs_ref, "the rhs", [
                (rhs_ref + 2 * l1 * l2 * sigma, "the K_P term has the wrong sign",
                 "(61) with sigma_d = 0 gives K_P (0 - sigma)"),
                (-(l1 + l2) * (J_ref @ qd) - l1 * l2 * sigma,
                 "the drift term -J_dot q_dot is missing from the rhs",
                 "use a finite difference of J along q_dot, or the analytic J_dot")],
                ("the Jacobian is right but the rhs is not (61)",
                 "rhs = -J_dot q_dot - (l1 + l2) J q_dot - l1 l2 sigma"), atol=1e-4):
            return fb.done()
    return fb.done("Correct: add it to the mission's tasks and give it a priority in both "
                   "rows of the manager's table.")


def _reference_dof() -> int:
    from ..api import solve
    from ..scenarios import uam_mission

    scenario = uam_mission()
    manager = scenario.manager
    manager.mode = "manipulation"
    table = manager.tables["manipulation"]
    for name, columns in manager.columns().items():
        scenario.task(name).columns = columns
    state = State(scenario.robot, scenario.q0, scenario.qd0)
    stack = [task.build(state, 0.0, priority=table[task.name]) for task in scenario.tasks]
    solution = solve(stack, method="lexqp", bounds=scenario.bounds)
    for level in solution.levels:
        if "ee_pose" in level.task_names:
            return int(level.dof_after)
    raise RuntimeError("no ee_pose level")


def check_dof_after_ee(answer) -> Verdict:
    r"""Check the free directions left after the ``ee_pose`` level, manipulation, at the start.

    Parameters
    ----------
    answer : int
        The ``dof_after`` of the level holding ``ee_pose``, at the mission's initial state
        with the manipulation row of Table 2.
    """
    fb = Feedback("DoF left after the end-effector level")
    if isinstance(answer, bool) or not isinstance(answer, Integral):
        fb.fail(f"give a whole number, got {answer!r}")
        return fb.done()
    ref = _reference_dof()
    if answer == ref:
        return fb.done(f"Correct: {ref} directions are left for the levels below.")
    if answer == 0:
        fb.fail("the end-effector task uses only the arm: the platform columns are free")
    else:
        fb.fail(f"{answer} is not what the solver reports",
                "read level.dof_after in solution.levels")
    return fb.done()
