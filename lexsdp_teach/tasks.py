r"""Tasks: the row blocks the solvers see, and their grouping into priority levels.

A task is a block of rows of one linear condition on the unknown :math:`x \in \mathbb{R}^n`
(in the course, :math:`x = \ddot q`, the joint accelerations):

* an *equality* task asks :math:`J x = b`, solved in the least-squares sense
  :math:`\min \|J x - b\|^2` (thesis (11), (39));
* an *inequality* task asks :math:`J x \le b` row by row (thesis (33), (43)).

Here :math:`J \in \mathbb{R}^{r \times n}` is the task Jacobian and :math:`b \in \mathbb{R}^r`
the right-hand side (the thesis's :math:`\widetilde{\ddot\sigma}` of (61), (76)). Priority 1 is
the highest, as in the thesis's Tables 2 and 3; tasks that share a priority form one level.

A *robot task* (see :mod:`lexsdp_teach.robot_tasks`) is a function of the robot's state that
builds a :class:`Task`; the solvers only ever see :class:`Task` objects.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from numbers import Integral, Real

import numpy as np
from numpy.typing import ArrayLike

from .errors import StackError, TaskError

__all__ = [
    "Kind",
    "Level",
    "Task",
    "group_levels",
    "check_bounds",
    "n_columns",
    "solver_rows",
    "row_layout",
    "MAX_MAGNITUDE",
    "ROW_ROUNDOFF",
]

MAX_MAGNITUDE = 1e75
r"""The largest magnitude of a finite entry of :math:`J`, of :math:`b`, of a box bound that
counts, and of a solution.

A level's cost squares residuals :math:`Jx - b`, and its certificate squares gradients
:math:`J^\top(Jx - b)` and compares them with tolerances built from norms of the data and of
:math:`x`: fourth powers of the magnitudes. :math:`(10^{75})^4 = 10^{300}` stays below the
overflow of double precision (:math:`1.8\cdot 10^{308}`) with room for the sums. Past it a
tolerance can come out infinite and a certificate would accept any point (a task's rhs of
:math:`10^{200}` was "solved" breaking the level above by as much), so larger entries are
refused where a task is made, and a solution beyond it is an error. A box bound beyond it is
"no bound": no admissible point reaches it."""


ROW_ROUNDOFF = 1e-14
r"""A row of a task whose norm is at most this share of the task's largest row is read as zero.

A Jacobian row at a singular configuration is :math:`\cos(\pi/2) = 6\cdot 10^{-17}` times the
task's other entries: round-off of a zero row, which no acceleration moves. Taken as a row it
asks for accelerations of :math:`10^{15}` (the methods then disagree on whether to chase them),
so the levels hold it as zero and its residual as a constant (:func:`solver_rows`). Rows of a
task that differ by units (1e6 and 1e-6 in one task, 1e-12 apart) stay rows."""


def row_layout(tasks: Sequence[Task]) -> tuple[np.ndarray, np.ndarray]:
    """Where each task's rows start among the stacked rows, and the task of every row."""
    counts = np.array([t.J.shape[0] for t in tasks])
    starts = np.zeros(counts.size, dtype=int)
    np.cumsum(counts[:-1], out=starts[1:])
    return starts, np.repeat(np.arange(counts.size), counts)


def solver_rows(
    tasks: Sequence[Task], layout: tuple[np.ndarray, np.ndarray] | None = None
) -> list[np.ndarray]:
    """Each task's J as the levels take it: rows of round-off (:data:`ROW_ROUNDOFF`) zeroed.

    One vectorised pass over the whole stack (``layout``: :func:`row_layout` of a structure
    already seen); the tasks' own arrays where nothing is zeroed.
    """
    Js = [t.J for t in tasks]
    if not Js:
        return Js
    starts, owner = row_layout(tasks) if layout is None else layout
    stacked = np.concatenate(Js)
    squares = np.einsum("ij,ij->i", stacked, stacked)
    largest = np.maximum.reduceat(squares, starts)[owner]
    suspect = squares <= ROW_ROUNDOFF**2 * largest  # zero rows too: told apart below
    if not suspect.any():
        return Js
    roundoff = suspect & (squares > 0)
    if not roundoff.any():
        return Js
    out = []
    for i, J in enumerate(Js):
        rows = roundoff[starts[i] : starts[i] + J.shape[0]]
        if rows.any():
            J = J.copy()
            J[rows] = 0.0
            J.setflags(write=False)
        out.append(J)
    return out


