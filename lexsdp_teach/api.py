r"""One entry point, :func:`solve`, for the four methods of the course."""

from __future__ import annotations

import dataclasses
import functools
import inspect
import time
from collections import OrderedDict
from collections.abc import Iterable
from typing import Any

import numpy as np
import scipy.optimize
from numpy.typing import ArrayLike

from .backends import BackendResult, available_backends, default_backend, get_backend
from .certify import FEAS_RTOL, certify_level
from .errors import InfeasibleError, MethodError, SolverError, StackError, TaskError
from .hierarchy import active_set_of, solve_in_one_pass
from .linalg import constrained_lstsq, row_norms
from .lmi import build_level_sdp
from .methods.cascade import (
    LOCK_TOL,
    LevelSolver,
    far_rows,
    polish_level,
    run_cascade,
    stack_scale,
)
from .methods.lexqp import build_level_qp
from .methods.ls import solve_ls
from .methods.wqp import build_wqp, far_hard_rows
from .problems import LevelProblem, QPData, SDPData
from .solution import Solution, level_results
from .tasks import (
    MAX_MAGNITUDE,
    Level,
    Task,
    check_bounds,
    group_levels,
    row_layout,
    solver_rows,
)

__all__ = ["METHODS", "Stack", "choose_eliminate", "solve", "solve_qp", "solve_sdp"]

METHODS = ("ls", "wqp", "lexqp", "lexsdp")


def _check_positive(name: str, value, *, zero_ok: bool = False) -> None:
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)
    ok = ok and np.isfinite(value) and (value >= 0 if zero_ok else value > 0)
    if not ok:
        raise MethodError(
            f"{name} must be a {'non-negative' if zero_ok else 'positive'} finite "
            f"number, got {value!r}"
        )


def _level_solver(
    backend: str, method: str, solver_options: dict | None, single_cone: bool | None
) -> LevelSolver:
    """One backend as a level solver of the cascade: build the level's QP or SDP, solve it."""
    module = get_backend(backend, method)
    module.check_options(solver_options)
    build, run = (
        (build_level_qp, module.solve_qp)
        if method == "lexqp"
        else (build_level_sdp, module.solve_sdp)
    )
    extra = {"solver_options": solver_options}
    if single_cone is not None:
        extra["single_cone"] = single_cone

    def solver(problem: LevelProblem):
        res = run(build(problem), **extra)
        y = None if res.y is None else res.y[: problem.k]
        return y, res.status, res.raw_status

    return solver


def _fallbacks(method: str, backend: str) -> list[tuple[str, str]]:
    """(method, backend) retried, with default options, when a level's point is not certified.

    The same level problem, handed to another solver or in the other form (an SDP level is
    also a QP): what a production solver does before giving up.
    """
    order = [("lexqp", "clarabel"), ("lexqp", "cvxpy")]
    if method == "lexsdp":
        order = [("lexsdp", "clarabel"), *order]
    return [(m, b) for m, b in order if (m, b) != (method, backend) and _installed().get(b, False)]


@functools.cache
def _installed() -> dict[str, bool]:
    return available_backends()


def _lazy_solver(backend: str, method: str) -> LevelSolver:
    """A fallback level solver, imported and built only if a level needs it."""
    built: list[LevelSolver] = []

    def solver(problem: LevelProblem):
        if not built:
            built.append(_level_solver(backend, method, None, None))
        return built[0](problem)

    return solver


