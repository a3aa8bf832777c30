r"""Priority tables (the thesis's Tables 2 and 3) and the managers that choose one each step.

A *priority table* maps every robot task's name to a priority (1 = highest; equal numbers share
a level) or ``None`` (disabled). A *manager* answers, at every step, with the table in force:
:class:`FixedPriorities` always the same, :class:`NavigationManipulationManager` switching from
the navigation row of Table 2 to the manipulation row (thesis 4.2.2). A manager may also say
which joints a task may use in the current mode (:meth:`PriorityManager.columns`), as the
end-effector task of the UAM does.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Mapping, Sequence
from numbers import Integral, Real
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import StackError

if TYPE_CHECKING:
    from .state import State

__all__ = [
    "PriorityManager",
    "FixedPriorities",
    "NavigationManipulationManager",
    "load_priority_table",
    "check_table",
]

Table = dict[str, int | None]


def check_table(table: Mapping, names: Sequence[str], where: str) -> Table:
    """Validate a priority table against the task names; return it as a plain dict.

    Raises
    ------
    StackError
        An unknown or missing task, a priority that is not a positive integer, or every task
        disabled.
    """
    if not isinstance(table, Mapping):
        raise StackError(
            f"{where} must be a dict task name -> priority (or None), got {type(table).__name__}"
        )
    unknown = sorted(set(table) - set(names))
    if unknown:
        raise StackError(
            f"{where} names unknown task(s) {unknown}; the tasks are {list(names)}",
            hint="fix the spelling, or add a robot task with that name",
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
            raise StackError(
                f"{where}: priority of {name!r} must be a positive integer or None, got {p!r}",
                task=name,
            )
        out[name] = None if p is None else int(p)
    if all(p is None for p in out.values()):
        raise StackError(f"{where} disables every task", hint="enable at least one task")
    return out


def load_priority_table(path: str | PathLike) -> dict[str, Table]:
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
            raise StackError(
                f"{path.name}: row {row[0]!r} has {len(row)} cells, the header {len(header)}"
            )
        entries: Table = {}
        for task, cell in zip(header[1:], row[1:], strict=True):
            cell = cell.strip()
            if cell in ("", "-"):
                entries[task] = None
                continue
            try:
                entries[task] = int(cell)
            except ValueError as exc:
                raise StackError(
                    f"{path.name}: priority {cell!r} of {task!r} in row "
                    f"{row[0]!r} is not an integer"
                ) from exc
        table[row[0].strip()] = entries
    return table


class PriorityManager:
    """Chooses the priority table of each step; subclasses implement :meth:`__call__`.

    Attributes
    ----------
    mode : str or None
        The current mode, if the manager has modes (recorded with each switch).
    """

    mode: str | None = None

    def __call__(self, t: float, state: State, history: Any) -> Mapping[str, int | None]:
        """The table in force at time ``t`` and ``state`` (``history``: the run so far)."""
        raise NotImplementedError

    def columns(self) -> dict[str, Any]:
        """Joints each task may use in the current mode (task name -> columns); none here."""
        return {}

    def reset(self) -> None:
        """Back to the initial mode (:func:`~lexsdp_teach.sim.simulate` calls it first)."""


class FixedPriorities(PriorityManager):
    """The same table at every step."""

    def __init__(self, table: Mapping[str, int | None]) -> None:
        self.table = dict(table)

    def __call__(self, t: float, state: State, history: Any) -> Mapping[str, int | None]:
        """The fixed table."""
        return self.table

    def __repr__(self) -> str:
        return f"FixedPriorities({self.table})"


class NavigationManipulationManager(PriorityManager):
    r"""The priority manager of thesis 4.2.2 (Table 2): navigation, then manipulation.

    The mode depends on the end-effector distance to its target :math:`d` (position only: the
    thesis says "distance between the actual and desired end-effector poses" without a metric;
    the switch is about the arm's workspace, which is a distance). It starts in
    ``"navigation"`` and switches to ``"manipulation"`` when :math:`d < d_s`. With
    ``latch=True`` (default) it never switches back: the thesis's missions switch once, and a
    latch cannot chatter. With ``latch=False`` it switches back when :math:`d > d_s + h`.

    Parameters
    ----------
    table : dict
        Mode -> task name -> priority, e.g. :func:`load_priority_table` of
        ``data/table2_priorities.csv``.
    distance : callable
        ``distance(state) -> float``, the end-effector distance to the target (m).
    switch_distance : float
        :math:`d_s > 0` (m).
    extra : dict, optional
        Priorities of tasks outside the table, in every mode (the acceleration task last).
    columns : dict, optional
        Task name -> mode -> joints the task may use in that mode.
    latch : bool
    hysteresis : float
        :math:`h \ge 0` (m).

    Attributes
    ----------
    mode : str
    switches : list of (float, str, str)
        ``(t, from_mode, to_mode)`` of every switch.
    """

    MODES = ("navigation", "manipulation")

    def __init__(
        self,
        table: Mapping[str, Mapping[str, int | None]],
        distance: Callable[[State], float],
        switch_distance: float,
        *,
        extra: Mapping[str, int | None] | None = None,
        columns: Mapping[str, Mapping[str, Any]] | None = None,
        latch: bool = True,
        hysteresis: float = 0.0,
    ) -> None:
        for mode in self.MODES:
            if mode not in table:
                raise StackError(
                    f"the manager's table has no {mode!r} row; rows are {sorted(table)}"
                )
        if set(table["navigation"]) != set(table["manipulation"]):
            raise StackError("the navigation and manipulation rows name different tasks")
        if (
            isinstance(switch_distance, bool)
            or not isinstance(switch_distance, Real)
            or not 0 < switch_distance < math.inf
        ):
            raise StackError(
                f"switch_distance must be a positive finite number, got {switch_distance!r}"
            )
        if not isinstance(hysteresis, Real) or not 0 <= hysteresis < math.inf:
            raise StackError(f"hysteresis must be a finite number >= 0, got {hysteresis!r}")
        if not callable(distance):
            raise StackError(
                f"distance must be a function of the State, got {distance!r}",
                hint="e.g. lambda state: float(np.linalg.norm(state.position() - target))",
            )
        extra = dict(extra or {})
        self.tables = {mode: {**dict(table[mode]), **extra} for mode in self.MODES}
        self.mode_columns = {
            name: {mode: None if cols is None else np.asarray(cols) for mode, cols in modes.items()}
            for name, modes in (columns or {}).items()
        }
        self.distance = distance
        self.switch_distance = float(switch_distance)
        self.latch = bool(latch)
        self.hysteresis = float(hysteresis)
        self.reset()

    def reset(self) -> None:
        """Back to navigation, with no switches recorded."""
        self.mode = "navigation"
        self.switches: list[tuple[float, str, str]] = []

    def __call__(self, t: float, state: State, history: Any = None) -> Mapping[str, int | None]:
        """The table for the state (switching mode if needed)."""
        d = float(self.distance(state))
        if math.isnan(d):
            raise StackError(
                f"the manager's distance is NaN at t = {t:g} s, so no mode can be chosen",
                hint="check the distance function and the state it reads",
            )
        new = self.mode
        if self.mode == "navigation" and d < self.switch_distance:
            new = "manipulation"
        elif (
            self.mode == "manipulation"
            and not self.latch
            and d > self.switch_distance + self.hysteresis
        ):
            new = "navigation"
        if new != self.mode:
            self.switches.append((float(t), self.mode, new))
            self.mode = new
        return self.tables[self.mode]

    def columns(self) -> dict[str, Any]:
        """The joints of each task with per-mode columns, in the current mode."""
        return {name: modes[self.mode] for name, modes in self.mode_columns.items()}