class Kind(str, Enum):
    """Whether a task asks ``J x = rhs`` or ``J x <= rhs``."""

    EQUALITY = "equality"
    INEQUALITY = "inequality"


def _real_array(name: str, what: str, value) -> np.ndarray:
    """``value`` as a float array; complex or non-numeric input raises TaskError."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{what} is not numeric ({exc})", task=name) from exc
    if np.iscomplexobj(raw):
        raise TaskError(
            f"{what} is complex (dtype {raw.dtype}); tasks are real",
            task=name,
            hint="pass the real part, e.g. np.real(...), if that is meant",
        )
    try:
        return np.array(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{what} is not numeric ({exc})", task=name) from exc


def _as_matrix(name: str, J) -> np.ndarray:
    J = _real_array(name, "J", J)
    if J.ndim == 1:
        J = J[None, :]
    if J.ndim != 2:
        raise TaskError(
            f"J must be a 2-D array of shape (rows, n), got {J.ndim}-D shape {J.shape}",
            task=name,
            hint="pass one row per task coordinate, one column per joint",
        )
    if J.shape[0] == 0 or J.shape[1] == 0:
        raise TaskError(
            f"J has shape {J.shape}; it needs at least one row and one column", task=name
        )
    if not np.all(np.isfinite(J)):
        bad = np.argwhere(~np.isfinite(J))[0]
        raise TaskError(
            f"J contains NaN or inf (first at row {bad[0]}, column {bad[1]})",
            task=name,
            hint="check the robot state (q, q_dot) the Jacobian was computed from",
        )
    if np.any(np.abs(J) > MAX_MAGNITUDE):
        bad = np.argwhere(np.abs(J) > MAX_MAGNITUDE)[0]
        raise TaskError(
            f"J has an entry of {J[bad[0], bad[1]]:.1e} (row {bad[0]}, column {bad[1]}), "
            f"beyond {MAX_MAGNITUDE:.0e} (see tasks.MAX_MAGNITUDE: the costs would overflow)",
            task=name,
            hint=_SCALE_HINT,
        )
    return J


_SCALE_HINT = (
    "scale the task: divide its J and rhs by the same factor (the same rows); from a robot "
    "task, numbers this large mean the motion has diverged (check q and q_dot)"
)


def _as_rhs(name: str, rhs, rows: int, inequality: bool) -> np.ndarray:
    rhs = _real_array(name, "rhs", rhs).reshape(-1)
    if rhs.size == 1 and rows > 1:
        raise TaskError(
            f"rhs has 1 entry but J has {rows} rows",
            task=name,
            hint="give one right-hand side value per row of J",
        )
    if rhs.size != rows:
        raise TaskError(
            f"rhs has {rhs.size} entries but J has {rows} rows",
            task=name,
            hint="give one right-hand side value per row of J",
        )
    if inequality and np.any(rhs == -np.inf):
        raise TaskError(
            f"rhs entry {int(np.argmax(rhs == -np.inf))} is -inf: J x <= -inf can never hold",
            task=name,
            hint="+inf means 'no bound' (the row is dropped); -inf has no meaning",
        )
    bad = np.isnan(rhs) | (np.isinf(rhs) if not inequality else False)
    if np.any(bad):
        raise TaskError(
            f"rhs contains NaN or inf (first at entry {int(np.argmax(bad))})",
            task=name,
            hint="check the task reference and gains that built the right-hand side"
            + ("" if inequality else "; only an inequality row may have rhs +inf (no bound)"),
        )
    huge = np.isfinite(rhs) & (np.abs(rhs) > MAX_MAGNITUDE)
    if np.any(huge):
        i = int(np.argmax(huge))
        raise TaskError(
            f"rhs entry {i} is {rhs[i]:.1e}, beyond {MAX_MAGNITUDE:.0e} (see "
            "tasks.MAX_MAGNITUDE: the costs would overflow)",
            task=name,
            hint=_SCALE_HINT + ("; write +inf for 'no bound'" if inequality else ""),
        )
    return rhs


@dataclass(frozen=True, eq=False)
class Task:
    r"""One task: :math:`J x = b` (equality) or :math:`J x \le b` (inequality).

    Prefer the constructors :meth:`equality` and :meth:`inequality`.

    Parameters
    ----------
    name
        A unique, human-readable name; errors and results refer to it.
    J
        Task Jacobian, shape ``(r, n)``; a 1-D array is one row. Finite, entries at most
        :data:`MAX_MAGNITUDE` in magnitude.
    rhs
        Right-hand side :math:`b`, shape ``(r,)``, finite and at most :data:`MAX_MAGNITUDE`
        in magnitude; an inequality row may have ``+inf`` ("no bound": the row always holds
        and is dropped). ``-inf`` is refused: no point satisfies :math:`J x \le -\infty`.
    kind
        :attr:`Kind.EQUALITY` or :attr:`Kind.INEQUALITY`.
    priority
        Positive integer, 1 the highest.
    weight
        Optional positive weight :math:`w_i` for the weighted QP (36); ignored by the
        strict-hierarchy methods.
    """

    name: str
    J: np.ndarray
    rhs: np.ndarray
    kind: Kind = Kind.EQUALITY
    priority: int = 1
    weight: float | None = None
    _checked: bool = field(default=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise TaskError(f"a task name must be a non-empty string, got {self.name!r}")
        name = self.name
        try:
            kind = Kind(self.kind)
        except ValueError as exc:
            raise TaskError(
                f"kind must be 'equality' or 'inequality', got {self.kind!r}", task=name
            ) from exc
        if isinstance(self.priority, bool) or not isinstance(self.priority, Integral):
            raise TaskError(
                f"priority must be a positive integer, got {self.priority!r}",
                task=name,
                hint="use 1 for the highest priority, 2 for the next, ...",
            )
        if self.priority < 1:
            raise TaskError(
                f"priority must be a positive integer, got {self.priority}",
                task=name,
                hint="use 1 for the highest priority, 2 for the next, ...",
            )
        weight = self.weight
        if weight is not None:
            if isinstance(weight, bool) or not isinstance(weight, Real):
                raise TaskError(f"weight must be a positive number, got {weight!r}", task=name)
            if not np.isfinite(weight) or weight <= 0:
                raise TaskError(f"weight must be positive and finite, got {weight}", task=name)
            weight = float(weight)
        J = _as_matrix(name, self.J)
        rhs = _as_rhs(name, self.rhs, J.shape[0], kind is Kind.INEQUALITY)
        J.setflags(write=False)
        rhs.setflags(write=False)
        object.__setattr__(self, "J", J)
        object.__setattr__(self, "rhs", rhs)
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "priority", int(self.priority))
        object.__setattr__(self, "weight", weight)

    @classmethod
    def equality(
        cls,
        name: str,
        J: ArrayLike,
        rhs: ArrayLike,
        *,
        priority: int = 1,
        weight: float | None = None,
    ) -> Task:
        r"""Build the equality task :math:`J x = b`, solved as :math:`\min \|J x - b\|^2`."""
        return cls(name, J, rhs, Kind.EQUALITY, priority, weight)

    @classmethod
    def inequality(
        cls,
        name: str,
        J: ArrayLike,
        rhs: ArrayLike,
        *,
        priority: int = 1,
        weight: float | None = None,
    ) -> Task:
        r"""Build the inequality task :math:`J x \le b` (row by row)."""
        return cls(name, J, rhs, Kind.INEQUALITY, priority, weight)

    @property
    def rows(self) -> int:
        """Number of rows :math:`r`."""
        return self.J.shape[0]

    @property
    def n(self) -> int:
        """Number of columns (unknowns) :math:`n`."""
        return self.J.shape[1]

    @property
    def is_equality(self) -> bool:
        """True for an equality task."""
        return self.kind is Kind.EQUALITY

    def residual(self, x: np.ndarray) -> np.ndarray:
        r"""Return :math:`J x - b`, shape ``(r,)``."""
        return self.J @ x - self.rhs

    def violation(self, x: np.ndarray) -> np.ndarray:
        r"""Return how far ``x`` is from fulfilling the task, shape ``(r,)``.

        :math:`J x - b` for an equality, :math:`\max(J x - b, 0)` for an inequality.
        """
        res = self.residual(x)
        return res if self.is_equality else np.maximum(res, 0.0)

    def with_priority(self, priority: int) -> Task:
        """Return a copy of the task at another priority."""
        return Task(self.name, self.J, self.rhs, self.kind, priority, self.weight)

    def __repr__(self) -> str:
        return (
            f"Task.{self.kind.value}({self.name!r}, J: {self.J.shape[0]}x{self.J.shape[1]}, "
            f"priority={self.priority})"
        )


@dataclass(frozen=True)
class Level:
    r"""All tasks of one priority, stacked (thesis Algorithm 1, lines 6-7).

    Attributes
    ----------
    priority
        The tasks' common priority.
    tasks
        The tasks, in the order given.
    E, g
        Stacked equality rows :math:`E_{curr} \in \mathbb{R}^{r_e \times n}`,
        :math:`g_{curr} \in \mathbb{R}^{r_e}`.
    C, d
        Stacked inequality rows :math:`C_{curr} \in \mathbb{R}^{r_i \times n}`,
        :math:`d_{curr} \in \mathbb{R}^{r_i}`.
    eq_owner, in_owner
        For each row of ``E`` (``C``), the index in ``tasks`` of the task it comes from.
    """

    priority: int
    tasks: tuple[Task, ...]
    E: np.ndarray
    g: np.ndarray
    C: np.ndarray
    d: np.ndarray
    eq_owner: np.ndarray
    in_owner: np.ndarray

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the level's tasks."""
        return tuple(t.name for t in self.tasks)

    def describe(self) -> str:
        """Return a one-line summary of the level."""
        return f"priority {self.priority}: " + ", ".join(self.names)