def _cascade(
    levels,
    n,
    bounds,
    method,
    backend,
    *,
    slack_weight=1.0,
    tol=LOCK_TOL,
    eliminate=None,
    polish=True,
    keep_problems=False,
    solver_options=None,
    single_cone=None,
    shortcut=None,
    one_pass=True,
) -> Solution:
    t_start = time.perf_counter()
    _check_positive("slack_weight", slack_weight)
    _check_positive("tol", tol, zero_ok=True)
    if solver_options is not None and not isinstance(solver_options, dict):
        raise MethodError(f"solver_options must be a dict, got {type(solver_options).__name__}")
    if single_cone is not None and (backend != "clarabel" or method != "lexsdp"):
        raise MethodError("single_cone= applies to method='lexsdp' with backend='clarabel'")
    if eliminate is None:
        eliminate = choose_eliminate(levels, n, backend)
    if backend == "daqp":  # one call for the whole stack; its point is certified level by level
        hierarchy = get_backend("daqp", method).solve_hierarchy(
            levels, n, bounds, slack_weight=slack_weight, solver_options=solver_options
        )
        solvers = [("daqp (hierarchy)", _at_point(hierarchy.x))] if hierarchy.ok else []
        if hierarchy.ok and one_pass and polish and not keep_problems:
            sol = solve_in_one_pass(
                levels,
                n,
                bounds,
                hierarchy.x,
                method,
                backend,
                slack_weight,
                tol,
                f"daqp (hierarchy): {hierarchy.raw_status}",
                t_start,
            )
            if sol is not None:
                sol.info.update(
                    hierarchy.info,
                    exitflag=hierarchy.flag,
                    daqp_status=hierarchy.raw_status,
                    eliminate=eliminate,
                    fallback_levels=[],
                )
                return sol
    else:
        solvers = [
            (f"{backend} ({method})", _level_solver(backend, method, solver_options, single_cone))
        ]
    solvers += [(f"{b} ({m})", _lazy_solver(b, m)) for m, b in _fallbacks(method, backend)]
    if polish:  # its point is only where the polish starts
        solvers.append(("linearised (highs)", linearised_level))
    if shortcut is None:  # DAQP's point, where there is one, is tried before the exact try;
        # polish=False asks for the solver's own point
        daqp_point = backend == "daqp" and hierarchy.ok
        shortcut = False if not polish else "fallback" if daqp_point else True
    sol = run_cascade(
        levels,
        n,
        bounds,
        solvers,
        method=method,
        backend=backend,
        eliminate=eliminate,
        slack_weight=slack_weight,
        tol=tol,
        polish=polish,
        keep_problems=keep_problems,
        shortcut=shortcut,
    )
    sol.info["eliminate"] = eliminate
    if backend == "daqp":
        sol.info.update(hierarchy.info, exitflag=hierarchy.flag, daqp_status=hierarchy.raw_status)
    first = solvers[0][0] if solvers else ""
    retried = [
        lv.priority
        for lv in sol.levels
        if lv.attempts
        and lv.status not in ("analytic", "determined")
        and not lv.attempts[-1].startswith(first)
    ]
    sol.info["fallback_levels"] = retried
    return sol


def linearised_level(problem: LevelProblem) -> tuple[np.ndarray | None, str, str]:
    r"""The level's cost to first order, minimised over its hard rows: where the polish starts.

    A target far beyond what the hard rows allow (a residual of 1e20 against a box of 1) makes
    the level cost its linear part :math:`\nabla f(0)^\top z` to every digit: the
    interior-point solvers, whose residual variables are then of 1e20, call such a level
    infeasible. The linear program :math:`\min \nabla f(0)^\top z` over the hard rows and the
    locks, solved by HiGHS's simplex (``scipy.optimize.linprog``), ends on a vertex; the level's
    rows are then solved on the hard rows that its linear part presses on
    (:data:`LINEARISED_PRESSED`), the cascade's polish
    (:func:`~lexsdp_teach.methods.cascade.polish_level`) solves the KKT system on the active
    set read off that point, and the certificate decides, as for any solver.

    Returns ``(z, status, raw status)``: status ``"skipped"`` where the cost has no linear part
    or the program is unbounded (nothing to add to the attempts), ``"failed"`` where HiGHS
    fails.
    """
    rho = problem.slack_weight
    grad = -2.0 * problem.A.T @ problem.b
    if problem.C.shape[0]:
        grad = grad + 2.0 * rho * problem.C.T @ np.maximum(-problem.d, 0.0)
    size = float(np.max(np.abs(grad), initial=0.0))
    if not size > 0.0:  # a cost with no linear part: nothing for this solver to add
        return None, "skipped", "no linear term"
    finite = np.isfinite(problem.d_hard)
    res = scipy.optimize.linprog(
        grad / size,
        A_ub=problem.C_hard[finite] if finite.any() else None,
        b_ub=problem.d_hard[finite] if finite.any() else None,
        A_eq=problem.E_lock if problem.E_lock.shape[0] else None,
        b_eq=problem.g_lock if problem.E_lock.shape[0] else None,
        bounds=(None, None),
        method="highs-ds",
    )
    if res.status == 3:  # unbounded: the hard rows leave the target within reach somewhere
        return None, "skipped", "unbounded"
    if res.status != 0 or res.x is None:
        return None, "failed", f"linearised: {res.message}"
    # The vertex also sits on rows the linear part hardly presses on (their multipliers a
    # millionth of the largest): hold only the others, and solve the level's rows on them
    pressed = np.zeros(finite.size, dtype=bool)
    if finite.any():
        marginals = np.abs(res.ineqlin.marginals)
        pressed[finite] = marginals > LINEARISED_PRESSED * float(np.max(marginals, initial=0.0))
    z, _ = constrained_lstsq(
        problem.A,
        problem.b,
        np.vstack([problem.C_hard[pressed], problem.E_lock]),
        np.concatenate([problem.d_hard[pressed], problem.g_lock]),
        np.asarray(res.x, dtype=float),
    )
    return z, "inaccurate", "linearised: the hard rows its linear part presses on"


