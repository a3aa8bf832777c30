r"""Closed-loop simulation of a prioritized task stack, and the course's two scenarios.

One step at :math:`t_k = k\,\delta t`, state :math:`(q_k, \dot q_k)`:

1. the priority table in force is the fixed ``priorities`` or the ``manager``'s answer (Table 2);
2. every robot-task function builds its :class:`~lexsdp_teach.tasks.Task` from the state
   (:mod:`lexsdp_teach.robot_tasks`; disabled tasks are still evaluated, for the record);
3. :func:`lexsdp_teach.solve` returns :math:`\ddot q_k` for the enabled tasks, within the hard
   ``bounds`` (acceleration bounds);
4. (63) integrates: :math:`\dot q_{k+1} = \dot q_k + \ddot q_k\delta t`,
   :math:`q_{k+1} = q_k + \dot q_k\delta t + \ddot q_k\delta t^2/2`
   (:func:`lexsdp_teach.clik.integrate`).

The stack is given as named *task functions* ``fn(t, q, qd) -> Task`` (or ``(Task, info)``,
``info`` a dict of values to record, as the robot-task functions return with
``return_info=True``) and a *priority table* ``{name: priority or None}`` (None disables).
The names are the tasks' names in the record; the table decides their priorities, whatever
priority the function put on its :class:`Task`.

With ``jdot="fd"``, functions that accept ``J_prev`` get the previous step's task Jacobian
(``info["J"]``) and ``dt``, and use the finite difference (65) instead of the analytic
:math:`\dot J`; at the first step, which has no previous Jacobian, the analytic one is used.
"""

from __future__ import annotations

import csv
import inspect
import json
import sys
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from numbers import Integral, Real
from pathlib import Path
from typing import Any

import numpy as np

from . import robot_tasks as rt
from .clik import integrate
from .datafiles import DATA_DIR, data_path
from .errors import LexError, StackError, TaskError
from .tasks import Task

__all__ = [
    "Event",
    "History",
    "SimResult",
    "Scenario",
    "simulate",
    "load_priority_table",
    "NavigationManipulationManager",
    "planar4_scenario",
    "run_planar4",
    "uam_mission",
    "run_uam_mission",
]

DATA = DATA_DIR

TaskFunction = Callable[..., Any]
"""``fn(t, q, qd) -> Task | (Task, dict)``; optionally also ``J_prev=``, ``dt=``."""


# ---------------------------------------------------------------------------- records
@dataclass(frozen=True)
class Event:
    """Something that happened during a run (a priority change, a stop)."""

    t: float
    step: int
    kind: str
    message: str
    data: dict = field(default_factory=dict)


@dataclass
class History:
    """What a manager or a stop condition may look at during a run.

    Attributes
    ----------
    step : int
        Index :math:`k` of the current step.
    t : list of float
        Times of the steps done so far.
    info : dict
        Task name -> the info dict of the latest evaluation (values, errors); when the
        manager is called this is still the previous step's.
    priorities : dict
        The priority table of the previous step.
    events : list of Event
    """

    step: int = 0
    t: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    priorities: dict = field(default_factory=dict)
    events: list = field(default_factory=list)


