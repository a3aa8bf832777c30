r"""The task stacks the benchmarks time: the real UAM step and synthetic stacks of its shape.

Both have the shape of the thesis's aerial-manipulator step (Table 2): ``n`` joint
accelerations and 7 priority levels,

=====  =====================  ===========  ==========================================
level  task                   kind         rows
=====  =====================  ===========  ==========================================
1      obstacle               inequality   1
2      joint position limits  inequality   2 per limited joint (lower and upper)
3      joint velocity limits  inequality   2 per limited joint
4      arm CoG                equality     2
5      platform pose          equality     4
6      end-effector pose      equality     6
7      acceleration           equality     n (the identity: minimum-norm accelerations)
=====  =====================  ===========  ==========================================

plus a hard box :math:`|\ddot q| \le \bar a`. In the real stack (:func:`uam_stacks`) the
matrices come from the Kinton model at a state of the mission of
:func:`lexsdp_teach.scenarios.uam_mission`; in the synthetic ones (:func:`synthetic_stack`) they are
random, with the same row counts, for any ``n``.
"""

from __future__ import annotations

import numpy as np

from lexsdp_teach import Task

__all__ = ["synthetic_stack", "uam_stack_at", "uam_stacks"]


def synthetic_stack(n: int = 10, seed: int = 0, a_max: float = 5.0):
    r"""Return ``(tasks, bounds)``: a random stack of the UAM shape with ``n`` unknowns.

    The first 4 unknowns play the platform, the other ``n - 4`` the arm: the limit tasks
    (rows :math:`\mp e_j`) and the CoG task act on the arm. Right-hand sides are drawn so that
    a few limit rows are violated and the pose levels conflict, as in a hard control step.
    """
    if n < 5:
        raise ValueError("the UAM shape needs n >= 5 (4 platform joints and an arm)")
    rng = np.random.default_rng(seed)
    arm = np.arange(4, n)
    eye = np.eye(n)
    limit_rows = np.vstack([-eye[arm], eye[arm]])
    cog = rng.normal(size=(2, n))
    cog[:, :4] = 0.0
    tasks = [
        Task.inequality("obstacle", rng.normal(size=(1, n)), [rng.normal() - 1.0], priority=1),
        Task.inequality(
            "joint_position_limits", limit_rows, rng.uniform(-0.5, 3.0, 2 * arm.size), priority=2
        ),
        Task.inequality(
            "joint_velocity_limits", limit_rows, rng.uniform(-0.5, 3.0, 2 * arm.size), priority=3
        ),
        Task.equality("arm_cog", cog, rng.normal(size=2), priority=4),
        Task.equality("platform_pose", rng.normal(size=(4, n)), 3 * rng.normal(size=4), priority=5),
        Task.equality("ee_pose", rng.normal(size=(6, n)), 3 * rng.normal(size=6), priority=6),
        Task.equality("acceleration", eye, np.zeros(n), priority=7),
    ]
    return tasks, (-a_max * np.ones(n), a_max * np.ones(n))


def uam_stack_at(scenario, t: float, q, qd, table: dict, mode: str) -> list[Task]:
    """Return the stack the mission solves at state ``(t, q, qd)`` with a priority ``table``.

    Built as :func:`lexsdp_teach.sim.simulate` builds it: the manager's ``mode`` is set first
    (the end-effector task's columns depend on it), then every robot task of the scenario is
    built on one :class:`~lexsdp_teach.state.State` with its priority from the table
    (``None``/NaN: left out).
    """
    from lexsdp_teach.state import State

    scenario.manager.mode = mode
    for name, columns in scenario.manager.columns().items():
        scenario.task(name).columns = columns
    state = State(scenario.robot, q, qd)
    stack = []
    for task in scenario.tasks:
        priority = table[task.name]
        if priority is not None and np.isfinite(priority):
            stack.append(task.build(state, t, priority=int(priority), dt=scenario.dt))
    return stack


def uam_stacks(times=(1.0, 10.0), backend: str = "daqp") -> dict:
    """Run the UAM mission and return its stacks at the given times.

    Returns ``{name: (tasks, bounds, info)}`` with names ``"uam@<t>s"``; ``info`` holds the
    time, the mode (navigation or manipulation) and the state. The mission runs with
    ``backend`` (any gives the same states to about 1e-7) only as long as needed.
    """
    from lexsdp_teach.scenarios import uam_mission

    scenario = uam_mission(damping=0.0)
    duration = max(times) + 2 * scenario.dt
    run = scenario.run(method="lexqp", backend=backend, progress=False, duration=duration)
    out = {}
    for t_want in times:
        k = int(np.argmin(np.abs(run.t[:-1] - t_want)))
        table = {task.name: run.priorities[task.name][k] for task in scenario.tasks}
        mode = "manipulation" if table["ee_pose"] < table["platform_pose"] else "navigation"
        tasks = uam_stack_at(scenario, run.t[k], run.q[k], run.qd[k], table, mode)
        out[f"uam@{run.t[k]:g}s"] = (
            tasks,
            scenario.bounds,
            {"t": float(run.t[k]), "mode": mode, "q": run.q[k].tolist(), "qd": run.qd[k].tolist()},
        )
    return out