LINEARISED_PRESSED = 1e-6
"""A hard row :func:`linearised_level` holds has a multiplier above this share of the largest.

The linear part of a far target's cost presses the point onto a vertex; rows it presses on by
less than a millionth are where the level's other rows, not the target, decide."""


def _at_point(x: np.ndarray) -> LevelSolver:
    """A level solver that answers with a given point (a one-call hierarchical solver's)."""

    def solver(problem: LevelProblem):
        return problem.N.T @ (x - problem.x0), "exact", "hierarchy point"

    return solver


def choose_eliminate(levels: list[Level], n: int, backend: str | None = "clarabel") -> bool:
    r"""Return the default of ``eliminate``: null-space elimination unless the stack is large.

    Eliminating the locked rows makes every level problem smaller but dense (:math:`E N`);
    keeping them as constraints keeps the task rows' sparsity (joint-limit rows are
    :math:`\pm e_j`), which Clarabel's sparse factorisation exploits. Measured on the benchmark
    stacks (``benchmarks/bench_step.py``): elimination is faster up to about 30 unknowns,
    constraints are 3-5x faster at 100. Rule: ``eliminate=False`` when the backend is Clarabel,
    :math:`n \ge 50` and at least half of the stack's entries are zero; else ``True`` (SDPA
    stops with ``noINFO`` on level problems with many equality constraints, and the other
    backends gain nothing).

    Parameters
    ----------
    levels
        The grouped stack.
    n
        Number of unknowns.
    backend
        The backend that will solve the levels.

    Returns
    -------
    bool
    """
    if backend != "clarabel" or n < 50:
        return True
    total = sum(lv.E.size + lv.C.size for lv in levels)
    zeros = sum(int(np.count_nonzero(lv.E == 0) + np.count_nonzero(lv.C == 0)) for lv in levels)
    return not (total and zeros >= 0.5 * total)


def _wqp(levels, n, bounds, method, backend, *, weight_ratio=100.0, solver_options=None):
    _check_positive("weight_ratio", weight_ratio)
    module = get_backend(backend, method)
    module.check_options(solver_options)
    t0 = time.perf_counter()
    qp, weights = build_wqp(levels, n, bounds, weight_ratio=weight_ratio)
    far = far_hard_rows(levels, qp)  # "no bound" as a huge number: out, checked at the answer
    problem = _wqp_problem(levels, n, qp)
    found = None
    for _ in range(3):
        solved = qp if not far.any() else dataclasses.replace(qp, C=qp.C[~far], d=qp.d[~far])
        res = module.solve_qp(solved, solver_options=solver_options)
        if not (res.ok and np.all(np.isfinite(res.y))):
            # a target far beyond the hard rows: the QP is its linear part (see linearised_level)
            z, _, _ = linearised_level(problem)
            found = None if z is None else polish_level(problem, z, guessed=True)
            if found is None or not found.certificate.ok:
                _explain_wqp_failure(levels, n, bounds, res, backend, qp)
            break
        reached = far & (qp.C @ res.y[:n] - qp.d >= 0)
        if not reached.any():
            break
        far &= ~reached
    if found is not None:
        x, cert, status = found.z, found.certificate, "analytic"
    else:
        x, cert = _certified_wqp_point(problem, qp, res)
        status = res.status
    results = level_results(levels, x, 1.0)
    for r in results:
        r.status, r.certificate = status, cert
    return Solution(
        x=x,
        levels=results,
        method="wqp",
        backend=backend,
        solve_time=time.perf_counter() - t0,
        info={"weights": weights, "qp": qp},
    )


