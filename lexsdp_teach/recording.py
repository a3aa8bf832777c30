r"""What a closed-loop run records: :class:`SimResult`, and the :class:`Recorder` that fills it.

States are recorded at the :math:`N+1` instants :math:`t_0 \dots t_N`; quantities of a step
(accelerations, task records, priorities, timings) at the :math:`N` instants where a stack was
solved, :math:`t_0 \dots t_{N-1}`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .robot_tasks.obstacle import link_segments, segment_distances
from .state import State

__all__ = ["Event", "History", "Obstacle", "SimResult", "Recorder"]


@dataclass(frozen=True)
class Event:
    """Something that happened during a run (a priority change, a stop, an initial condition)."""

    t: float
    step: int
    kind: str
    message: str
    data: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Obstacle:
    """A sphere (3-coordinate centre) or vertical cylinder (2 coordinates) the run watches.

    Attributes
    ----------
    name : str
    center : tuple of float
    radius : float
        The physical radius (m), without safety margins.
    """

    name: str
    center: tuple
    radius: float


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
        Task name -> the record of its latest build (values, errors); when the manager is
        called this is still the previous step's.
    priorities : dict
        The priority table of the previous step.
    events : list of Event
    """

    step: int = 0
    t: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    priorities: dict = field(default_factory=dict)
    events: list = field(default_factory=list)


def _stack(records: list, steps: int) -> Any:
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