def n_columns(tasks: Sequence[Task]) -> int:
    """Return the common column count of the stack; raise :class:`StackError` if it differs."""
    if len(tasks) == 0:
        raise StackError(
            "the task stack is empty", hint="pass at least one Task (e.g. Task.equality(...))"
        )
    for t in tasks:
        if not isinstance(t, Task):
            raise StackError(
                f"the stack holds a {type(t).__name__}, not a Task: {t!r}",
                hint="build tasks with Task.equality(...) or Task.inequality(...)",
            )
    n = tasks[0].n
    for t in tasks[1:]:
        if t.n != n:
            raise StackError(
                f"J of task {t.name!r} (priority {t.priority}) has {t.n} columns but J of "
                f"task {tasks[0].name!r} has {n}",
                task=t.name,
                level=t.priority,
                hint="every task must be written in the same unknowns (one column per joint)",
            )
    seen: dict[str, Task] = {}
    for t in tasks:
        if t.name in seen:
            raise StackError(
                f"two tasks are named {t.name!r} (priorities {seen[t.name].priority} and "
                f"{t.priority})",
                task=t.name,
                level=t.priority,
                hint="give every task a unique name",
            )
        seen[t.name] = t
    return n


def group_levels(tasks: Iterable[Task]) -> list[Level]:
    """Validate the stack and group it into levels, highest priority (smallest number) first."""
    tasks = list(tasks)
    n = n_columns(tasks)
    rows_of = {id(t): J for t, J in zip(tasks, solver_rows(tasks), strict=True)}
    levels = []
    for p in sorted({t.priority for t in tasks}):
        members = tuple(t for t in tasks if t.priority == p)
        eq = [(i, t) for i, t in enumerate(members) if t.is_equality]
        ineq = [(i, t) for i, t in enumerate(members) if not t.is_equality]

        def stack(items):
            if not items:
                return np.zeros((0, n)), np.zeros(0), np.zeros(0, dtype=int)
            return (
                np.vstack([rows_of[id(t)] for _, t in items]),
                np.concatenate([t.rhs for _, t in items]),
                np.concatenate([np.full(t.rows, i) for i, t in items]),
            )

        E, g, eq_owner = stack(eq)
        C, d, in_owner = stack(ineq)
        levels.append(Level(p, members, E, g, C, d, eq_owner, in_owner))
    return levels