def _wqp_problem(levels, n, qp: QPData) -> LevelProblem:
    """The weighted QP as one level problem: its rows, every inequality task and the box hard."""
    return LevelProblem(
        priority=levels[0].priority,
        task_names=tuple(t.name for lv in levels for t in lv.tasks),
        A=qp.L,
        b=qp.m,
        C=np.zeros((0, n)),
        d=np.zeros(0),
        C_hard=qp.C,
        d_hard=qp.d,
        E_lock=np.zeros((0, n)),
        g_lock=np.zeros(0),
        x0=np.zeros(n),
        N=np.eye(n),
    )


def _certified_wqp_point(problem: LevelProblem, qp: QPData, res: BackendResult):
    """The solver's point of the weighted QP, with its hard rows checked.

    :func:`~lexsdp_teach.certify.certify_level` checks the point against every inequality task
    and the box, which the weighted QP makes hard; a point that breaks one is polished on its
    active set, and if that fails too the solve fails. Its optimality is reported in the
    certificate but not enforced: how far the solver's tolerance lets a weighted QP fall short
    of its own optimum (weights beyond what it resolves) is what the course shows of it.
    """
    x = res.y[: problem.k]
    cert = certify_level(problem, x)
    if cert.feasibility > FEAS_RTOL:
        found = polish_level(problem, x)
        x, cert = found.z, found.certificate
    if cert.feasibility > FEAS_RTOL:
        raise SolverError(
            f"the weighted QP's point breaks a hard row (relative violation "
            f"{cert.feasibility:.1e}) and could not be mended ({cert.reason})",
            status=res.status,
            problem=qp,
            hint="pass other solver_options= or another backend, or use method='lexqp'",
        )
    return x, cert


def _explain_wqp_failure(levels, n, bounds, res, backend, qp) -> None:
    """Raise InfeasibleError if the hard rows are shown empty, SolverError otherwise.

    The proof: one level with every inequality task, solved (and certified) by the cascade;
    its optimal cost is the least squared violation of the hard rows, zero exactly when they
    have a common point.
    """
    hard = [t for lv in levels for t in lv.tasks if not t.is_equality]
    if hard:
        phase1 = solve([t.with_priority(1) for t in hard], method="lexqp", bounds=bounds)
        cost = phase1.costs[0]
        # the size of the hard rows' right-hand sides, without the "no bound" ones (1e12)
        distances = stack_scale(levels)
        near = [np.isfinite(t.rhs) & ~far_rows(t.rhs, row_norms(t.J), distances) for t in hard]
        scale = 1.0 + sum(float(np.sum(np.abs(t.rhs[m]))) for t, m in zip(hard, near, strict=True))
        if cost > 1e-9 * scale**2:
            violated = [
                f"{t.name} rows {np.flatnonzero(phase1.residual(t.name) > 1e-9).tolist()}"
                for t in hard
                if np.any(phase1.residual(t.name) > 1e-9)
            ]
            raise InfeasibleError(
                "the weighted QP is infeasible: its hard inequality tasks (and the bounds) admit "
                f"no common point; the least total violation is {cost:.3g}, on "
                + "; ".join(violated),
                hint="the weighted QP makes every inequality task hard: use method='lexqp', "
                "which gives them priorities, or relax them",
                problem=qp,
            )
    raise SolverError(
        f"backend {backend!r} did not solve the weighted QP (status {res.raw_status})",
        status=res.raw_status,
        hint="try another backend, or loosen the tolerances with solver_options=",
        problem=qp,
    )


def _ls(levels, n, bounds, method, backend, **options):
    if backend is not None:
        raise MethodError("method 'ls' is analytic and takes no backend", hint="pass backend=None")
    return solve_ls(levels, n, bounds, **options)


_DISPATCH = {"ls": _ls, "wqp": _wqp, "lexqp": _cascade, "lexsdp": _cascade}


@functools.cache
def _options_of(func) -> list[str]:
    params = list(inspect.signature(func).parameters.values())
    return [p.name for p in params if p.kind is p.KEYWORD_ONLY]


