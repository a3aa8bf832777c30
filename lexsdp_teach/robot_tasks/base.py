r"""The base of every robot task: from a :class:`~lexsdp_teach.state.State` to a :class:`Task`.

A *robot task* is an object that turns the robot's state into a
:class:`~lexsdp_teach.tasks.Task`, the row block :math:`J\ddot q = b` or :math:`J\ddot q \le b`
the solvers see. A subclass says only what is particular to it: the task value
:math:`\sigma(q)` (:meth:`RobotTask.value`), its Jacobian :math:`J = \partial\sigma/\partial q`
(:meth:`RobotTask.jacobian`), its time derivative :math:`\dot J` (:meth:`RobotTask.jacobian_dot`)
and, for an equality, the reference and the error (angle wrapping, SO(3) log). Everything else
is written once, here, in :meth:`RobotTask.build`:

Equality tasks: the CLIK law (61)
---------------------------------
With :math:`\dot\sigma = J\dot q`, :math:`\ddot\sigma = \dot J\dot q + J\ddot q` (59) and the
error :math:`e = \sigma_d - \sigma` (48), the error dynamics
:math:`\ddot e + K_D\dot e + K_P e = 0` (54), :math:`K_D = \Lambda_1 + \Lambda_2`,
:math:`K_P = \Lambda_1\Lambda_2` (57), give

.. math::

    J\ddot q = \ddot\sigma_d - \dot J\dot q + K_D(\dot\sigma_d - J\dot q) + K_P e. \qquad (61)

Inequality tasks: Gronwall twice
--------------------------------
For :math:`\sigma(q) \le 0`: :math:`\sigma \le 0` is kept if :math:`g = \dot\sigma +
\lambda_1\sigma \le 0` is kept, which is kept if :math:`\dot g + \lambda_2 g \le 0`, i.e.

.. math::

    J\ddot q \le -\dot J\dot q - (\lambda_1 + \lambda_2) J\dot q - \lambda_1\lambda_2\sigma .

Each application of Gronwall's inequality needs its start to hold: :math:`\sigma(0) \le 0` and
:math:`g(0) = \dot\sigma(0) + \lambda_1\sigma(0) \le 0`. The second is easy to miss: a robot
that starts outside the safety region but already moving towards it fast enough has
:math:`g(0) > 0`, and the rule then lets :math:`\sigma` become positive for a while.
:meth:`RobotTask.initial_condition` computes :math:`g(0)`; :func:`lexsdp_teach.sim.simulate`
reports every row where it is positive.

:math:`\dot J`
--------------
Analytic by default (from the State); the rows need only the drift :math:`\dot J\dot q`
(:meth:`RobotTask.drift`), which the tasks compute as a vector. With ``jdot="fd"`` the task
keeps its previous Jacobian and uses the finite difference (65),
:math:`\dot J_k \approx (J_k - J_{k-1})/\delta t` (:func:`lexsdp_teach.clik.jacobian_dot_fd`);
the first build after :meth:`RobotTask.reset`, which has no previous Jacobian, uses the
analytic one.

Columns
-------
``columns`` restricts which joints a task may *use*: the other columns of :math:`J` are set to
zero (the UAM split (100)-(102)). The right-hand side still uses the full :math:`J\dot q` and
:math:`\dot J\dot q`: they are the task's actual velocity and drift.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import ClassVar, NoReturn

import numpy as np
from numpy.typing import ArrayLike

from ..clik import gains_from_poles, jacobian_dot_fd
from ..errors import LexError, TaskError
from ..robots.base import Robot
from ..state import State
from ..tasks import MAX_MAGNITUDE, Kind, Task

__all__ = [
    "RobotTask",
    "build_all",
    "check_derivatives",
    "gains",
    "check_vector_of",
    "wrap_angle",
    "JDOT_MODES",
]

JDOT_MODES = ("analytic", "fd")

# Every Task field with a default, so that a task made without __post_init__ has them all;
# if Task ever gains a field without one, every task goes through the public constructor.
_TASK_DEFAULTS = {
    f.name: f.default for f in dataclasses.fields(Task) if f.default is not dataclasses.MISSING
}
_FLOAT = np.dtype(float)
_SQUARED_LIMIT = MAX_MAGNITUDE**2
_TRUSTED = {f.name for f in dataclasses.fields(Task)} <= (
    set(_TASK_DEFAULTS) | {"name", "J", "rhs", "kind", "priority", "weight"}
)


_KINDS = {"equality": Kind.EQUALITY, "inequality": Kind.INEQUALITY}


def _plain(name: str, J: np.ndarray, rhs: np.ndarray, priority: int, weight: float | None) -> bool:
    """True when :class:`Task` would accept these as they are, finiteness aside.

    Float arrays of shapes (r, n) and (r,) with r, n >= 1, a non-empty name, an integer
    priority >= 1 and a float weight in (0, inf) or None: what :meth:`Task.__post_init__`
    would otherwise check and convert.
    """
    return (
        _TRUSTED
        and type(J) is np.ndarray
        and type(rhs) is np.ndarray
        and J.dtype is _FLOAT
        and rhs.dtype is _FLOAT
        and J.ndim == 2
        and J.size > 0
        and rhs.shape == J.shape[:1]
        and type(name) is str
        and name != ""
        and type(priority) is int
        and priority >= 1
        and (weight is None or (type(weight) is float and 0.0 < weight < math.inf))
    )


# what a task's own methods raise on a frame, a joint index or a size that does not fit the robot
_OWN_ERRORS = (LexError, ValueError, IndexError, TypeError, ArithmeticError, NotImplementedError)


def _raise_naming(exc: Exception, name: str, robot: Robot) -> NoReturn:
    """Raise the error ``exc`` of robot task ``name``'s own methods as a TaskError naming it.

    Call it in the ``except`` clause. An error of the package that names a task, or is not
    about a task, is raised as it is.
    """
    if isinstance(exc, LexError):
        if exc.task is not None or not isinstance(exc, TaskError):
            raise exc
        raise TaskError(exc.message, task=name, hint=exc.hint) from exc
    if isinstance(exc, NotImplementedError):
        raise TaskError(str(exc), task=name) from exc
    raise TaskError(
        f"its methods raised {type(exc).__name__}: {exc}",
        task=name,
        hint=f"check the task's frames, joints and sizes against {robot.name} (n = {robot.n})",
    ) from exc


def _tasks_of(
    tasks: Sequence[RobotTask],
    rows: list[tuple[np.ndarray, np.ndarray]],
    priorities: Sequence[int],
    n: int,
) -> list[Task]:
    r"""The :class:`Task` of each robot task's rows :math:`(J, b)`, without re-validating them.

    :meth:`Task.__post_init__` checks arbitrary user input (types, shapes, NaN, signs) and
    costs more than building the rows of most robot tasks. What it would accept here is known
    from a few cheap tests (:func:`_plain` on every block, then the sums of the squares of all
    the rows and of all the right-hand sides: no NaN or inf anywhere, no entry beyond
    :data:`~lexsdp_teach.tasks.MAX_MAGNITUDE`). Then every :math:`J` is copied into one
    read-only array of all the rows and :math:`b` into another, and each Task holds its block
    of them, as a task made by the constructor holds read-only copies. When a test fails every
    task goes through the public constructor, so the errors (naming the task) and the ``+inf``
    rows it accepts are exactly its own.
    """
    plain = all(
        _plain(task.name, J, rhs, priority, task.weight) and J.shape[1] == n and task.kind in _KINDS
        for task, priority, (J, rhs) in zip(tasks, priorities, rows, strict=True)
    )
    if plain and rows:
        J_all = np.concatenate([J for J, _ in rows])
        rhs_all = np.concatenate([rhs for _, rhs in rows])
        # sums of squares within MAX_MAGNITUDE**2: no NaN, no inf, no entry beyond the limit
        J_flat = J_all.reshape(-1)
        if J_flat @ J_flat <= _SQUARED_LIMIT and rhs_all @ rhs_all <= _SQUARED_LIMIT:
            J_all.setflags(write=False)
            rhs_all.setflags(write=False)
            built, start = [], 0
            for task, priority, (J, _) in zip(tasks, priorities, rows, strict=True):
                end = start + J.shape[0]
                built.append(object.__new__(Task))
                # a frozen dataclass refuses setattr, not its __dict__
                built[-1].__dict__.update(
                    _TASK_DEFAULTS,
                    name=task.name,
                    J=J_all[start:end],
                    rhs=rhs_all[start:end],
                    kind=_KINDS[task.kind],
                    priority=priority,
                    weight=task.weight,
                )
                start = end
            return built
    return [
        Task(task.name, J, rhs, _KINDS.get(task.kind, task.kind), priority, task.weight)
        for task, priority, (J, rhs) in zip(tasks, priorities, rows, strict=True)
    ]


def build_all(
    tasks: Sequence[RobotTask],
    state: State,
    t: float = 0.0,
    priorities: Sequence[int] | None = None,
    *,
    dt: float | None = None,
) -> list[Task]:
    r"""Build several robot tasks on one State: ``[task.build(state, t, ...) for task in tasks]``.

    The same :class:`Task` objects, with their rows checked and copied once for all the tasks
    (:func:`_tasks_of`) instead of task by task. A task with a :meth:`~RobotTask.build` of its
    own (a subclass's, or one set on the object, say to change its weight with its priority)
    makes every task be built by its ``build``.

    Parameters
    ----------
    tasks : sequence of RobotTask
    state : State
    t : float
        Time (s).
    priorities : sequence of int, optional
        Each task's priority (default 1).
    dt : float, optional
        Sampling time, for ``jdot="fd"``.

    Returns
    -------
    list of Task
        In the order of ``tasks``.
    """
    if priorities is None:
        priorities = [1] * len(tasks)
    if any(type(task).build is not _BUILD or "build" in task.__dict__ for task in tasks):
        return [
            task.build(state, t, priority=priority, dt=dt)
            for task, priority in zip(tasks, priorities, strict=True)
        ]
    rows = [task._block(state, t, dt) for task in tasks]
    return _tasks_of(tasks, rows, priorities, state.robot.n)


def check_derivatives(
    task: RobotTask,
    state: State,
    *,
    step: float = 1e-6,
    rtol: float = 1e-5,
    atol: float = 1e-5,
) -> dict[str, float]:
    r"""Check a robot task's Jacobian, :math:`\dot J` and drift against finite differences.

    The three identities the rows of every task rest on, at ``state`` :math:`(q, \dot q)`, each
    against central differences with step :math:`h`:

    * :math:`J = \partial\sigma/\partial q`: column :math:`j` of :meth:`RobotTask.jacobian`
      against :math:`(\sigma(q + h e_j) - \sigma(q - h e_j)) / 2h` of :meth:`RobotTask.value`,
      on the rows :meth:`RobotTask.value_rows` names (differences wrapped to
      :math:`(-\pi, \pi]`, so that an angle crossing :math:`\pm\pi` does not count);
    * :math:`\dot J = \frac{d}{dt}J`: :meth:`RobotTask.jacobian_dot` against
      :math:`(J(q + h\dot q) - J(q - h\dot q)) / 2h`;
    * :math:`\dot J\dot q`: :meth:`RobotTask.drift` against ``jacobian_dot(state) @ qd``.

    A mistake in any of them makes the CLIK law (61) or the Gronwall rule drive the wrong
    quantity, without any error. Use it on a task of your own, at a few random states.

    Parameters
    ----------
    task : RobotTask
    state : State
        Where to check; the differences use new States at :math:`q \pm h e_j`,
        :math:`q \pm h\dot q` with the same :math:`\dot q`.
    step : float
        :math:`h`.
    rtol, atol : float
        An entry fails when it is off by more than ``atol + rtol * |finite difference|``.

    Returns
    -------
    dict
        ``"jacobian"``, ``"jacobian_dot"``, ``"drift"``: the largest error of each check, NaN
        where it does not apply (no rows named by ``value_rows``, no analytic
        :math:`\dot J`).

    Raises
    ------
    TaskError
        Naming the task, the check, the row and the joint of the worst entry. At a state where
        :math:`\sigma` has a kink (a closest point moving from a segment's end to its
        inside, an angle at a singularity) a difference is expected: try another state.
    """
    robot, q, qd = state.robot, state.q, state.qd
    J = np.asarray(task.jacobian(state), dtype=float)
    errors = {"jacobian": math.nan, "jacobian_dot": math.nan, "drift": math.nan}

    def compare(check: str, computed: np.ndarray, reference: np.ndarray, source: str) -> float:
        if computed.shape != reference.shape:
            raise TaskError(
                f"{check}: shape {computed.shape}, but {source} has {reference.shape}",
                task=task.name,
            )
        gap = np.abs(computed - reference)
        excess = np.where(np.isfinite(gap), gap - (atol + rtol * np.abs(reference)), np.inf)
        worst = np.unravel_index(int(np.argmax(excess)), excess.shape)
        if excess[worst] > 0:
            where = f"row {worst[0]}" + (f", joint {worst[1]}" if len(worst) == 2 else "")
            raise TaskError(
                f"{check}: {computed[worst]:.6g} at {where}, but {source} gives "
                f"{reference[worst]:.6g} (off by {gap[worst]:.3g})",
                task=task.name,
                hint="drift() must be jacobian_dot() @ qd"
                if source == "J-dot qd"
                else "a kink of the task at this state (try another) or a mistake in the formula",
            )
        return float(gap.max(initial=0.0))

    rows = task.value_rows(J.shape[0])
    if rows.size:
        size = np.asarray(task.value(state)).size
        if size != J.shape[0]:
            raise TaskError(
                f"value() has {size} entries but J has {J.shape[0]} rows", task=task.name
            )
        columns = []
        for e in np.eye(robot.n):
            plus = np.asarray(task.value(State(robot, q + step * e, qd)), dtype=float)
            minus = np.asarray(task.value(State(robot, q - step * e, qd)), dtype=float)
            difference = np.remainder(plus - minus + np.pi, 2.0 * np.pi) - np.pi
            columns.append(difference.reshape(-1)[rows] / (2.0 * step))
        errors["jacobian"] = compare(
            "J against the value", J[rows], np.array(columns).T, "the finite difference"
        )
    try:
        J_dot = np.asarray(task.jacobian_dot(state), dtype=float)
    except NotImplementedError:
        return errors
    plus = np.asarray(task.jacobian(State(robot, q + step * qd, qd)), dtype=float)
    minus = np.asarray(task.jacobian(State(robot, q - step * qd, qd)), dtype=float)
    errors["jacobian_dot"] = compare(
        "J-dot against J along qd", J_dot, (plus - minus) / (2.0 * step), "the finite difference"
    )
    drift = np.asarray(task.drift(state), dtype=float)
    errors["drift"] = compare("the drift", drift, J_dot @ qd, "J-dot qd")
    return errors


def wrap_angle(angle: ArrayLike) -> np.ndarray | float:
    r"""Wrap angles to :math:`(-\pi, \pi]`; works on scalars and arrays."""
    if isinstance(angle, float):  # the same floor modulo as numpy's, on one number
        wrapped = (float(angle) + math.pi) % (2.0 * math.pi) - math.pi
        return math.pi if wrapped == -math.pi else wrapped
    wrapped = np.mod(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    wrapped = np.where(wrapped == -np.pi, np.pi, wrapped)
    return wrapped if wrapped.ndim else float(wrapped)


def gains(
    poles: Sequence, rows: int = 1, *, name: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    r"""CLIK gains from two poles per row, (57).

    :math:`K_D = \lambda_1 + \lambda_2`, :math:`K_P = \lambda_1\lambda_2`.

    Parameters
    ----------
    poles : (float or array_like, float or array_like)
        :math:`(\lambda_1, \lambda_2)`, each positive, scalar or one per row (the closed-loop
        poles are :math:`-\lambda_1, -\lambda_2`).
    rows : int
        Task dimension :math:`r`.
    name : str, optional
        Task name for error messages.

    Returns
    -------
    k_d, k_p : ndarray, shape (rows,)
        Diagonals of :math:`K_D` and :math:`K_P`.
    """
    try:
        lambda_1, lambda_2 = poles
    except (TypeError, ValueError) as exc:
        raise TaskError(
            f"poles must be a pair (lambda_1, lambda_2), got {poles!r}",
            task=name,
            hint="e.g. poles=(2.5, 2.5) for a double pole at -2.5",
        ) from exc
    try:
        k_d, k_p = gains_from_poles(lambda_1, lambda_2)
    except TaskError as exc:  # the same error, naming the task, with its own hint once
        raise TaskError(exc.message, task=name, level=exc.level, hint=exc.hint) from exc
    k_d = np.diag(k_d) if np.ndim(k_d) == 2 else np.asarray(k_d, dtype=float)
    k_p = np.diag(k_p) if np.ndim(k_p) == 2 else np.asarray(k_p, dtype=float)
    try:
        return (
            np.broadcast_to(k_d, (rows,)).astype(float),
            np.broadcast_to(k_p, (rows,)).astype(float),
        )
    except ValueError as exc:
        raise TaskError(
            f"poles give {k_d.size} gains but the task has {rows} rows",
            task=name,
            hint="give scalar poles or one pole per task row",
        ) from exc


def check_vector_of(value: ArrayLike | None, size: int, what: str, name: str) -> np.ndarray:
    """``size`` finite numbers (``None`` means zeros), or a :class:`TaskError` naming the task."""
    if value is None:
        return np.zeros(size)
    try:
        array = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{what} is not numeric: {value!r}", task=name) from exc
    if array.size != size:
        raise TaskError(f"{what} must have {size} entries, got {array.size}", task=name)
    if not np.all(np.isfinite(array)):
        raise TaskError(f"{what} contains NaN or inf: {array}", task=name)
    return array


class RobotTask:
    r"""A task of the robot: value, Jacobian and :math:`\dot J` from a State; :meth:`build`.

    Parameters
    ----------
    name : str
        The task's name: the name of the built :class:`Task`, of its row in a priority table
        and in the record of a simulation.
    poles : (float, float), optional
        :math:`(\lambda_1, \lambda_2)` of (61) or of the Gronwall rule; scalars or one per row.
        Tasks that set their right-hand side otherwise (acceleration tasks, velocity limits)
        take no poles.
    columns : sequence of int or bool mask, optional
        Joints the task may use (the other columns of :math:`J` are zero).
    weight : float, optional
        Weight of the built :class:`Task` in the weighted QP (36).
    jdot : {"analytic", "fd"}
        :math:`\dot J` analytic, or by the finite difference (65) of successive Jacobians.

    Notes
    -----
    Subclasses implement :meth:`value`, :meth:`jacobian`, :meth:`jacobian_dot` (and may give
    :meth:`drift`, :math:`\dot J\dot q`, directly) and, for
    equalities, :meth:`reference` (and :meth:`error` where :math:`\sigma_d - \sigma` is not the
    right error). They may add entries to the record with :meth:`describe`. A task whose rows
    are not a value's second derivative overrides :meth:`right_hand_side` instead, and then
    needs only :meth:`jacobian`. A task whose Jacobian does not depend on the state sets
    ``constant_jacobian = True``: its :math:`\dot J\dot q` is zero and is not computed.
    :func:`check_derivatives` checks a subclass's :math:`J`, :math:`\dot J` and drift.
    """

    kind: ClassVar[str] = "equality"
    #: True where J does not depend on the state (J-dot = 0, no drift term in the rows)
    constant_jacobian: ClassVar[bool] = False

    def __init__(
        self,
        name: str,
        *,
        poles: Sequence | None = None,
        columns: ArrayLike | None = None,
        weight: float | None = None,
        jdot: str = "analytic",
    ) -> None:
        if not isinstance(name, str) or not name:
            raise TaskError(f"a robot task needs a non-empty name, got {name!r}")
        self.name = name
        self.poles = poles
        if poles is not None:  # fail here, at construction, on bad poles
            try:  # either pole may be the one given per row
                rows = max((np.size(pole) for pole in poles), default=1)
            except (TypeError, ValueError):
                rows = 1  # not a pair of poles: gains() says so
            gains(poles, max(rows, 1), name=name)
        self.columns = columns
        self.weight = weight
        self.jdot = jdot
        self._gain_rows = -1
        self.reset()

    # ------------------------------------------------------------------ configuration
    @property
    def jdot(self) -> str:
        r""":math:`\dot J` mode, ``"analytic"`` or ``"fd"`` (65)."""
        return self._jdot

    @jdot.setter
    def jdot(self, mode: str) -> None:
        if mode not in JDOT_MODES:
            raise TaskError(f"jdot must be one of {JDOT_MODES}, got {mode!r}", task=self.name)
        self._jdot = mode

    @property
    def columns(self) -> np.ndarray | None:
        """Joints the task may use (indices or a bool mask), ``None`` for all."""
        return self._columns

    @columns.setter
    def columns(self, columns: ArrayLike | None) -> None:
        self._columns = None if columns is None else np.asarray(columns)
        self._mask = None

    def _column_mask(self, n: int) -> np.ndarray | None:
        if self._columns is None:
            return None
        if self._mask is None or self._mask.size != n:
            columns = self._columns
            if columns.dtype == bool:
                if columns.size != n:
                    raise TaskError(
                        f"columns mask has {columns.size} entries, expected {n}", task=self.name
                    )
                mask = columns.reshape(-1).copy()
            else:
                mask = np.zeros(n, dtype=bool)
                try:
                    mask[columns.astype(int).reshape(-1)] = True
                except IndexError as exc:
                    raise TaskError(
                        f"columns {columns.tolist()} are not all joint indices in [0, {n - 1}]",
                        task=self.name,
                    ) from exc
            self._mask = mask
        return self._mask

    def reset(self) -> None:
        """Forget the finite-difference memory and the last record (before a new run)."""
        self._previous_jacobian: np.ndarray | None = None
        self._finite_difference: tuple = (None, None)
        self._info: dict = {}
        self._described: tuple | None = None

    def prepare(self, times: Sequence[float]) -> None:
        """Receive the times of a run's steps before it starts (called after :meth:`reset`).

        A task may compute there, at once, what depends on time alone (the samples of a
        moving reference); this one has nothing to prepare.
        """

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, kind={self.kind!r})"

    # ------------------------------------------------------------------ what subclasses give
    def value(self, state: State) -> np.ndarray:
        r"""Task value :math:`\sigma(q)`, shape (r,)."""
        raise NotImplementedError(
            f"{type(self).__name__} gives no value(): write one, or override right_hand_side "
            "for rows that are not the second derivative of a value"
        )

    def jacobian(self, state: State) -> np.ndarray:
        r"""Task Jacobian :math:`J = \partial\sigma/\partial q`, shape (r, n)."""
        raise NotImplementedError(f"{type(self).__name__} gives no jacobian()")

    def jacobian_dot(self, state: State) -> np.ndarray:
        r"""Analytic :math:`\dot J(q, \dot q)`, shape (r, n) (needed unless ``jdot="fd"``)."""
        raise NotImplementedError(
            f"{type(self).__name__} gives no analytic J-dot; use jdot='fd' or override jacobian_dot"
        )

    def drift(self, state: State) -> np.ndarray:
        r"""Analytic drift :math:`\dot J\dot q`, shape (r,), the term of (59) the rows move right.

        ``jacobian_dot(state) @ state.qd`` by default; subclasses compute the vector directly
        (from :meth:`State.drift`), which is cheaper than the matrix.
        """
        return self.jacobian_dot(state) @ state.qd

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""Reference :math:`(\sigma_d, \dot\sigma_d, \ddot\sigma_d)` at time ``t`` (equalities)."""
        raise NotImplementedError(
            f"{type(self).__name__} is an equality task and gives no reference(t)"
        )

    def error(self, state: State, t: float, sigma: np.ndarray, sigma_d: np.ndarray) -> np.ndarray:
        r"""Task error :math:`e = \sigma_d - \sigma` (48); override to wrap angles."""
        return sigma_d - sigma

    def describe(self, state: State, sigma: np.ndarray) -> dict:
        """Extra entries for the record (distances, angles); none by default."""
        return {}

    def value_rows(self, rows: int) -> np.ndarray:
        r"""Rows whose Jacobian is :math:`\partial\sigma/\partial q`, for :func:`check_derivatives`.

        Every row when the rows are the second derivative of :meth:`value` (the base
        :meth:`right_hand_side`: law (61) or the Gronwall rule); none for a task that sets its
        right-hand side otherwise (velocity limits, accelerations). A subclass whose value is
        only recorded on some rows (the SO(3) orientation rows) says which are left.
        """
        if type(self).right_hand_side is RobotTask.right_hand_side:
            return np.arange(rows)
        return np.arange(0)

    # ------------------------------------------------------------------ written once
    def gains(self, rows: int) -> tuple[np.ndarray, np.ndarray]:
        r"""Diagonals of :math:`K_D = \Lambda_1 + \Lambda_2`, :math:`K_P = \Lambda_1\Lambda_2`."""
        if self._gain_rows != rows:
            if self.poles is None:
                raise TaskError("this task has no poles", task=self.name)
            self._k_d, self._k_p = gains(self.poles, rows, name=self.name)
            self._gain_rows = rows
        return self._k_d, self._k_p

    def drift_jacobian(self, state: State, J: np.ndarray) -> np.ndarray:
        r""":math:`\dot J` for the right-hand side: analytic, or (65) from the previous build."""
        previous, dt = self._finite_difference
        if self._jdot == "fd" and previous is not None:
            if dt is None:
                raise TaskError(
                    "the finite-difference J-dot (65) needs the sampling time",
                    task=self.name,
                    hint="pass dt= to build()",
                )
            if previous.shape != J.shape:
                raise TaskError(
                    f"the Jacobian changed shape from {previous.shape} to "
                    f"{J.shape} between two steps",
                    task=self.name,
                    hint="call reset() when the task changes",
                )
            return jacobian_dot_fd(J, previous, dt)
        return self.jacobian_dot(state)

    def right_hand_side(self, state: State, t: float, J: np.ndarray) -> np.ndarray:
        r"""Right-hand side :math:`b`: law (61) for an equality, Gronwall twice otherwise.

        Also records ``"value"`` (:math:`\sigma`) and, for an equality, ``"error"`` (and
        keeps what :meth:`describe` needs, for :meth:`info`).
        Subclasses whose rows are not a task value's second derivative (velocity limits,
        acceleration tasks) override it.
        """
        qd = state.qd
        sigma = self.value(state)
        k_d, k_p = self.gains(sigma.size)
        velocity = J @ qd
        if self.constant_jacobian:
            drift = 0.0
        elif self._jdot == "fd" and self._finite_difference[0] is not None:
            drift = self.drift_jacobian(state, J) @ qd
        else:
            drift = self.drift(state)
        if self.kind == "equality":
            sigma_d, sigma_d_dot, sigma_d_ddot = self.reference(t)
            error = self.error(state, t, sigma, sigma_d)
            rhs = sigma_d_ddot - drift + k_d * (sigma_d_dot - velocity) + k_p * error
            self._info = {"value": sigma, "error": error}
        else:
            rhs = -drift - k_d * velocity - k_p * sigma
            self._info = {"value": sigma}
        self._described = (state, sigma)  # describe() runs when info() is asked for
        return rhs

    def initial_condition(self, state: State) -> np.ndarray:
        r"""Gronwall start :math:`g(0) = \dot\sigma(0) + \lambda_1\sigma(0)` per row (r,).

        The inequality rule keeps :math:`\sigma \le 0` only if :math:`g(0) \le 0` (and
        :math:`\sigma(0) \le 0`); positive entries are rows that may be violated for a while.
        """
        if self.kind != "inequality" or self.poles is None:
            raise TaskError(
                "the Gronwall initial condition is for inequality tasks with poles", task=self.name
            )
        sigma = self.value(state)
        lambda_1 = np.broadcast_to(np.asarray(self.poles[0], dtype=float), sigma.shape)
        return self.jacobian(state) @ state.qd + lambda_1 * sigma

    def build(
        self, state: State, t: float = 0.0, *, priority: int = 1, dt: float | None = None
    ) -> Task:
        r"""The :class:`Task` of this robot task at ``state`` and time ``t``.

        Parameters
        ----------
        state : State
            The robot's state.
        t : float
            Time (s), for time-varying references.
        priority : int
            Priority of the built task (1 = highest).
        dt : float, optional
            Sampling time, needed by ``jdot="fd"``.

        Returns
        -------
        Task
            ``Task(name, J, rhs, kind, priority, weight)`` with J of shape (r, n).
        """
        return _tasks_of([self], [self._block(state, t, dt)], [priority], state.robot.n)[0]

    def _block(self, state: State, t: float, dt: float | None) -> tuple[np.ndarray, np.ndarray]:
        r"""The rows :math:`(J, b)` of :meth:`build`, before they become a :class:`Task`.

        An error from the task's own methods (numpy's, on a frame, a joint index or a size that
        does not fit the robot) comes out as a :class:`TaskError` naming the task.
        """
        try:
            J = self.jacobian(state)
            self._finite_difference = (self._previous_jacobian, dt)
            self._previous_jacobian = J
            self._info, self._described = {}, None
            rhs = self.right_hand_side(state, t, J)
        except _OWN_ERRORS as exc:
            _raise_naming(exc, self.name, state.robot)
        if self._columns is not None:
            J = np.where(self._column_mask(state.robot.n), J, 0.0)
        return J, rhs

    def info(self) -> dict:
        """What the last :meth:`build` recorded: ``"value"``, ``"error"`` and the task's own.

        The task's own entries (:meth:`describe`: distances, angles) are worked out on the first
        call after a build: they are for the record, and a loop that does not ask pays nothing.
        """
        if self._described is not None:
            state, sigma = self._described
            self._described = None
            for key, value in self.describe(state, sigma).items():
                # what the build itself recorded (a subclass's own entries) stays
                self._info.setdefault(key, value)
        return dict(self._info)


_BUILD = RobotTask.build