def check_bounds(
    bounds: tuple[ArrayLike, ArrayLike] | None, n: int
) -> tuple[np.ndarray, np.ndarray] | None:
    r"""Validate a hard box :math:`l \le x \le u` and return it as two arrays of shape ``(n,)``.

    ``bounds`` is ``None`` or ``(lower, upper)``; each a scalar or an array of length ``n``;
    ``-inf``/``inf`` entries mean "no bound".
    """
    if bounds is None:
        return None
    if isinstance(bounds, (str, bytes, dict)) or not hasattr(bounds, "__len__"):
        raise StackError(
            f"bounds must be a pair (lower, upper), got {bounds!r}",
            hint="e.g. bounds=(-a_max, a_max)",
        )
    try:
        lower, upper = bounds
    except (TypeError, ValueError) as exc:
        raise StackError(
            "bounds must be a pair (lower, upper)", hint="e.g. bounds=(-a_max, a_max)"
        ) from exc
    out = []
    for label, v in (("lower", lower), ("upper", upper)):
        try:
            raw = np.asarray(v)
            real = None if np.iscomplexobj(raw) else np.array(raw, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise StackError(
                f"the {label} bound is not numeric: {v!r}",
                hint="give a number or an array of n numbers",
            ) from exc
        if real is None:  # raised here, not in the try: a StackError is a ValueError
            raise StackError(f"the {label} bound is complex", hint="bounds are real")
        v = real
        if v.size == 1:
            v = np.full(n, v[0])
        if v.size != n:
            raise StackError(
                f"the {label} bound has {v.size} entries but the tasks have {n} columns",
                hint="give one bound per unknown, or a scalar",
            )
        if np.any(np.isnan(v)):
            raise StackError(f"the {label} bound contains NaN", hint="use -inf/inf for no bound")
        out.append(v)
    lower, upper = out
    if np.any(lower > MAX_MAGNITUDE) or np.any(upper < -MAX_MAGNITUDE):
        raise StackError(
            f"a bound asks |x_i| >= {MAX_MAGNITUDE:.0e}, beyond what double precision can "
            "check (see tasks.MAX_MAGNITUDE)",
            hint="scale the unknowns, or use -inf/inf for no bound",
        )
    # a bound no admissible point reaches (|x_i| <= MAX_MAGNITUDE) is no bound
    lower = np.where(lower < -MAX_MAGNITUDE, -np.inf, lower)
    upper = np.where(upper > MAX_MAGNITUDE, np.inf, upper)
    if np.any(lower > upper):
        i = int(np.argmax(lower > upper))
        from .errors import InfeasibleError

        raise InfeasibleError(
            f"the hard bounds are infeasible: lower[{i}] = {lower[i]:g} > upper[{i}] = "
            f"{upper[i]:g}",
            hint="every lower bound must be <= its upper bound",
            problem=(lower, upper),
        )
    if np.any(lower == np.inf) or np.any(upper == -np.inf):
        raise StackError("a lower bound of +inf or an upper bound of -inf leaves no solution")
    return lower, upper