def _task_list(tasks) -> list[Task]:
    if tasks is None:
        raise StackError(
            "solve() got None instead of a list of tasks",
            hint="pass a list, e.g. solve([Task.equality(...), ...])",
        )
    if isinstance(tasks, Task):
        raise StackError(
            f"solve() takes a list of tasks, got one Task ({tasks.name!r})",
            task=tasks.name,
            hint="wrap it in a list: solve([task])",
        )
    try:
        if isinstance(tasks, (str, bytes)):
            raise TypeError
        return list(tasks)
    except TypeError as exc:
        raise StackError(
            f"solve() takes a list of tasks, got a {type(tasks).__name__}",
            hint="pass a list, e.g. solve([Task.equality(...), ...])",
        ) from exc


def solve(
    tasks: Iterable[Task],
    method: str = "lexqp",
    backend: str | None = None,
    bounds: tuple[ArrayLike, ArrayLike] | None = None,
    **options: Any,
) -> Solution:
    r"""Solve a prioritized task stack with one of the four methods of the course.

    With ``lexqp`` and ``lexsdp`` every level's point is certified (feasibility and KKT
    conditions, see :mod:`lexsdp_teach.certify`) before it is accepted; a level whose point
    fails is solved again by another solver (``LevelResult.attempts`` says which), and
    :class:`~lexsdp_teach.SolverError` names the level when none succeeds. The weighted QP's
    point is checked against its hard rows (mended on its active set, or refused); its
    certificate reports its optimality without enforcing it.
    :class:`~lexsdp_teach.InfeasibleError` means the hard constraints themselves are empty
    (the box, or the weighted QP's hard inequalities). A solution with an entry beyond
    :data:`~lexsdp_teach.tasks.MAX_MAGNITUDE` raises :class:`~lexsdp_teach.StackError` naming
    the task that asks for it: no level's cost can be checked there in double precision.

    Parameters
    ----------
    tasks
        :class:`~lexsdp_teach.Task` objects; priority 1 is the highest, equal priorities form
        one level.
    method
        ``"ls"``: null-space projection hierarchy (24)-(32), equality tasks only;
        ``"wqp"``: one weighted QP (36)-(38), inequality tasks hard;
        ``"lexqp"``: one QP with slacks per level (39)-(47) and Algorithm 1's bookkeeping;
        ``"lexsdp"``: the same levels as SDPs (67)-(86).
    backend
        ``None`` (default for the method: ``"clarabel"``), ``"clarabel"``, ``"cvxpy"``,
        ``"sdpa"`` (``lexsdp`` only; extra ``[sdpa]``), ``"daqp"`` (``lexqp`` only, DAQP's
        hierarchical solver, the fastest where levels need a solver; extra ``[daqp]``); see
        :mod:`lexsdp_teach.backends`.
    bounds
        ``(lower, upper)``: a hard box :math:`l \le x \le u` respected at every level (the
        thesis's acceleration bounds); scalars or arrays of shape ``(n,)``, ``±inf`` for none.
    **options
        Options of the method:

        * ``ls``: ``sv_cutoff`` (absolute, default 1e-9), ``damping`` (default 0);
        * ``wqp``: ``weight_ratio`` (default 100), ``solver_options``;
        * ``lexqp``/``lexsdp``: ``slack_weight`` :math:`\rho` (default 1), ``tol`` (violation
          above which a row is locked, default 1e-7), ``eliminate`` (null-space reduction of
          locked equalities; default ``None``: chosen by :func:`choose_eliminate`, True below
          50 unknowns or for dense stacks), ``polish`` (default True), ``keep_problems``
          (store each :class:`~lexsdp_teach.problems.LevelProblem`), ``solver_options`` (dict
          passed to the solver; unknown keys raise :class:`~lexsdp_teach.MethodError`),
          ``shortcut`` (try each level's unconstrained least-squares optimum first and skip the
          solver when it is certified; default True, except with ``backend="daqp"``, whose
          point for every level is already there (it comes second, where DAQP's point fails),
          and with ``polish=False``, which asks for the solver's own points), ``one_pass``
          (``backend="daqp"``: check DAQP's point against every level at once,
          :mod:`lexsdp_teach.hierarchy`, before the level-by-level cascade; default True),
          and for ``lexsdp`` with Clarabel ``single_cone`` (the whole :math:`F` in one PSD
          cone).

    Returns
    -------
    Solution
        ``x`` of shape ``(n,)`` and one :class:`~lexsdp_teach.LevelResult` per level.
    """
    tasks = _task_list(tasks)
    # no later step starts from this one: no active set to keep
    stack = Stack(tasks, method=method, backend=backend, bounds=bounds, warm_start=False, **options)
    return stack.solve()