@dataclass
class SimResult:
    r"""Everything recorded by :func:`~lexsdp_teach.sim.simulate`.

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
        Per task, every entry of its record over the steps (e.g. ``values["obstacle"]
        ["clearance"]``, shape (N,); ``values["position"]["error"]``, shape (N, 2)).
    residuals : dict of str -> ndarray, shape (N, r)
        :math:`J\ddot q - b` of every task (NaN where disabled).
    slacks : dict of str -> ndarray, shape (N, r)
        Slacks :math:`w` of the inequality tasks from the solver (NaN where disabled).
    solve_times, step_times : ndarray, shape (N,)
        Solver time reported by the solution, and whole-step wall time (s).
    timings : dict of str -> ndarray, shape (N,)
        Wall time per step of each layer (s): ``"tasks"`` (the manager and building every
        task from the State, with the State's lazy Jacobians), ``"solve"`` (the call to
        :func:`lexsdp_teach.solve`), ``"kinematics"`` (integration and the next State's
        forward kinematics), ``"record"`` (the tasks' records, residuals, distances).
    link_distances : dict of str -> ndarray, shape (N+1, links)
        Per watched obstacle, the distance of every link segment to the obstacle's surface
        (m; negative inside it).
    platform_speed : ndarray, shape (N+1,) or None
        Speed of the platform frame's origin (m/s), for robots with a platform.
    initial_conditions : dict of str -> ndarray
        Per inequality task, the Gronwall start :math:`g(0) = \dot\sigma(0) + \lambda_1
        \sigma(0)` of each row; an ``Event("initial_condition")`` names the positive ones.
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
    timings: dict = field(default_factory=dict)
    link_distances: dict = field(default_factory=dict)
    platform_speed: np.ndarray | None = None
    initial_conditions: dict = field(default_factory=dict)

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
            raise KeyError(f"task {name!r} recorded no {key!r}; it has {sorted(self.values[name])}")
        return self.values[name][key]

    def events_of(self, kind: str) -> list:
        """The events of one kind (``"priorities"``, ``"stop"``, ``"initial_condition"``)."""
        return [e for e in self.events if e.kind == kind]

    def penetration(self, obstacle: str | None = None) -> tuple[float, float]:
        """Deepest penetration of any link into an obstacle (m, >= 0) and the time inside (s)."""
        names = [obstacle] if obstacle else list(self.link_distances)
        if not names:
            return 0.0, 0.0
        closest = np.min([self.link_distances[n].min(axis=1) for n in names], axis=0)
        return float(max(0.0, -closest.min())), float(np.count_nonzero(closest < 0) * self.dt)

    def summary(self) -> str:
        """A few lines: steps, times, errors, clearances, events."""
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
        for name in self.link_distances:
            depth, inside = self.penetration(name)
            lines.append(
                f"  links vs {name}: deepest {100 * depth:.1f} cm inside, {inside:.1f} s inside"
            )
        lines += [f"  t = {e.t:.2f} s: {e.kind}: {e.message}" for e in self.events]
        return "\n".join(lines)


class Recorder:
    """Collects a run step by step and makes the :class:`SimResult`.

    Parameters
    ----------
    robot : Robot
    names : sequence of str
        The task names, in stack order.
    obstacles : sequence of Obstacle
        Obstacles whose distance to every link is recorded.
    t0 : float
    state : State
        The initial state.
    """

    def __init__(
        self,
        robot: Any,
        names: Sequence[str],
        obstacles: Sequence[Obstacle],
        t0: float,
        state: State,
    ) -> None:
        self.robot, self.names, self.obstacles = robot, tuple(names), tuple(obstacles)
        self.links = link_segments(robot)
        self._ends = np.array(
            [
                [robot.frame_index(a) for a, _ in self.links],
                [robot.frame_index(b) for _, b in self.links],
            ],
            dtype=int,
        )
        # (name, centre, coordinates compared, radius): converted once, not at every step
        self._watched = [
            (o.name, center, center.size, o.radius)
            for o in self.obstacles
            for center in [np.asarray(o.center, dtype=float)]
        ]
        self.t, self.q, self.qd, self.qdd = [t0], [state.q], [state.qd], []
        self.priorities = {n: [] for n in names}
        self.info = {n: [] for n in names}
        self.residuals = {n: [] for n in names}
        self.slacks = {n: [] for n in names}
        self.solve_times: list[float] = []
        self.timings: dict[str, list[float]] = {
            "tasks": [],
            "solve": [],
            "kinematics": [],
            "record": [],
        }
        self.distances = {o.name: [] for o in self.obstacles}
        self.speeds: list[float] = []
        self.initial_conditions: dict = {}
        self._watch(state)

    def _watch(self, state: State) -> None:
        if self._watched:
            origins = state.frames[:, :3, 3]
            a, b = origins[self._ends[0]], origins[self._ends[1]]
            for name, center, dims, radius in self._watched:
                self.distances[name].append(
                    segment_distances(a[:, :dims], b[:, :dims], center) - radius
                )
        frame = self.robot.platform_frame
        if frame is not None:
            velocity = state.velocity(frame)
            self.speeds.append(math.sqrt(velocity @ velocity))

    def step(
        self,
        t_next: float,
        state: State,
        qdd: np.ndarray,
        table: dict,
        built: dict,
        infos: dict,
        slacks: dict,
        solve_time: float,
        timings: dict,
    ) -> None:
        """Record one solved step and the new state it led to."""
        for name in self.names:
            task = built[name]
            enabled = table[name] is not None
            self.priorities[name].append(table[name])
            self.info[name].append(infos[name])
            self.residuals[name].append(task.J @ qdd - task.rhs if enabled else None)
            self.slacks[name].append(slacks.get(name) if enabled else None)
        self.qdd.append(qdd)
        self.t.append(t_next)
        self.q.append(state.q)
        self.qd.append(state.qd)
        self.solve_times.append(solve_time)
        for key, value in timings.items():
            self.timings[key].append(value)
        self._watch(state)

    def result(
        self, *, events: list, method: str, backend: str | None, dt: float, wall_time: float
    ) -> SimResult:
        """The :class:`SimResult` of the steps recorded so far."""
        done = len(self.qdd)
        values = {}
        for name in self.names:
            keys: list[str] = []
            infos = self.info[name][:done]
            for info in infos:
                keys += [k for k in info if k not in keys]
            values[name] = {k: _stack([info.get(k) for info in infos], done) for k in keys}
        timings = {
            k: np.array(v[:done]) if len(v) >= done else np.zeros(done)
            for k, v in self.timings.items()
        }
        return SimResult(
            t=np.array(self.t[: done + 1]),
            q=np.array(self.q[: done + 1]),
            qd=np.array(self.qd[: done + 1]),
            qdd=np.array(self.qdd).reshape(done, self.robot.n),
            task_names=self.names,
            priorities={
                n: np.array([np.nan if p is None else p for p in self.priorities[n]])
                for n in self.names
            },
            values=values,
            residuals={n: _stack(self.residuals[n], done) for n in self.names},
            slacks={
                n: _stack(self.slacks[n], done)
                for n in self.names
                if any(s is not None for s in self.slacks[n])
            },
            solve_times=np.array(self.solve_times[:done]),
            step_times=sum(timings.values()) if done else np.zeros(0),
            events=list(events),
            method=method,
            backend=backend,
            dt=dt,
            wall_time=wall_time,
            timings=timings,
            link_distances={
                n: np.array(d[: done + 1]).reshape(done + 1, len(self.links))
                for n, d in self.distances.items()
            },
            platform_speed=np.array(self.speeds[: done + 1]) if self.speeds else None,
            initial_conditions=dict(self.initial_conditions),
        )
