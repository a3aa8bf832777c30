r"""The course's scenarios: what :func:`~lexsdp_teach.sim.simulate` needs, read from ``data/``.

* :mod:`.planar4`: the 4-link planar arm of Appendix B (Figures 24-25, Table 3);
* :mod:`.uam`: the Kinton mission of thesis 4.2.2-4.3 (Table 2).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..datafiles import data_path
from ..priorities import PriorityManager
from ..recording import Obstacle, SimResult
from ..robot_tasks.base import RobotTask
from ..sim import simulate

__all__ = [
    "Scenario",
    "planar4_scenario",
    "run_planar4",
    "uam_mission",
    "run_uam_mission",
    "read_json",
]


def read_json(name: str) -> dict:
    """A data file of ``data/`` as a dict."""
    with open(data_path(name), encoding="utf-8") as handle:
        return json.load(handle)


@dataclass
class Scenario:
    """A robot, its robot tasks, a priority manager and the run settings, plus the scenario's data.

    Attributes
    ----------
    name : str
    robot, q0, qd0, tasks, manager, dt, duration, bounds, stop, obstacles
        As in :func:`~lexsdp_teach.sim.simulate`.
    info : dict
        Scenario data for plots and checks (path, obstacle, targets, thresholds, ...).
    """

    name: str
    robot: Any
    q0: np.ndarray
    qd0: np.ndarray
    tasks: Sequence[RobotTask]
    manager: PriorityManager | dict
    dt: float
    duration: float
    bounds: Any = None
    stop: Callable | None = None
    obstacles: Sequence[Obstacle] = ()
    info: dict = field(default_factory=dict)

    def task(self, name: str) -> RobotTask:
        """The robot task called ``name``."""
        for task in self.tasks:
            if task.name == name:
                return task
        raise KeyError(f"no task {name!r}; tasks are {[t.name for t in self.tasks]}")

    def replace_task(self, task: RobotTask) -> None:
        """Put ``task`` in place of the scenario's task of the same name (same priority)."""
        self.tasks = [task if old.name == task.name else old for old in self.tasks]
        self.task(task.name)  # raises if no task had that name

    @property
    def priorities(self) -> dict | None:
        """The fixed priority table, if the scenario has one (else ``None``)."""
        table = getattr(self.manager, "table", self.manager)
        return dict(table) if isinstance(table, dict) else None

    def run(
        self,
        *,
        method: str = "lexqp",
        backend: str | None = None,
        progress: bool | None = None,
        **options: Any,
    ) -> SimResult:
        """Simulate the scenario with :func:`~lexsdp_teach.sim.simulate`.

        ``options`` (``duration``, ``bounds``, ``jdot``, solver options) override or extend the
        stored settings.
        """
        settings = dict(
            dt=self.dt,
            duration=self.duration,
            bounds=self.bounds,
            stop=self.stop,
            obstacles=self.obstacles,
        )
        settings.update(options)
        return simulate(
            self.robot,
            self.q0,
            self.qd0,
            self.tasks,
            self.manager,
            method=method,
            backend=backend,
            progress=progress,
            **settings,
        )


from .planar4 import planar4_scenario, run_planar4  # noqa: E402
from .uam import run_uam_mission, uam_mission  # noqa: E402