_KEEP = object()


class Stack:
    r"""A task stack kept between control steps: its structure once, new numbers every step.

    A controller solves the same stack structure — task names, kinds (equality/inequality),
    row counts, priorities, column count — thousands of times with new :math:`J` and right-hand
    sides. A ``Stack`` validates the method, backend and options once, groups the tasks into
    levels once per structure (and remembers the last few structures, e.g. the two priority
    tables of a mission), and then only stacks the new numbers; the backends keep their solvers
    and workspaces per problem structure. :func:`solve` is
    ``Stack(tasks, ..., warm_start=False).solve()`` (no later step to start from).

    Two ways to give the numbers of a step:

    * ``stack.solve(tasks)``: new :class:`Task` objects (what a task library builds each step);
      if their structure is the kept one, nothing is grouped or validated again;
    * ``stack.update(name, J=..., rhs=...)`` then ``stack.solve()``: new arrays for named tasks,
      checked only for shape and finiteness.

    **Warm start** (``warm_start=True``, ``method="lexqp"`` or ``"lexsdp"``): a
    control step's active set — which inequality rows are violated, which rows and bounds are
    held on their boundary — is most often the previous step's. The kept stack first solves
    the new numbers on that active set (:func:`~lexsdp_teach.hierarchy.active_set_point`, a
    least squares per level, no solver) and checks the point for every level in one pass
    (:func:`~lexsdp_teach.hierarchy.certify_hierarchy`, the conditions of the cascade's
    certificate); it is taken only when certified and when the stack leaves no direction free
    (so the point is *the* optimum, the one the cascade would return), with status
    ``"analytic"`` and ``info["warm_start"]`` True. Otherwise the step runs as in
    :func:`solve` (DAQP's point checked in one pass, or the cascade). Like the shortcut of
    :func:`solve`, it is exact, not an approximation; ``warm_start=False`` calls the backend
    at every step. Exact means to round-off, and round-off in :math:`x` grows with a level's
    condition number: on well-posed stacks the warm and the one-shot points agree to about
    1e-9 relative (property search, 400 stacks), on levels conditioned worse than about 1e5
    to about 1e-6, both certified.

    Parameters
    ----------
    tasks
        The stack, or None to give it at the first :meth:`solve`.
    method, backend, bounds, **options
        As for :func:`solve`; ``bounds`` may be changed per step with ``solve(bounds=...)``.
    warm_start
        Start each step from the previous step's active set (see above); default True. Off
        for the other methods and with ``polish=False``, ``shortcut=False``,
        ``one_pass=False`` or ``keep_problems=True``; the attribute says whether it is on.

    Examples
    --------
    A control loop::

        stack = Stack(method="lexqp", backend="daqp", bounds=(-a_max, a_max))
        for k in range(steps):
            qdd = stack.solve(tasks_at(q, qd)).x
    """

    def __init__(
        self,
        tasks: Iterable[Task] | None = None,
        method: str = "lexqp",
        backend: str | None = None,
        bounds: tuple[ArrayLike, ArrayLike] | None = None,
        warm_start: bool = True,
        **options: Any,
    ) -> None:
        if method not in METHODS:
            raise MethodError(f"unknown method {method!r}", hint=f"choose one of {list(METHODS)}")
        handler = _DISPATCH[method]
        if method != "ls" and backend is None:
            backend = default_backend(method)
        allowed = _options_of(solve_ls if method == "ls" else handler)
        unknown = sorted(set(options) - set(allowed))
        if unknown:
            raise MethodError(
                f"method {method!r} takes no option {', '.join(map(repr, unknown))}",
                hint=f"its options are {allowed}",
            )
        self.method, self.backend, self.options = method, backend, dict(options)
        # the strict hierarchies only (lexqp and lexsdp have the same optimum), and only where
        # their exact shortcuts are on: not with polish=False (the solver's own point is asked
        # for), shortcut=False, one_pass=False or keep_problems=True
        self.warm_start = bool(warm_start) and (
            method in ("lexqp", "lexsdp")
            and options.get("polish", True)
            and options.get("shortcut", True) is not False
            and options.get("one_pass", True)
            and not options.get("keep_problems", False)
        )
        self._handler = handler
        self._bounds_given = bounds
        self._bounds = None
        self._n: int | None = None
        self._tasks: list[Task] = []
        self._key: tuple | None = None
        self._plans: OrderedDict = OrderedDict()
        self._ready: list[Level] | None = None  # levels just grouped for these tasks
        self._warm: tuple | None = None  # (structure, active set) of the last certified step
        if tasks is not None:
            self._take(_task_list(tasks))

    @staticmethod
    def _structure(tasks: list[Task]) -> tuple:
        return tuple((t.name, t.kind, t.J.shape, t.priority) for t in tasks)

    def _take(self, tasks: list[Task]) -> None:
        key = self._structure(tasks) if tasks and all(isinstance(t, Task) for t in tasks) else None
        self._ready = None
        if key is None or key not in self._plans:
            plan = _Plan(tasks)  # group_levels validates the structure
            key = self._structure(tasks)
            self._plans[key] = plan
            self._ready = plan.first
            if len(self._plans) > 8:
                self._plans.popitem(last=False)
        self._plans.move_to_end(key)
        n = tasks[0].n
        if n != self._n:
            self._n = n
            self._bounds = check_bounds(self._bounds_given, n)
        self._tasks, self._key = list(tasks), key

    @property
    def names(self) -> tuple[str, ...]:
        """The names of the kept tasks, in the order given."""
        return tuple(t.name for t in self._tasks)

    def update(self, name: str, J: ArrayLike | None = None, rhs: ArrayLike | None = None) -> None:
        """Give task ``name`` new numbers (same shapes); checked for shape, reality, finiteness."""
        index = {t.name: i for i, t in enumerate(self._tasks)}
        if name not in index:
            raise StackError(
                f"the kept stack has no task {name!r}",
                task=name,
                hint=f"its tasks are {list(index)}",
            )
        old = self._tasks[index[name]]
        new_J = old.J if J is None else np.asarray(J)
        new_rhs = old.rhs if rhs is None else np.asarray(rhs)
        if new_J.shape != old.J.shape or new_rhs.reshape(-1).shape != old.rhs.shape:
            raise TaskError(
                f"update changes the shapes ({old.J.shape} -> {new_J.shape}, "
                f"{old.rhs.shape} -> {new_rhs.shape})",
                task=name,
                level=old.priority,
                hint="a kept stack keeps its structure: pass the new tasks to solve(tasks) instead",
            )
        self._tasks[index[name]] = Task(name, new_J, new_rhs, old.kind, old.priority, old.weight)
        self._ready = None

    def solve(
        self,
        tasks: Iterable[Task] | None = None,
        bounds: tuple[ArrayLike, ArrayLike] | None | object = _KEEP,
    ) -> Solution:
        """Solve the kept stack (with new ``tasks`` of any structure, if given)."""
        if bounds is not _KEEP:  # first: new tasks with another column count check them
            self._bounds_given = bounds
        if tasks is not None:
            self._take(_task_list(tasks))
        if not self._tasks:
            raise StackError(
                "the kept stack has no tasks yet",
                hint="pass them: stack.solve([Task.equality(...), ...])",
            )
        if bounds is not _KEEP:
            self._bounds = check_bounds(bounds, self._n)
        levels = self._ready or self._plans[self._key].levels(self._tasks)
        self._ready = None
        if self._warm is not None and self._warm[0] == self._key:
            t_start = time.perf_counter()
            sol = solve_in_one_pass(
                levels,
                self._n,
                self._bounds,
                None,
                self.method,
                self.backend,
                self.options.get("slack_weight", 1.0),
                self.options.get("tol", LOCK_TOL),
                "the previous step's active set",
                t_start,
                active=self._warm[1],
            )
            if sol is not None and sol.levels[-1].dof_after == 0:
                _check_magnitude(sol.x, levels)
                self._warm = (self._key, sol.info["active_set"])
                sol.info["warm_start"] = True
                return sol
        sol = self._handler(
            levels, self._n, self._bounds, self.method, self.backend, **self.options
        )
        self._warm = None
        _check_magnitude(sol.x, levels)
        if self.warm_start and sol.levels and sol.levels[-1].dof_after == 0:
            # a stack that leaves directions free has no unique optimum to start from
            active = sol.info.get("active_set")
            if active is None:
                tol = self.options.get("tol", LOCK_TOL)
                active = active_set_of(levels, self._bounds, sol.x, tol)
            self._warm = (self._key, active)
        return sol


