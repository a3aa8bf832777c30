r"""Results of :func:`lexsdp_teach.solve`: the solution and one record per priority level."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["LevelResult", "Solution"]


@dataclass
class LevelResult:
    r"""What happened at one priority level.

    Attributes
    ----------
    priority
        The level's priority (1 is the highest).
    task_names
        Names of the level's tasks.
    cost
        The level's cost at the final :math:`x`:
        :math:`\|E x - g\|^2 + \rho \|\max(C x - d, 0)\|^2`, thesis (44)/(47)/(112) (the sum of
        squared equality residuals and weighted squared slacks). The lexicographic property says
        this value does not change when lower levels are added to the stack.
    residuals
        For each equality task, :math:`J x - b`, shape ``(r,)``.
    slacks
        For each inequality task, the slack :math:`w = \max(J x - b, 0)` of every row, shape
        ``(r,)``; zero where the row holds.
    kept_rows
        For each inequality task, the indices of the rows passed to lower levels as hard
        inequalities (they held at this level, Algorithm 1 line 13).
    locked_rows
        For each inequality task, the indices of the rows locked as equalities
        :math:`c_k x = c_k x^*` for lower levels (violated at this level, line 15).
    status
        ``"solved"`` or ``"almost_solved"`` (the solver's word), ``"certified"`` (the solver
        stopped early but its point polished to a certified optimum), ``"analytic"`` (least
        squares, or a level skipped by ``shortcut=True``), ``"determined"`` (no freedom was
        left, nothing to solve).
    solve_time
        Wall time spent on this level, seconds.
    dof_before, dof_after
        Dimension of the solution set (free directions) entering and leaving the level.
    problem
        The level problem handed to the solver (see ``lexsdp_teach.build_level_qp`` and
        ``build_level_sdp``), kept when ``solve(..., keep_problems=True)``.
    """

    priority: int
    task_names: tuple[str, ...]
    cost: float = 0.0
    residuals: dict[str, np.ndarray] = field(default_factory=dict)
    slacks: dict[str, np.ndarray] = field(default_factory=dict)
    kept_rows: dict[str, np.ndarray] = field(default_factory=dict)
    locked_rows: dict[str, np.ndarray] = field(default_factory=dict)
    status: str = ""
    solve_time: float = 0.0
    dof_before: int | None = None
    dof_after: int | None = None
    problem: Any = None

    def summary(self) -> str:
        """Return a one-line human-readable summary."""
        locked = sum(len(v) for v in self.locked_rows.values())
        return (
            f"priority {self.priority}: {', '.join(self.task_names)} | cost {self.cost:.3g}"
            f" | rows locked {locked} | dof {self.dof_before}->{self.dof_after}"
            f" | {self.status}"
        )


@dataclass
class Solution:
    r"""The answer of :func:`lexsdp_teach.solve`.

    Attributes
    ----------
    x
        The solution, shape ``(n,)`` (joint accelerations :math:`\ddot q` in the course).
    levels
        One :class:`LevelResult` per priority level, highest priority first.
    method, backend
        What computed it.
    solve_time
        Total wall time, seconds.
    info
        Method-specific extras (e.g. the weights of the weighted QP).
    """

    x: np.ndarray
    levels: list[LevelResult]
    method: str
    backend: str | None
    solve_time: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    def level(self, priority: int) -> LevelResult:
        """Return the record of the level with this priority."""
        for lv in self.levels:
            if lv.priority == priority:
                return lv
        raise KeyError(f"no level with priority {priority}; levels: "
                       f"{[lv.priority for lv in self.levels]}")

    @property
    def costs(self) -> np.ndarray:
        """Level costs, highest priority first, shape ``(levels,)``."""
        return np.array([lv.cost for lv in self.levels])

    def residual(self, name: str) -> np.ndarray:
        """Return the residual (equality) or slack (inequality) of the task called ``name``."""
        for lv in self.levels:
            if name in lv.residuals:
                return lv.residuals[name]
            if name in lv.slacks:
                return lv.slacks[name]
        raise KeyError(f"no task named {name!r}")

    def summary(self) -> str:
        """Return a multi-line human-readable summary."""
        head = f"{self.method} ({self.backend or 'numpy'}): x = {np.round(self.x, 6)}"
        return "\n".join([head] + ["  " + lv.summary() for lv in self.levels])

    def __repr__(self) -> str:
        return f"Solution(method={self.method!r}, backend={self.backend!r}, x={self.x!r})"