@dataclass
class SimResult:
    r"""Everything recorded by :func:`simulate`.

    States are recorded at the :math:`N+1` instants :math:`t_0 \dots t_N`; quantities of a
    step (accelerations, task values, priorities, timings) at the :math:`N` instants where a
    stack was solved, :math:`t_0 \dots t_{N-1}` (``t_steps``).

    Attributes
    ----------
    t : ndarray, shape (N+1,)
    q, qd : ndarray, shape (N+1, n)
    qdd : ndarray, shape (N, n)
        The solution :math:`\ddot q_k` applied over step :math:`k`.
    task_names : tuple of str
    priorities : dict of str -> ndarray, shape (N,)
        Priority of each task at each step, NaN where disabled.
    values : dict of str -> dict of str -> ndarray
        Per task, every entry of its info dict over the steps (e.g. ``values["obstacle"]
        ["clearance"]``, shape (N,); ``values["position"]["error"]``, shape (N, 2)).
    residuals : dict of str -> ndarray, shape (N, r)
        :math:`J\ddot q - b` of every task (NaN where disabled).
    slacks : dict of str -> ndarray, shape (N, r)
        Slacks :math:`w` of the inequality tasks from the solver (NaN where disabled).
    solve_times, step_times : ndarray, shape (N,)
        Solver time and whole-step wall time (s).
    events : list of Event
    method, backend : str
    dt : float
    wall_time : float
        Total wall time of the run (s).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    task_names: tuple
    priorities: dict
    values: dict
    residuals: dict
    slacks: dict
    solve_times: np.ndarray
    step_times: np.ndarray
    events: list
    method: str
    backend: str | None
    dt: float
    wall_time: float = 0.0

    @property
    def steps(self) -> int:
        """Number of solved steps :math:`N`."""
        return self.qdd.shape[0]

    @property
    def t_steps(self) -> np.ndarray:
        """Times of the solved steps, shape (N,)."""
        return self.t[:-1]

    def value(self, name: str, key: str = "value") -> np.ndarray:
        """A recorded task quantity over the steps, e.g. ``value("obstacle", "clearance")``."""
        if name not in self.values:
            raise KeyError(f"no task named {name!r}; tasks are {list(self.task_names)}")
        if key not in self.values[name]:
            raise KeyError(f"task {name!r} recorded no {key!r}; it has "
                           f"{sorted(self.values[name])}")
        return self.values[name][key]

    def events_of(self, kind: str) -> list:
        """The events of one kind (``"priorities"``, ``"stop"``)."""
        return [e for e in self.events if e.kind == kind]

    def summary(self) -> str:
        """A few lines: steps, times, events."""
        lines = [
            f"{self.method} ({self.backend or 'default'}): {self.steps} steps of {self.dt} s, "
            f"t_end = {self.t[-1]:.2f} s, wall {self.wall_time:.2f} s "
            f"(solver {self.solve_times.sum():.2f} s, {1e3 * self.step_times.mean():.1f} ms/step)"
        ]
        for name in self.task_names:
            values = self.values[name]
            parts = []
            if "error" in values and isinstance(values["error"], np.ndarray) and self.steps:
                error = values["error"].reshape(self.steps, -1)
                parts.append(f"final |error| {np.linalg.norm(error[-1]):.3g}")
            if "clearance" in values and self.steps:
                parts.append(f"min clearance {np.min(values['clearance']):.3g} m")
            if parts:
                lines.append(f"  {name}: " + ", ".join(parts))
        lines += [f"  t = {e.t:.2f} s: {e.kind}: {e.message}" for e in self.events]
        return "\n".join(lines)


# ---------------------------------------------------------------------------- helpers
def _check_table(table, names, where: str) -> dict:
    if not isinstance(table, Mapping):
        raise StackError(f"{where} must be a dict task name -> priority (or None), "
                         f"got {type(table).__name__}")
    unknown = sorted(set(table) - set(names))
    if unknown:
        raise StackError(
            f"{where} names unknown task(s) {unknown}; the tasks are {list(names)}",
            hint="fix the spelling, or add a task function with that name",
        )
    missing = [n for n in names if n not in table]
    if missing:
        raise StackError(
            f"{where} has no entry for task(s) {missing}",
            hint="give every task a priority (1 = highest), or None to disable it",
        )
    out = {}
    for name in names:
        p = table[name]
        if p is not None and (isinstance(p, bool) or not isinstance(p, Integral) or p < 1):
            raise StackError(f"{where}: priority of {name!r} must be a positive integer or "
                             f"None, got {p!r}", task=name)
        out[name] = None if p is None else int(p)
    if all(p is None for p in out.values()):
        raise StackError(f"{where} disables every task", hint="enable at least one task")
    return out


def _positive_time(value, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not np.isfinite(value) \
            or value <= 0:
        raise TaskError(f"{what} = {value!r} must be a positive number of seconds",
                        hint="e.g. dt=0.1, duration=36.0")
    return float(value)


def _accepts_j_prev(fn) -> bool:
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):
        return False
    return any(p.name == "J_prev" or p.kind is p.VAR_KEYWORD for p in params)


class _Progress:
    """A progress bar: an ipywidget in a notebook, a text line on a terminal, else nothing."""

    def __init__(self, total: int, enabled) -> None:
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


def _stack(records: list, steps: int):
    """Stack per-step records into one array (NaN where missing); a list if shapes differ."""
    present = [r for r in records if r is not None]
    if not present:
        return np.full(steps, np.nan)
    shapes = {np.shape(r) for r in present}
    if len(shapes) != 1:
        return records
    shape = shapes.pop()
    try:
        out = np.full((steps,) + shape, np.nan)
        for k, r in enumerate(records):
            if r is not None:
                out[k] = r
    except (TypeError, ValueError):
        return records
    return out


# ---------------------------------------------------------------------------- simulate
def simulate(
    robot,
    q0,
    qd0,
    tasks: Mapping[str, TaskFunction],
    *,
    dt: float,
    duration: float,
    priorities: Mapping[str, int | None] | None = None,
    manager: Callable | None = None,
    method: str = "lexqp",
    backend: str | None = None,
    bounds=None,
    jdot: str = "analytic",
    stop: Callable | None = None,
    t0: float = 0.0,
    progress: bool | None = None,
    **solve_options,
) -> SimResult:
    r"""Run the closed loop (module docstring) for ``duration`` seconds.

    Parameters
    ----------
    robot
        The robot; only ``robot.n`` and ``robot.check_q`` are used here.
    q0, qd0 : array_like, shape (n,)
        Initial state.
    tasks : dict of str -> callable
        Task functions ``fn(t, q, qd)`` returning a :class:`Task` or ``(Task, info)``.
    dt, duration : float
        Step :math:`\delta t` and length of the run (s); :math:`N = \lceil T/\delta t\rceil`
        steps.
    priorities : dict of str -> int or None
        Fixed priority table (1 = highest, None = disabled), one entry per task.
    manager : callable, optional
        ``manager(t, q, qd, history) -> table`` called every step instead of a fixed table
        (e.g. :class:`NavigationManipulationManager`); ``history`` is a :class:`History`.
        Every change of the table is recorded as an ``Event("priorities")``.
    method, backend, bounds, **solve_options
        Passed to :func:`lexsdp_teach.solve`; ``bounds`` is the hard box on
        :math:`\ddot q` (e.g. :func:`lexsdp_teach.robot_tasks.acceleration_bounds`).
    jdot : {"analytic", "fd"}
        :math:`\dot J` analytic, or by the finite difference (65) of successive task Jacobians.
    stop : callable, optional
        ``stop(t, q, qd, history)`` evaluated on each new state; a true value (a string is
        used as the message) ends the run with an ``Event("stop")``.
    t0 : float
        Start time.
    progress : bool or None
        ``None``: a progress bar in a notebook or on a terminal for runs of 100 steps or more;
        ``False``: never; ``True``: always (text when not in a notebook).

    Returns
    -------
    SimResult

    Raises
    ------
    TaskError
        Bad ``dt``/``duration``, wrong-length ``q0``/``qd0``, a task function returning no
        Task.
    StackError
        A priority table naming an unknown task or missing one.
    LexError
        Anything the solver raises, with the step and time added to its notes and the run so far
        in ``.partial_result``.
    """
    from .api import solve

    dt = _positive_time(dt, "dt")
    duration = _positive_time(duration, "duration")
    q = robot.check_q(q0).copy()
    qd = robot.check_qd(qd0).copy()
    if not isinstance(tasks, Mapping) or not tasks:
        raise StackError("tasks must be a non-empty dict task name -> task function",
                         hint="e.g. {'position': lambda t, q, qd: Task.equality(...)}")
    names = tuple(tasks)
    for name, fn in tasks.items():
        if not callable(fn):
            raise StackError(f"the task function of {name!r} is not callable", task=name)
    if (priorities is None) == (manager is None):
        raise StackError("give exactly one of priorities= (a fixed table) and manager=",
                         hint="priorities={'task': 1, ...}, or manager=a callable")
    if jdot not in ("analytic", "fd"):
        raise TaskError(f"jdot must be 'analytic' or 'fd', got {jdot!r}")
    fixed = None if priorities is None else _check_table(priorities, names, "the priority table")
    fd_ok = {name: jdot == "fd" and _accepts_j_prev(fn) for name, fn in tasks.items()}

    steps = int(np.ceil(duration / dt - 1e-9))
    history = History()
    t_rec, q_rec, qd_rec, qdd_rec = [t0], [q.copy()], [qd.copy()], []
    prio_rec = {n: [] for n in names}
    info_rec = {n: [] for n in names}
    res_rec = {n: [] for n in names}
    slack_rec = {n: [] for n in names}
    solve_times, step_times = [], []
    previous_J: dict[str, np.ndarray] = {}
    table_prev = None
    bar = _Progress(steps, progress)
    wall0 = time.perf_counter()
    used_backend = backend

    def result() -> SimResult:
        n_done = len(qdd_rec)
        values = {}
        for name in names:
            keys = []
            infos = info_rec[name][:n_done]
            for info in infos:
                keys += [k for k in info if k != "J" and k not in keys]
            values[name] = {k: _stack([info.get(k) for info in infos], n_done) for k in keys}
        return SimResult(
            t=np.array(t_rec), q=np.array(q_rec), qd=np.array(qd_rec),
            qdd=np.array(qdd_rec).reshape(n_done, robot.n), task_names=names,
            priorities={n: np.array([np.nan if p is None else p for p in prio_rec[n]])
                        for n in names},
            values=values,
            residuals={n: _stack(res_rec[n], n_done) for n in names},
            slacks={n: _stack(slack_rec[n], n_done) for n in names
                    if any(s is not None for s in slack_rec[n])},
            solve_times=np.array(solve_times), step_times=np.array(step_times),
            events=list(history.events), method=method, backend=used_backend, dt=dt,
            wall_time=time.perf_counter() - wall0,
        )

    try:
        for k in range(steps):
            step_start = time.perf_counter()
            t = t0 + k * dt
            history.step = k
            if manager is not None:
                table = manager(t, q, qd, history)
                if table != table_prev:
                    table = _check_table(table, names, "the manager's priority table")
            else:
                table = fixed
            if table_prev is not None and table != table_prev:
                changed = {n: (table_prev[n], table[n]) for n in names
                           if table_prev[n] != table[n]}
                mode = getattr(manager, "mode", None)
                message = f"mode {mode}" if mode is not None else "priorities changed"
                history.events.append(Event(t, k, "priorities", message,
                                            {"changed": changed, "mode": mode}))
            table_prev = table
            history.priorities = table

            stack = []
            built = {}
            for name, fn in tasks.items():
                if fd_ok[name] and name in previous_J:
                    out = fn(t, q, qd, J_prev=previous_J[name], dt=dt)
                else:
                    out = fn(t, q, qd)
                task, info = out if isinstance(out, tuple) else (out, {})
                if not isinstance(task, Task):
                    raise TaskError(f"the task function returned {type(task).__name__}, not a "
                                    "Task", task=name,
                                    hint="return Task.equality(...)/Task.inequality(...), "
                                         "or (task, info)")
                previous_J[name] = np.asarray(info.get("J", task.J))
                info_rec[name].append(info)
                history.info[name] = info
                built[name] = task
                if table[name] is not None:
                    stack.append(Task(name, task.J, task.rhs, task.kind, table[name],
                                      task.weight))

            solution = solve(stack, method=method, backend=backend, bounds=bounds,
                             **solve_options)
            used_backend = solution.backend
            qdd = np.asarray(solution.x, dtype=float)
            slacks = {}
            for level in solution.levels:
                slacks.update(level.slacks)
            for name in names:
                task = built[name]
                enabled = table[name] is not None
                prio_rec[name].append(table[name])
                res_rec[name].append(task.J @ qdd - task.rhs if enabled else None)
                slack_rec[name].append(slacks.get(name) if enabled else None)
            q, qd = integrate(q, qd, qdd, dt)
            qdd_rec.append(qdd)
            t_rec.append(t + dt)
            q_rec.append(q.copy())
            qd_rec.append(qd.copy())
            history.t.append(t)
            solve_times.append(solution.solve_time)
            step_times.append(time.perf_counter() - step_start)
            bar.update(k + 1)
            if stop is not None:
                reason = stop(t + dt, q, qd, history)
                if reason:
                    message = reason if isinstance(reason, str) else "stop condition met"
                    history.events.append(Event(t + dt, k + 1, "stop", message))
                    break
    except LexError as exc:
        exc.partial_result = result()
        if hasattr(exc, "add_note"):
            exc.add_note(f"raised by simulate at step {len(qdd_rec)}, "
                         f"t = {t0 + len(qdd_rec) * dt:.3f} s")
        raise
    finally:
        bar.close()
    return result()


# ---------------------------------------------------------------------------- priorities
def load_priority_table(path) -> dict:
    """Read a priority table CSV: a header ``label, task1, task2, ...`` and one row per mode.

    Cells are positive integers (1 = highest); an empty cell or ``-`` disables the task.

    Returns
    -------
    dict of str -> dict of str -> int or None
        Mode (row label) -> task name -> priority.
    """
    path = Path(path)
    with open(path, newline="", encoding="utf-8") as handle:
        rows = [r for r in csv.reader(handle) if r and not r[0].startswith("#")]
    if len(rows) < 2:
        raise StackError(f"{path.name}: a priority table needs a header and at least one row")
    header = [h.strip() for h in rows[0]]
    table = {}
    for row in rows[1:]:
        if len(row) != len(header):
            raise StackError(f"{path.name}: row {row[0]!r} has {len(row)} cells, the header "
                             f"{len(header)}")
        entries = {}
        for task, cell in zip(header[1:], row[1:], strict=True):
            cell = cell.strip()
            if cell in ("", "-"):
                entries[task] = None
                continue
            try:
                entries[task] = int(cell)
            except ValueError as exc:
                raise StackError(f"{path.name}: priority {cell!r} of {task!r} in row "
                                 f"{row[0]!r} is not an integer") from exc
        table[row[0].strip()] = entries
    return table


class NavigationManipulationManager:
    r"""The priority manager of thesis 4.2.2 (Table 2): navigation, then manipulation.

    The mode depends on the end-effector distance to its target, :math:`d = \|p_{ee} -
    p_{ee}^d\|` (position only: the thesis says "distance between the actual and desired
    end-effector poses" without a metric; the switch is about the arm's workspace, which is a
    distance). It starts in ``"navigation"`` and switches to ``"manipulation"`` when
    :math:`d < d_s` (``switch_distance``). With ``latch=True`` (default) it never switches back:
    the thesis's missions switch once, and a latch cannot chatter when the platform's motion
    pushes :math:`d` back and forth around :math:`d_s`. With ``latch=False`` it switches back
    when :math:`d > d_s + h` (``hysteresis`` :math:`h \ge 0`).

    Parameters
    ----------
    table : dict
        Mode -> task name -> priority, e.g. :func:`load_priority_table` of
        ``data/table2_priorities.csv``.
    distance : callable
        ``distance(q) -> float``, the end-effector distance to the target.
    switch_distance : float
        :math:`d_s > 0` (m).
    extra : dict, optional
        Priorities of tasks outside the table, in every mode (e.g. the acceleration
        minimisation last).
    latch : bool
    hysteresis : float

    Attributes
    ----------
    mode : str
        The current mode.
    switches : list of (float, str, str)
        ``(t, from_mode, to_mode)`` of every switch.
    """

    def __init__(self, table, distance, switch_distance: float, *, extra=None,
                 latch: bool = True, hysteresis: float = 0.0) -> None:
        for mode in ("navigation", "manipulation"):
            if mode not in table:
                raise StackError(f"the manager's table has no {mode!r} row; rows are "
                                 f"{sorted(table)}")
        if set(table["navigation"]) != set(table["manipulation"]):
            raise StackError("the navigation and manipulation rows name different tasks")
        if not isinstance(switch_distance, Real) or switch_distance <= 0:
            raise StackError(f"switch_distance must be positive, got {switch_distance!r}")
        if not isinstance(hysteresis, Real) or hysteresis < 0:
            raise StackError(f"hysteresis must be >= 0, got {hysteresis!r}")
        extra = dict(extra or {})
        self.tables = {mode: {**dict(table[mode]), **extra}
                       for mode in ("navigation", "manipulation")}
        self.distance = distance
        self.switch_distance = float(switch_distance)
        self.latch = bool(latch)
        self.hysteresis = float(hysteresis)
        self.mode = "navigation"
        self.switches: list = []

    def reset(self) -> None:
        """Back to navigation, with no switches recorded (call before reusing it)."""
        self.mode = "navigation"
        self.switches = []

    def __call__(self, t, q, qd, history=None) -> dict:
        """Return the priority table for the state (and switch mode if needed)."""
        d = float(self.distance(q))
        new = self.mode
        if self.mode == "navigation" and d < self.switch_distance:
            new = "manipulation"
        elif (self.mode == "manipulation" and not self.latch
              and d > self.switch_distance + self.hysteresis):
            new = "navigation"
        if new != self.mode:
            self.switches.append((float(t), self.mode, new))
            self.mode = new
        return self.tables[self.mode]


# ---------------------------------------------------------------------------- scenarios
@dataclass
class Scenario:
    """Everything :func:`simulate` needs, plus the scenario's data for plots and checks.

    Attributes
    ----------
    name : str
    robot, q0, qd0, tasks, priorities, manager, dt, duration, bounds, stop
        As in :func:`simulate`.
    info : dict
        Scenario data (path, obstacle, targets, thresholds, ...).
    """

    name: str
    robot: Any
    q0: np.ndarray
    qd0: np.ndarray
    tasks: dict
    dt: float
    duration: float
    priorities: dict | None = None
    manager: Any = None
    bounds: Any = None
    stop: Callable | None = None
    info: dict = field(default_factory=dict)

    def run(self, *, method: str = "lexqp", backend: str | None = None,
            progress: bool | None = None, **options) -> SimResult:
        """Simulate the scenario with :func:`simulate`.

        ``options`` (``duration``, ``bounds``, ``jdot``, solver options) override or extend
        the stored ones; ``method`` and ``backend`` go to :func:`lexsdp_teach.solve`.
        """
        if self.manager is not None and hasattr(self.manager, "reset"):
            self.manager.reset()
        kwargs = dict(dt=self.dt, duration=self.duration, priorities=self.priorities,
                      manager=self.manager, bounds=self.bounds, stop=self.stop)
        kwargs.update(options)
        return simulate(self.robot, self.q0, self.qd0, self.tasks, method=method,
                        backend=backend, progress=progress, **kwargs)


def _json(name: str) -> dict:
    with open(data_path(name), encoding="utf-8") as handle:
        return json.load(handle)


def planar4_scenario(simulation: int = 1, *, orientation: str = "cos",
                     a_max: float | None | str = "data",
                     priorities: Mapping | None = None) -> Scenario:
    r"""The 4-link planar arm of Appendix B (Figures 24-25).

    Data from ``data/planar4.json`` (robot, path, obstacle, gains) and the priorities of
    ``data/table3_priorities.csv`` (Table 3), plus a last level minimising
    :math:`\|\ddot q\|` (105)-(106). Tasks:

    * ``"obstacle"``: :func:`~lexsdp_teach.robot_tasks.obstacle_avoidance` on the origin of
      frame ``link3`` (joint 4), circle of radius 0.3 m + 0.1 m margin at (1.3, 0.1),
      poles (10, 10);
    * ``"joint_limits"``: joints 2 and 3 in [0.1, 180] deg, poles (2.5, 2.5);
    * ``"position"``: end-effector position along the straight path (1.2, 0.8) -> (1.2, -0.5)
      (trapezoidal profile, 0.05 m/s, 0.005 m/s^2), :math:`K_D = \mathrm{diag}(8, 11)`,
      :math:`K_P = \mathrm{diag}(3, 30.25)`;
    * ``"orientation"``: absolute angle 90 deg, :math:`K_D = K_P = 5`, as ``"cos"`` (the
      thesis's code) or ``"angle"`` (well posed), see
      :func:`~lexsdp_teach.robot_tasks.planar_orientation_tracking`;
    * ``"acceleration"``: :math:`\ddot q = 0`, last.

    The initial joints solve the inverse kinematics of the start pose; that pose is out of
    reach, so the solution keeps the position and gets the angle as close as it can (74 deg),
    with joints 2 and 3 stretched at their lower limit.

    Hard acceleration bounds :math:`|\ddot q_i| \le a_{max}` are an assumption: Appendix B
    states none. Without them the run diverges: the stretched arm is singular, and where the
    obstacle makes the position task infeasible (from about t = 6 s, again near t = 16 s)
    the least-squares compromise of the position level asks for tens, then thousands of
    rad/s^2 and the arm spins. 1 rad/s^2 is 50 times what tracking the path needs
    (0.02 rad/s^2), so it only limits those compromises.

    Parameters
    ----------
    simulation : {1, 2}
        Row of Table 3: 1 = position above orientation, 2 = the reverse.
    orientation : {"cos", "angle"}
    a_max : float, None or "data"
        Acceleration bound (rad/s^2) on every joint; None for none; ``"data"`` (default) for
        the assumed value in ``data/planar4.json`` (the thesis gives none; without one the
        stretched arm's position level demands ever larger accelerations near the obstacle
        and the run diverges).
    priorities : dict, optional
        Replace the Table 3 row (must name the five tasks).
    """
    from .clik import poles_from_gains
    from .paths import TrapezoidalPath
    from .robots import PlanarArm, inverse_kinematics_planar

    if simulation not in (1, 2):
        raise StackError(f"simulation must be 1 or 2 (a row of Table 3), got {simulation!r}")
    data = _json("planar4.json")
    if isinstance(a_max, str):
        if a_max != "data":
            raise StackError(f"a_max must be a number, None or 'data', got {a_max!r}")
        a_max = data["acceleration_bound"]["a_max"]
    arm = PlanarArm.from_scenario()
    path_data = data["path"]
    path = TrapezoidalPath(path_data["points"], path_data["v_max"], path_data["a_max"])
    start = data["start"]
    q0 = inverse_kinematics_planar(arm, start["position"], np.deg2rad(start["angle_deg"]),
                                   q_guess=[0.3, 0.5, 0.5, 0.5])
    gains = data["gains"]
    pos_poles = poles_from_gains(gains["position"]["K_D"], gains["position"]["K_P"])
    ori_poles = poles_from_gains(gains["orientation"]["K_D"], gains["orientation"]["K_P"])
    jl_poles = (gains["joint_limits"]["lambda_1"], gains["joint_limits"]["lambda_2"])
    obs_poles = (gains["obstacle"]["lambda_1"], gains["obstacle"]["lambda_2"])
    obstacle = data["obstacle"]
    d_min = obstacle["radius"] + obstacle["safety_margin"]
    angle = float(np.deg2rad(data["orientation_reference"]["angle_deg"]))
    limited = [j for j in range(arm.n) if np.isfinite(arm.joint_limits[j]).any()]

    def obstacle_task(t, q, qd, **kw):
        return rt.obstacle_avoidance(arm, q, qd, center=obstacle["centre"], d_min=d_min,
                                     poles=obs_poles, frame=obstacle["frame"], name="obstacle",
                                     return_info=True, **kw)

    def joint_limits_task(t, q, qd):
        return rt.joint_position_limits(arm, q, qd, poles=jl_poles, joints=limited,
                                        name="joint_limits", return_info=True)

    def position_task(t, q, qd, **kw):
        p, v, a = path.sample(t)
        return rt.planar_position_tracking(arm, q, qd, position=p, velocity=v, acceleration=a,
                                           poles=pos_poles, name="position", return_info=True,
                                           **kw)

    def orientation_task(t, q, qd, **kw):
        return rt.planar_orientation_tracking(arm, q, qd, angle=angle, poles=ori_poles,
                                              form=orientation, name="orientation",
                                              return_info=True, **kw)

    def acceleration_task(t, q, qd):
        return rt.acceleration_minimization(arm, q, qd, name="acceleration",
                                            weight=data["regularisation"]["weight"])

    tasks = {"obstacle": obstacle_task, "joint_limits": joint_limits_task,
             "position": position_task, "orientation": orientation_task,
             "acceleration": acceleration_task}
    if priorities is None:
        row = load_priority_table(DATA / "table3_priorities.csv")[f"simulation_{simulation}"]
        priorities = {**row, "acceleration": max(p for p in row.values() if p) + 1}
    priorities = _check_table(priorities, tuple(tasks), "the planar4 priority table")
    return Scenario(
        name=f"planar4 simulation {simulation}", robot=arm, q0=q0, qd0=np.zeros(arm.n),
        tasks=tasks, priorities=priorities, dt=path_data["dt"], duration=path.duration,
        bounds=None if a_max is None else rt.acceleration_bounds(a_max, arm.n),
        info={"path": path, "obstacle_center": np.array(obstacle["centre"], dtype=float),
              "obstacle_radius": obstacle["radius"], "d_min": d_min,
              "obstacle_frame": obstacle["frame"], "angle": angle, "simulation": simulation},
    )


def run_planar4(simulation: int = 1, *, orientation: str = "cos",
                a_max: float | None | str = "data", method: str = "lexqp",
                backend: str | None = None, progress: bool | None = None,
                **options) -> SimResult:
    """Build :func:`planar4_scenario` and run it; ``options`` go to :meth:`Scenario.run`."""
    scenario = planar4_scenario(simulation, orientation=orientation, a_max=a_max)
    return scenario.run(method=method, backend=backend, progress=progress, **options)


def uam_mission(*, orientation: str | None = None, cog_form: str = "vector",
                path=None) -> Scenario:
    r"""The Kinton mission of thesis 4.2.2-4.3: navigation past an obstacle, then manipulation.

    Data: the robot from ``data/kinton.json`` (geometry, joint limits, velocity limits,
    acceleration bounds), the mission from ``data/uam_mission.json`` (start, end-effector
    target, obstacle, gains as poles, switch distance, step, thresholds), the priorities from
    ``data/table2_priorities.csv`` (Table 2) plus the acceleration minimisation last (7).
    Tasks (names as in the table):

    * ``"obstacle"``: the platform centre keeps :math:`d_{min} = r_{uam} + r_{obs}` from a
      vertical pole (87)-(89);
    * ``"joint_position_limits"`` (90)-(93) on every limited joint (x, y, z and the arm; the
      yaw is unlimited), ``"joint_velocity_limits"`` (94) on all ten;
    * ``"arm_cog"``: the 2-row CoG alignment (103) with the arm joints;
    * ``"platform_pose"``: (101)-(102) on :math:`(x, y, z, \psi)` towards the end-effector
      target minus the nominal arm's reach (:func:`~lexsdp_teach.robot_tasks.
      platform_target_from_ee`);
    * ``"ee_pose"``: (100) with the arm joints only in manipulation (thesis 4.1.3) and the
      platform joints only in navigation: "we deactivate on purpose the use of the serial arm
      during navigation phases ... the platform has not enough DoFs" to reduce the orientation
      error (4.3, Figure 18). The platform pose task above it already takes the platform's four
      DoF, so in navigation the arm only serves the CoG task and otherwise keeps still
      (acceleration minimisation), as "locked by the CoG task" (4.2.2). The mode is read from
      the scenario's manager (``data/uam_mission.json``, ``ee_pose_joints``);
    * ``"acceleration"``: (105)-(106).

    The hard acceleration bounds are ``robot.acceleration_limits``. A
    :class:`NavigationManipulationManager` switches at the mission's ``switch_distance``, and
    the run stops when the end effector is within the thresholds (0.05 m, 0.1 rad).

    Parameters
    ----------
    orientation : {"rpy", "so3"}, optional
        End-effector orientation error (default: the data file's, ``"rpy"`` as the thesis).
    cog_form : {"vector", "squared"}
        CoG task form (``"squared"`` is the thesis's (103)-(104)).
    path : path-like, optional
        Another mission file.
    """
    from .robots import Kinton
    from .rotations import rpy_to_matrix, so3_log

    data = _json("uam_mission.json") if path is None else json.loads(
        Path(path).read_text(encoding="utf-8"))
    robot = Kinton.from_data()
    orientation = orientation or data["orientation_error"]
    start = data["start"]
    q_arm = np.asarray(start["arm"], dtype=float)
    q0 = robot.check_q(np.concatenate([start["platform"], q_arm]))
    qd0 = np.full(robot.n, float(start["velocity"]))
    target = data["target"]
    ee_target = np.asarray(target["ee_position"], dtype=float)
    R_target = rpy_to_matrix(np.deg2rad(target["ee_rpy_deg"]))
    platform_target = rt.platform_target_from_ee(robot, ee_target, q_arm,
                                                 yaw=target["platform_yaw"])
    obstacle = data["obstacle"]
    center = np.asarray(obstacle["center"], dtype=float)
    d_min = data["uam_footprint_radius"] + obstacle["inflation_radius"]
    poles = data["poles"]
    arm = np.arange(4, robot.n)
    joint_sets = {"platform": np.arange(4), "arm": arm}
    ee_columns = {mode: joint_sets[which] for mode, which in data["ee_pose_joints"].items()}
    thresholds = data["thresholds"]

    def obstacle_task(t, q, qd, **kw):
        return rt.obstacle_avoidance(robot, q, qd, center=center, d_min=d_min,
                                     poles=poles["obstacle"], frame="platform",
                                     name="obstacle", return_info=True, **kw)

    def joint_position_task(t, q, qd):
        return rt.joint_position_limits(robot, q, qd, poles=poles["joint_position_limits"],
                                        name="joint_position_limits", return_info=True)

    def joint_velocity_task(t, q, qd):
        return rt.joint_velocity_limits(robot, q, qd, pole=poles["joint_velocity_limits"],
                                        name="joint_velocity_limits", return_info=True)

    def cog_task(t, q, qd, **kw):
        return rt.cog_alignment(robot, q, qd, poles=poles["arm_cog"], form=cog_form,
                                columns=arm, name="arm_cog", return_info=True, **kw)

    def platform_task(t, q, qd, **kw):
        return rt.platform_pose_tracking(robot, q, qd, target=platform_target,
                                         poles=poles["platform_pose"], name="platform_pose",
                                         return_info=True, **kw)

    def ee_task(t, q, qd, **kw):
        columns = ee_columns[manager.mode]
        return rt.arm_pose_tracking(robot, q, qd, arm_columns=columns, position=ee_target,
                                    rotation=R_target, orientation=orientation,
                                    poles=poles["ee_pose"], name="ee_pose", return_info=True,
                                    **kw)

    def acceleration_task(t, q, qd):
        return rt.acceleration_minimization(robot, q, qd, name="acceleration")

    tasks = {"obstacle": obstacle_task, "joint_position_limits": joint_position_task,
             "joint_velocity_limits": joint_velocity_task, "arm_cog": cog_task,
             "platform_pose": platform_task, "ee_pose": ee_task,
             "acceleration": acceleration_task}
    table = load_priority_table(DATA / "table2_priorities.csv")
    for mode in table:
        _check_table({**table[mode], "acceleration": 7}, tuple(tasks), f"Table 2 row {mode!r}")

    def ee_distance(q):
        return float(np.linalg.norm(robot.position(q) - ee_target))

    manager = NavigationManipulationManager(table, ee_distance, data["switch_distance"],
                                            extra={"acceleration": 7}, latch=data["latch"])

    def reached(t, q, qd, history):
        position_error = ee_distance(q)
        angle = float(np.linalg.norm(so3_log(R_target @ robot.pose(q)[:3, :3].T)))
        if position_error < thresholds["position"] and angle < thresholds["orientation"]:
            return (f"target reached: position error {position_error:.4f} m, orientation "
                    f"error {angle:.4f} rad")
        return False

    return Scenario(
        name="Kinton UAM mission", robot=robot, q0=q0, qd0=qd0, tasks=tasks, dt=data["dt"],
        duration=data["duration"], manager=manager,
        bounds=rt.acceleration_bounds(robot.acceleration_limits), stop=reached,
        info={"ee_target": ee_target, "R_target": R_target, "platform_target": platform_target,
              "obstacle_center": center, "obstacle_radius": obstacle["radius"],
              "inflation_radius": obstacle["inflation_radius"],
              "uam_footprint_radius": data["uam_footprint_radius"], "d_min": d_min,
              "thresholds": thresholds, "switch_distance": data["switch_distance"],
              "orientation": orientation},
    )


def run_uam_mission(*, method: str = "lexqp", backend: str | None = None,
                    progress: bool | None = None, orientation: str | None = None,
                    cog_form: str = "vector", **options) -> SimResult:
    """Build :func:`uam_mission` and run it; ``options`` go to :meth:`Scenario.run`."""
    scenario = uam_mission(orientation=orientation, cog_form=cog_form)
    return scenario.run(method=method, backend=backend, progress=progress, **options)
