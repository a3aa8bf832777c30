r"""Checkers for the exercises of notebook 10 (the UAM mission, thesis 4.2.2-4.3, Table 2)."""

from __future__ import annotations

from numbers import Integral

import numpy as np

from ..robots.kinton import Kinton
from ..sim import DATA, load_priority_table
from ..tasks import Kind, Task
from ._feedback import Feedback

__all__ = ["check_manipulation_table", "check_camera_task", "check_dof_after_ee"]


def check_manipulation_table(answer) -> bool:
    r"""Check the priority table of the manipulation phase (Table 2).

    Parameters
    ----------
    answer : dict
        Task name -> priority (1 = highest), for the six tasks of Table 2.

    Returns
    -------
    bool
    """
    fb = Feedback("manipulation priorities (Table 2)")
    table = load_priority_table(DATA / "table2_priorities.csv")
    ref, nav = table["manipulation"], table["navigation"]
    if not isinstance(answer, dict):
        fb.fail(f"give a dict task name -> priority, got {type(answer).__name__}",
                f"the task names are {sorted(ref)}")
        return fb.done()
    missing, extra = sorted(set(ref) - set(answer)), sorted(set(answer) - set(ref))
    if missing or extra:
        fb.fail(f"missing tasks {missing}, unknown tasks {extra}",
                f"use exactly the names {sorted(ref)}")
        return fb.done()
    if any(isinstance(v, bool) or not isinstance(v, Integral) for v in answer.values()):
        fb.fail("every priority must be an integer (1 = highest)")
        return fb.done()
    if dict(answer) == ref:
        return fb.done("Correct: safety first, then the end effector with the arm; the CoG "
                       "task is released to the lowest level.")
    if dict(answer) == nav:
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


def check_camera_task(builder) -> bool:
    r"""Check ``builder(robot, q, qd, target, poles)``: the camera-pointing :class:`Task`.

    The camera looks along the :math:`z` axis of the ``ee`` frame. The task drives
    :math:`\sigma = S R_{ee}^\top (p_t - p_{ee}) \in \mathbb{R}^2` (the target's coordinates
    across the optical axis) to zero with the CLIK law (61), :math:`\sigma_d = 0`, poles
    ``(lambda_1, lambda_2)``.

    Parameters
    ----------
    builder : callable
        Returns an equality :class:`~lexsdp_teach.Task` with 2 rows and 10 columns.

    Returns
    -------
    bool
    """
    fb = Feedback("camera-pointing task")
    if not callable(builder):
        fb.fail(f"builder is not a function (got {type(builder).__name__})",
                "pass the function itself, without calling it")
        return fb.done()
    robot = Kinton.from_data()
    rng = np.random.default_rng(10)
    for k in range(3):
        q = np.concatenate([rng.uniform(-1, 1, 2), [1.0], rng.uniform(-1.5, 1.5, 7)])
        qd = rng.uniform(-0.3, 0.3, 10)
        target = np.array([0.6, -0.2, 0.3]) + 0.1 * k
        poles = (2.0, 3.0)
        try:
            task = builder(robot, q.copy(), qd.copy(), target.copy(), poles)
        except Exception as exc:  # noqa: BLE001 - any error of the student's code is feedback
            fb.fail(f"your builder raised {type(exc).__name__}: {exc}",
                    "call it yourself on robot, q_home, np.zeros(10), target, (2, 3)")
            return fb.done()
        if task is None:
            fb.fail("your builder returned None", "return Task.equality(name, J, rhs)")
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
        if task.J.shape != (2, robot.n):
            fb.fail(f"the Jacobian has shape {task.J.shape}, expected (2, {robot.n})",
                    "two rows: the target's x and y in the camera frame")
            return fb.done()
        J_ref, rhs_ref = _camera_reference(robot, q, qd, target, poles)
        if not np.allclose(task.J, J_ref, atol=1e-5):
            T = robot.pose(q)
            J_world = _fd_jacobian(lambda y, p=target: (p - robot.position(y))[:2], q)
            if np.allclose(task.J, -J_ref, atol=1e-5):
                fb.fail("the Jacobian has the wrong sign",
                        "sigma is target minus camera; moving the camera towards the target "
                        "decreases it")
            elif np.allclose(task.J, J_world, atol=1e-5):
                fb.fail("your Jacobian ignores the camera's rotation (world-frame difference)",
                        "sigma uses R_ee^T: turning the camera moves the target in the image")
            elif np.allclose(task.J[:, :4], J_ref[:, :4], atol=1e-5):
                fb.fail("the platform columns are right, the arm columns are not",
                        "d/dt R^T v = R^T([v]x J_w - J_v) q_dot, v = p_t - p_ee")
            else:
                fb.fail("the Jacobian does not match the derivative of sigma",
                        "check it against finite differences of sigma(q); "
                        f"T_ee z axis here is {np.round(T[:3, 2], 3)}")
            return fb.done()
        if not np.allclose(task.rhs, rhs_ref, atol=1e-4):
            l1, l2 = poles
            sigma = _camera_sigma(robot, q, target)
            no_drift = -(l1 + l2) * (J_ref @ qd) - l1 * l2 * sigma
            if np.allclose(task.rhs, rhs_ref + 2 * l1 * l2 * sigma, atol=1e-4):
                fb.fail("the K_P term has the wrong sign",
                        "(61) with sigma_d = 0 gives K_P (0 - sigma)")
            elif np.allclose(task.rhs, no_drift, atol=1e-4):
                fb.fail("the drift term -J_dot q_dot is missing from the rhs",
                        "use a finite difference of J along q_dot, or the analytic J_dot")
            else:
                fb.fail("the Jacobian is right but the rhs is not (61)",
                        "rhs = -J_dot q_dot - (l1 + l2) J q_dot - l1 l2 sigma")
            return fb.done()
    return fb.done("Correct: add it to the mission's tasks and give it a priority in both "
                   "rows of the manager's table.")


def _reference_dof() -> int:
    from ..api import solve
    from ..sim import uam_mission

    scenario = uam_mission()
    if getattr(scenario.manager, "mode", None) is not None:
        scenario.manager.mode = "manipulation"
    table = {**load_priority_table(DATA / "table2_priorities.csv")["manipulation"],
             "acceleration": 7}
    stack = []
    for name, fn in scenario.tasks.items():
        out = fn(0.0, scenario.q0, scenario.qd0)
        task = out[0] if isinstance(out, tuple) else out
        stack.append(Task(name, task.J, task.rhs, task.kind, table[name], task.weight))
    solution = solve(stack, method="lexqp", bounds=scenario.bounds)
    for level in solution.levels:
        if "ee_pose" in level.task_names:
            return int(level.dof_after)
    raise RuntimeError("no ee_pose level")


def check_dof_after_ee(answer) -> bool:
    r"""Check the free directions left after the ``ee_pose`` level, manipulation, at the start.

    Parameters
    ----------
    answer : int
        The ``dof_after`` of the level holding ``ee_pose``, at the mission's initial state
        with the manipulation row of Table 2.

    Returns
    -------
    bool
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
