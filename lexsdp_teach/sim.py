r"""The closed loop: one State, the robot tasks' Tasks, one solve, one integration per step.

One step at :math:`t_k = t_0 + k\,\delta t`, state :math:`(q_k, \dot q_k)`:

1. the priority manager answers with the table in force (:mod:`lexsdp_teach.priorities`;
   Table 2 for the UAM) and, if it has modes, the joints each task may use;
2. one :class:`~lexsdp_teach.state.State` runs the forward kinematics, and every robot task
   builds its :class:`~lexsdp_teach.tasks.Task` from it (:mod:`lexsdp_teach.robot_tasks`;
   disabled tasks are built too, for the record and their finite-difference memory);
3. one :class:`~lexsdp_teach.Stack`, kept for the whole run (it groups the tasks into levels
   again only when the priority table changes), returns :math:`\ddot q_k` for the enabled tasks
   within the hard ``bounds`` (the acceleration box), as :func:`lexsdp_teach.solve` would;
4. (63) integrates: :math:`\dot q_{k+1} = \dot q_k + \ddot q_k\delta t`,
   :math:`q_{k+1} = q_k + \dot q_k\delta t + \ddot q_k\delta t^2/2`
   (:func:`lexsdp_teach.clik.integrate`).

What is recorded is :mod:`lexsdp_teach.recording`'s; the course's two scenarios are in
:mod:`lexsdp_teach.scenarios`.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping, Sequence
from numbers import Real
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .api import Stack
from .clik import _integrate
from .errors import LexError, StackError, TaskError
from .priorities import FixedPriorities, PriorityManager, check_table
from .recording import Event, History, Obstacle, Recorder, SimResult
from .robot_tasks.base import _OWN_ERRORS, JDOT_MODES, RobotTask, _raise_naming, build_all
from .state import State

__all__ = ["simulate"]

#: Gronwall starts g(0) above this (relative to the row's scale) are reported.
INITIAL_CONDITION_TOL = 1e-9


def _positive_time(value: Real, what: str) -> float:
    if (
        isinstance(value, bool)
        or not isinstance(value, Real)
        or not np.isfinite(value)
        or value <= 0
    ):
        raise TaskError(
            f"{what} = {value!r} must be a positive number of seconds",
            hint="e.g. dt=0.1, duration=36.0",
        )
    return float(value)


def _check_tasks(tasks: Sequence[RobotTask]) -> tuple[RobotTask, ...]:
    if isinstance(tasks, Mapping) or not isinstance(tasks, Sequence) or not tasks:
        raise StackError(
            "tasks must be a non-empty list of robot tasks",
            hint="e.g. [PoseTracking(poles=(2, 2), position=[1, 0, 1]), ...]",
        )
    names = []
    for task in tasks:
        if not isinstance(task, RobotTask):
            raise StackError(
                f"{task!r} is not a RobotTask",
                hint="build the stack from lexsdp_teach.robot_tasks classes",
            )
        if task.name in names:
            raise StackError(
                f"two robot tasks are named {task.name!r}",
                task=task.name,
                hint="give every task its own name= (the priority tables use it)",
            )
        names.append(task.name)
    return tuple(tasks)


def _initial_conditions(
    tasks: Sequence[RobotTask], state: State, t: float, history: History, recorder: Recorder
) -> None:
    r"""Record each inequality's Gronwall start g(0) and an event for every task where g(0) > 0.

    :math:`g(0) = \dot\sigma(0) + \lambda_1\sigma(0)` for the second-order rule, :math:`\sigma(0)`
    for the first-order one (velocity limits); see :meth:`RobotTask.initial_condition`.
    """
    for task in tasks:
        if task.kind != "inequality" or task.poles is None:
            continue
        try:
            g = task.initial_condition(state)
            sigma = task.value(state)
        except _OWN_ERRORS as exc:
            _raise_naming(exc, task.name, state.robot)
        recorder.initial_conditions[task.name] = g
        scale = INITIAL_CONDITION_TOL * max(1.0, float(np.max(np.abs(sigma))))
        rows = np.flatnonzero(g > scale)
        if rows.size:
            history.events.append(
                Event(
                    t,
                    0,
                    "initial_condition",
                    f"{task.name}: the Gronwall rule's start condition fails on rows "
                    f"{rows.tolist()} (g(0) up to {g.max():.3g} > 0); it does not keep sigma <= 0 "
                    "there at first",
                    {"task": task.name, "rows": rows, "g": g[rows]},
                )
            )


class _Progress:
    """A progress bar: an ipywidget in a notebook, a text line on a terminal, else nothing."""

    def __init__(self, total: int, enabled: bool | None) -> None:
        self.total, self.mode, self.last = total, None, -1
        if enabled is False or (enabled is None and total < 100):
            return
        shell = None
        try:
            from IPython import get_ipython

            shell = get_ipython()
        except ImportError:
            pass
        if shell is not None and type(shell).__name__ == "ZMQInteractiveShell":
            try:
                import ipywidgets
                from IPython.display import display

                self.bar = ipywidgets.IntProgress(min=0, max=total, description="simulating")
                display(self.bar)
                self.mode = "widget"
                return
            except ImportError:
                pass
        if enabled is True or sys.stderr.isatty():
            self.mode = "text"

    def update(self, k: int) -> None:
        if self.mode is None:
            return
        percent = int(100 * k / max(self.total, 1))
        if percent == self.last:
            return
        self.last = percent
        if self.mode == "widget":
            self.bar.value = k
        else:
            done = percent // 4
            sys.stderr.write(f"\r[{'#' * done}{'.' * (25 - done)}] {percent:3d}%")
            sys.stderr.flush()

    def close(self) -> None:
        if self.mode == "widget":
            self.bar.close()
        elif self.mode == "text":
            sys.stderr.write("\n")
            sys.stderr.flush()


def simulate(
    robot: Any,
    q0: ArrayLike,
    qd0: ArrayLike,
    tasks: Sequence[RobotTask],
    manager: PriorityManager | Mapping[str, int | None],
    *,
    dt: float,
    duration: float,
    method: str = "lexqp",
    backend: str | None = None,
    bounds: Any = None,
    jdot: str | None = None,
    stop: Callable | None = None,
    obstacles: Sequence[Obstacle] = (),
    t0: float = 0.0,
    progress: bool | None = None,
    **solve_options: Any,
) -> SimResult:
    r"""Run the closed loop (module docstring) for ``duration`` seconds.

    Parameters
    ----------
    robot : Robot
    q0, qd0 : array_like, shape (n,)
        Initial state.
    tasks : sequence of RobotTask
        The stack; task names must be unique (the priority tables use them).
    manager : PriorityManager or dict
        The priority manager, or a fixed table ``{name: priority or None}``.
    dt, duration : float
        Step :math:`\delta t` and length of the run (s); :math:`N = \lceil T/\delta t\rceil`.
    method, backend, bounds, **solve_options
        Passed to the run's :class:`~lexsdp_teach.Stack` (as to :func:`lexsdp_teach.solve`);
        ``bounds`` is the hard box on :math:`\ddot q`.
    jdot : {"analytic", "fd"}, optional
        Set every task's :math:`\dot J` mode for this run (default: each task's own).
    stop : callable, optional
        ``stop(t, state, history)`` on each new state; a true value (a string is used as the
        message) ends the run with an ``Event("stop")``.
    obstacles : sequence of Obstacle
        Obstacles whose distance to every link is recorded (``SimResult.link_distances``).
    t0 : float
    progress : bool or None
        ``None``: a progress bar in a notebook or on a terminal for runs of 100 steps or more.

    Returns
    -------
    SimResult

    Raises
    ------
    TaskError, StackError
        Bad times or state, a stack that is not a list of uniquely named robot tasks, a
        priority table naming an unknown task or missing one.
    LexError
        Anything the solver raises, with the step and time in its notes and the run so far in
        ``.partial_result``.
    """
    dt = _positive_time(dt, "dt")
    duration = _positive_time(duration, "duration")
    tasks = _check_tasks(tasks)
    names = tuple(task.name for task in tasks)
    if isinstance(manager, Mapping):
        manager = FixedPriorities(check_table(manager, names, "the priority table"))
    if not isinstance(manager, PriorityManager):
        raise StackError(
            f"manager must be a PriorityManager or a dict, got {manager!r}",
            hint="e.g. {'task': 1, ...} or NavigationManipulationManager(...)",
        )
    if jdot is not None and jdot not in JDOT_MODES:
        raise TaskError(f"jdot must be one of {JDOT_MODES} or None, got {jdot!r}")
    own_jdot = [task.jdot for task in tasks]
    for task in tasks:
        task.reset()
        task.jdot = jdot or task.jdot
    manager.reset()
    state = State(robot, q0, qd0)
    steps = int(np.ceil(duration / dt - 1e-9))
    times = [t0 + k * dt for k in range(steps)]  # the loop's times, which prepare() samples
    for task in tasks:
        task.prepare(times)
    history = History()
    recorder = Recorder(robot, names, obstacles, t0, state)
    _initial_conditions(tasks, state, t0, history, recorder)
    table_prev: Mapping | None = None
    used_backend = backend
    bar = _Progress(steps, progress)
    wall0 = time.perf_counter()
    solver = Stack(method=method, backend=backend, bounds=bounds, **solve_options)
    try:
        for k, t in enumerate(times):
            start = time.perf_counter()
            history.step = k
            table = manager(t, state, history)
            if table is not table_prev and table != table_prev:
                table = check_table(table, names, "the manager's priority table")
                for name, columns in manager.columns().items():
                    tasks[names.index(name)].columns = columns
                if table_prev is not None:
                    changed = {
                        n: (table_prev[n], table[n]) for n in names if table_prev[n] != table[n]
                    }
                    message = f"mode {manager.mode}" if manager.mode else "priorities changed"
                    history.events.append(
                        Event(
                            t, k, "priorities", message, {"changed": changed, "mode": manager.mode}
                        )
                    )
            table_prev = history.priorities = table
            priorities = [table[name] or 1 for name in names]
            built = dict(zip(names, build_all(tasks, state, t, priorities, dt=dt), strict=True))
            stack = [built[name] for name in names if table[name] is not None]
            t_built = time.perf_counter()
            # the one call to the solver: the kept stack regroups only when the table changes
            solution = solver.solve(stack)
            t_solved = time.perf_counter()
            used_backend = solution.backend
            qdd = np.asarray(solution.x, dtype=float)
            # the next State from arrays this loop made: checked only for NaN and inf
            state = State._next(robot, *_integrate(state.q, state.qd, qdd, dt))
            t_moved = time.perf_counter()
            infos = {task.name: task.info() for task in tasks}  # the record of the builds
            history.info = infos
            slacks = {}  # the levels evaluate them lazily: part of recording
            for level in solution.levels:
                slacks.update(level.slacks)
            recorder.step(
                t + dt,
                state,
                qdd,
                table,
                built,
                infos,
                slacks,
                solution.solve_time,
                {
                    "tasks": t_built - start,
                    "solve": t_solved - t_built,
                    "kinematics": t_moved - t_solved,
                },
            )
            recorder.timings["record"].append(time.perf_counter() - t_moved)
            bar.update(k + 1)
            history.t.append(t)
            if stop is not None:
                reason = stop(t + dt, state, history)
                if reason:
                    message = reason if isinstance(reason, str) else "stop condition met"
                    history.events.append(Event(t + dt, k + 1, "stop", message))
                    break
    except LexError as exc:
        exc.partial_result = recorder.result(
            events=history.events,
            method=method,
            backend=used_backend,
            dt=dt,
            wall_time=time.perf_counter() - wall0,
        )
        exc.add_note(
            f"raised by simulate at step {len(recorder.qdd)}, "
            f"t = {t0 + len(recorder.qdd) * dt:.3f} s"
        )
        raise
    finally:
        bar.close()
        for task, mode in zip(tasks, own_jdot, strict=True):
            task.jdot = mode
    return recorder.result(
        events=history.events,
        method=method,
        backend=used_backend,
        dt=dt,
        wall_time=time.perf_counter() - wall0,
    )