def _check_magnitude(x: np.ndarray, levels: list[Level]) -> None:
    """Refuse a solution beyond :data:`~lexsdp_teach.tasks.MAX_MAGNITUDE`: its checks overflow."""
    if np.max(np.abs(x), initial=0.0) <= MAX_MAGNITUDE:  # False for NaN as well
        return
    i = int(np.argmax(~(np.abs(x) <= MAX_MAGNITUDE)))

    def demand(task: Task) -> float:  # the size of x its rows ask for: |b_k| / |J_k|
        rows = (task.J[:, i] != 0) & np.isfinite(task.rhs)
        return float(np.max(np.abs(task.rhs[rows]) / row_norms(task.J[rows]), initial=0.0))

    task, priority = max(
        ((t, lv.priority) for lv in levels for t in lv.tasks), key=lambda tp: demand(tp[0])
    )
    raise StackError(
        f"the solution has x[{i}] = {x[i]:.1e}, beyond {MAX_MAGNITUDE:.0e}: no level's cost or "
        "certificate can be checked in double precision there (see tasks.MAX_MAGNITUDE)",
        task=task.name,
        level=priority,
        hint="scale the task (a small J against a large rhs asks for a large x), or bound x",
    )


class _Plan:
    """How the tasks of one structure stack into levels: computed once per structure."""

    def __init__(self, tasks: list[Task]) -> None:
        self.levels_of = []
        self.first: list[Level] = group_levels(tasks)  # for the tasks that made the plan
        for lv in self.first:
            members = [i for i, t in enumerate(tasks) if t.priority == lv.priority]
            eq = [i for i in members if tasks[i].is_equality]
            ineq = [i for i in members if not tasks[i].is_equality]
            self.levels_of.append((lv.priority, members, eq, ineq, lv.eq_owner, lv.in_owner))
        self.n = tasks[0].n
        self.layout = row_layout(tasks)

    def levels(self, tasks: list[Task]) -> list[Level]:
        out = []
        n = self.n
        J = solver_rows(tasks, self.layout)
        for priority, members, eq, ineq, eq_owner, in_owner in self.levels_of:
            E = np.concatenate([J[i] for i in eq]) if eq else np.zeros((0, n))
            g = np.concatenate([tasks[i].rhs for i in eq]) if eq else np.zeros(0)
            C = np.concatenate([J[i] for i in ineq]) if ineq else np.zeros((0, n))
            d = np.concatenate([tasks[i].rhs for i in ineq]) if ineq else np.zeros(0)
            out.append(
                Level(priority, tuple(tasks[i] for i in members), E, g, C, d, eq_owner, in_owner)
            )
        return out


def solve_qp(qp: QPData, backend: str = "clarabel", **options: Any) -> BackendResult:
    r"""Solve one QP given as :class:`~lexsdp_teach.QPData` (thesis (34)) with a backend.

    For printing and experimenting with exactly what a method hands to its solver, e.g.
    ``solve_qp(build_level_qp(problem))``. Returns the backend's
    :class:`~lexsdp_teach.backends.BackendResult` (``.y``, ``.status``, ``.raw_status``);
    ``options`` (e.g. ``solver_options={...}``) go to the backend.
    """
    return get_backend(backend, "lexqp").solve_qp(qp, **options)


def solve_sdp(sdp: SDPData, backend: str = "clarabel", **options: Any) -> BackendResult:
    r"""Solve one SDP given as :class:`~lexsdp_teach.SDPData` (thesis (67)) with a backend.

    The SDP counterpart of :func:`solve_qp`, e.g. ``solve_sdp(build_level_sdp(problem),
    backend="sdpa")``; for Clarabel, ``single_cone=True`` puts the whole :math:`F` in one PSD
    cone.
    """
    return get_backend(backend, "lexsdp").solve_sdp(sdp, **options)
