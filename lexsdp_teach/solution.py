r"""Results of :func:`lexsdp_teach.solve`: the solution and one record per priority level."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["LevelResult", "Solution", "level_results"]


class LevelResult:
    r"""What happened at one priority level.

    The residuals, slacks and cost are computed from the final :math:`x`, and the row index
    sets (``kept_rows`` ...) from the level's row masks, the first time one of them is read
    (a control loop that reads only ``x`` does not pay for them); every field can be
    assigned.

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
    constant_rows
        For each task, the indices of the rows whose value the levels above already fixed
        (reduced to their free directions they are round-off, below
        :data:`lexsdp_teach.linalg.RANK_RTOL` of their norm): they are no rows of the level
        problem, their residual is a constant. A row repeated at a lower priority is one.
    inactive_rows
        For each inequality task, the rows that could not be active: right-hand side ``+inf``,
        or so far from the current point that they were left out of the level problem (checked
        afterwards; see :mod:`lexsdp_teach.methods.cascade`).
    status
        ``"solved"``: the level's point passed the certificate
        (:func:`lexsdp_teach.certify.certify_level`: feasible, and the KKT conditions hold);
        ``"certified"``: the solver stopped early but its point polished to a certified optimum;
        ``"analytic"``: no solver was needed (least squares, the level's unconstrained
        optimum, or the KKT point of the active set read off it, certified the same way);
        ``"determined"``: no freedom was left;
        ``"uncertified"``: ``polish=False`` and the solver's point did not pass the certificate
        (accepted as asked, to study raw solver output).
    certificate
        The :class:`~lexsdp_teach.certify.Certificate` of the accepted point (feasibility,
        KKT residual, active rows), or None.
    attempts
        What was tried at this level, in order, e.g. ``["clarabel: Solved, certified"]``.
    solve_time
        Wall time spent on this level, seconds.
    dof_before, dof_after
        Dimension of the solution set (free directions) entering and leaving the level.
    problem
        The level problem handed to the solver (see ``lexsdp_teach.build_level_qp`` and
        ``build_level_sdp``), kept when ``solve(..., keep_problems=True)``.
    """

    _LAZY = ("cost", "residuals", "slacks")

    def __init__(
        self,
        priority: int,
        task_names: tuple[str, ...],
        *,
        tasks: tuple = (),
        x: np.ndarray | None = None,
        slack_weight: float = 1.0,
        status: str = "",
        solve_time: float = 0.0,
        dof_before: int | None = None,
        dof_after: int | None = None,
        problem: Any = None,
        kept_rows: dict | None = None,
        locked_rows: dict | None = None,
        constant_rows: dict | None = None,
        inactive_rows: dict | None = None,
        certificate: Any = None,
        attempts: list[str] | None = None,
    ) -> None:
        self.priority = priority
        self.task_names = tuple(task_names)
        self.status = status
        self.solve_time = solve_time
        self.dof_before = dof_before
        self.dof_after = dof_after
        self.problem = problem
        self._rows: dict[str, dict] | None = None
        self._row_source: tuple | None = None
        if any(v is not None for v in (kept_rows, locked_rows, constant_rows, inactive_rows)):
            self._rows = {
                "kept_rows": kept_rows or {},
                "locked_rows": locked_rows or {},
                "constant_rows": constant_rows or {},
                "inactive_rows": inactive_rows or {},
            }
        self.certificate = certificate
        self.attempts = [] if attempts is None else attempts
        self._source = (tasks, x, slack_weight)
        self._values: dict[str, Any] | None = None

    def _set_row_masks(
        self,
        eq_owner: np.ndarray,
        in_owner: np.ndarray,
        e_const: np.ndarray,
        c_const: np.ndarray,
        violated: np.ndarray,
        omitted: np.ndarray,
    ) -> None:
        """Keep the level's row masks; the per-task index sets are made when first read.

        ``e_const`` may be a function returning ``(e_const, c_const)``, called then.
        """
        self._row_source = (eq_owner, in_owner, e_const, c_const, violated, omitted)
        self._rows = None

    def _row_sets(self) -> dict[str, dict]:
        if self._rows is None:
            rows = {"kept_rows": {}, "locked_rows": {}, "constant_rows": {}, "inactive_rows": {}}
            if self._row_source is not None:
                eq_owner, in_owner, e_const, c_const, violated, omitted = self._row_source
                if callable(e_const):  # computed only now: (e_const, c_const)
                    e_const, c_const = e_const()
                for i, t in enumerate(self._source[0]):
                    if t.is_equality:
                        own = np.flatnonzero(eq_owner == i)
                        rows["constant_rows"][t.name] = own[e_const[own]] - own[0]
                        continue
                    own = np.flatnonzero(in_owner == i)
                    first = own[0]
                    rows["kept_rows"][t.name] = own[~violated[own]] - first
                    rows["locked_rows"][t.name] = own[violated[own]] - first
                    rows["constant_rows"][t.name] = own[c_const[own]] - first
                    rows["inactive_rows"][t.name] = own[omitted[own]] - first
            self._rows = rows
        return self._rows

    def _evaluate(self) -> dict[str, Any]:
        if self._values is None:
            tasks, x, rho = self._source
            residuals, slacks, cost = {}, {}, 0.0
            if x is not None:
                for t in tasks:
                    r = t.J @ x - t.rhs
                    if t.is_equality:
                        residuals[t.name] = r
                        cost += float(r @ r)
                    else:
                        w = np.maximum(r, 0.0)
                        slacks[t.name] = w
                        cost += rho * float(w @ w)
            self._values = {"cost": cost, "residuals": residuals, "slacks": slacks}
        return self._values

    cost = property(
        lambda self: self._evaluate()["cost"],
        lambda self, v: self._evaluate().__setitem__("cost", v),
    )
    residuals = property(
        lambda self: self._evaluate()["residuals"],
        lambda self, v: self._evaluate().__setitem__("residuals", v),
    )
    slacks = property(
        lambda self: self._evaluate()["slacks"],
        lambda self, v: self._evaluate().__setitem__("slacks", v),
    )
    kept_rows = property(
        lambda self: self._row_sets()["kept_rows"],
        lambda self, v: self._row_sets().__setitem__("kept_rows", v),
    )
    locked_rows = property(
        lambda self: self._row_sets()["locked_rows"],
        lambda self, v: self._row_sets().__setitem__("locked_rows", v),
    )
    constant_rows = property(
        lambda self: self._row_sets()["constant_rows"],
        lambda self, v: self._row_sets().__setitem__("constant_rows", v),
    )
    inactive_rows = property(
        lambda self: self._row_sets()["inactive_rows"],
        lambda self, v: self._row_sets().__setitem__("inactive_rows", v),
    )

    def summary(self) -> str:
        """Return a one-line human-readable summary."""
        locked = sum(len(v) for v in self.locked_rows.values())
        constant = sum(len(v) for v in self.constant_rows.values())
        text = (
            f"priority {self.priority}: {', '.join(self.task_names)} | cost {self.cost:.3g}"
            f" | rows locked {locked} | dof {self.dof_before}->{self.dof_after}"
            f" | {self.status}"
        )
        return text + (f" | constant rows {constant}" if constant else "")

    def __repr__(self) -> str:
        return (
            f"LevelResult(priority={self.priority}, task_names={self.task_names}, "
            f"status={self.status!r}, dof {self.dof_before}->{self.dof_after})"
        )


def level_results(levels: list, x: np.ndarray, slack_weight: float) -> list[LevelResult]:
    r"""Return one :class:`LevelResult` per level, residuals and slacks evaluated lazily at ``x``.

    Parameters
    ----------
    levels
        :class:`~lexsdp_teach.tasks.Level` objects, highest priority first.
    x
        The solution, shape ``(n,)``.
    slack_weight
        :math:`\rho` of the level cost.

    Returns
    -------
    list of LevelResult
    """
    return [
        LevelResult(lv.priority, lv.names, tasks=lv.tasks, x=x, slack_weight=slack_weight)
        for lv in levels
    ]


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
        raise KeyError(
            f"no level with priority {priority}; levels: {[lv.priority for lv in self.levels]}"
        )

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
