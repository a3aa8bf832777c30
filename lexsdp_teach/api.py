r"""One entry point, :func:`solve`, for the four methods of the course."""

from __future__ import annotations

import functools
import inspect
import time
from collections.abc import Iterable

import numpy as np

from .backends import default_backend, get_backend
from .errors import InfeasibleError, MethodError, SolverError
from .lmi import build_level_sdp
from .methods.cascade import LOCK_TOL, level_results, run_cascade
from .methods.lexqp import build_level_qp
from .methods.ls import solve_ls
from .methods.wqp import build_wqp
from .problems import LevelProblem
from .solution import Solution
from .tasks import Task, check_bounds, group_levels

__all__ = ["METHODS", "solve", "solve_qp", "solve_sdp"]

METHODS = ("ls", "wqp", "lexqp", "lexsdp")


def _check_result(res, *, what: str, backend: str, level=None, problem=None, data=None,
                  accept_inaccurate: bool = False):
    if res.status == "infeasible":
        raise InfeasibleError(
            f"{what} is infeasible (solver status {res.raw_status})",
            level=level,
            hint="the hard constraints (bounds, hard inequality tasks, rows kept from the levels "
            "above) admit no common point: relax the bounds or move an inequality task to a "
            "lower priority",
            problem=problem if problem is not None else data,
        )
    usable = res.usable if accept_inaccurate else res.ok and np.all(np.isfinite(res.y))
    if not usable:
        raise SolverError(
            f"backend {backend!r} did not solve {what} (status {res.raw_status})",
            status=res.raw_status,
            level=level,
            hint="try another backend, or loosen the tolerances with solver_options=",
            problem=problem if problem is not None else data,
        )


def _cascade(levels, n, bounds, method, backend, *, slack_weight=1.0, tol=LOCK_TOL,
             eliminate=True, polish=True, keep_problems=False, solver_options=None,
             single_cone=None, shortcut=False) -> Solution:
    if not (np.isfinite(slack_weight) and slack_weight > 0):
        raise MethodError(f"slack_weight must be positive, got {slack_weight}")
    if not (np.isfinite(tol) and tol >= 0):
        raise MethodError(f"tol must be >= 0, got {tol}")
    module = get_backend(backend, method)
    if hasattr(module, "solve_hierarchy"):  # a solver that takes the whole stack at once
        return module.solve_hierarchy(levels, n, bounds, method=method, slack_weight=slack_weight,
                                      tol=tol, solver_options=solver_options)
    if method == "lexqp":
        build, run = build_level_qp, module.solve_qp
    else:
        build, run = build_level_sdp, module.solve_sdp
    extra = {"solver_options": solver_options}
    if single_cone is not None:
        if backend != "clarabel" or method != "lexsdp":
            raise MethodError("single_cone= applies to method='lexsdp' with backend='clarabel'")
        extra["single_cone"] = single_cone

    def solve_level(problem: LevelProblem):
        data = build(problem)
        res = run(data, **extra)
        _check_result(res, what=f"the level problem ({', '.join(problem.task_names)})",
                      backend=backend, level=problem.priority, problem=problem,
                      accept_inaccurate=True)
        return res.y[: problem.k], res.status

    return run_cascade(levels, n, bounds, solve_level, method=method, backend=backend,
                       eliminate=eliminate, slack_weight=slack_weight, tol=tol, polish=polish,
                       keep_problems=keep_problems, shortcut=shortcut)


def _wqp(levels, n, bounds, method, backend, *, weight_ratio=100.0, solver_options=None):
    if not (np.isfinite(weight_ratio) and weight_ratio > 0):
        raise MethodError(f"weight_ratio must be positive, got {weight_ratio}")
    module = get_backend(backend, method)
    t0 = time.perf_counter()
    qp, weights = build_wqp(levels, n, bounds, weight_ratio=weight_ratio)
    res = module.solve_qp(qp, solver_options=solver_options)
    _check_result(res, what="the weighted QP", backend=backend, data=qp)
    x = res.y[:n]
    results = level_results(levels, x, 1.0)
    for r in results:
        r.status = res.status
    return Solution(x=x, levels=results, method="wqp", backend=backend,
                    solve_time=time.perf_counter() - t0, info={"weights": weights, "qp": qp})


def _ls(levels, n, bounds, method, backend, **options):
    if backend is not None:
        raise MethodError("method 'ls' is analytic and takes no backend",
                          hint="pass backend=None")
    return solve_ls(levels, n, bounds, **options)


_DISPATCH = {"ls": _ls, "wqp": _wqp, "lexqp": _cascade, "lexsdp": _cascade}


@functools.cache
def _options_of(func) -> list[str]:
    params = list(inspect.signature(func).parameters.values())
    return [p.name for p in params if p.kind is p.KEYWORD_ONLY]


def solve(tasks: Iterable[Task], method: str = "lexqp", backend: str | None = None,
          bounds=None, **options) -> Solution:
    r"""Solve a prioritized task stack with one of the four methods of the course.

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
        hierarchical solver, the fastest; extra ``[daqp]``); see :mod:`lexsdp_teach.backends`.
    bounds
        ``(lower, upper)``: a hard box :math:`l \le x \le u` respected at every level (the
        thesis's acceleration bounds); scalars or arrays of shape ``(n,)``, ``±inf`` for none.
    **options
        ``ls``: ``sv_cutoff`` (absolute, default 1e-9), ``damping`` (default 0).
        ``wqp``: ``weight_ratio`` (default 100), ``solver_options``.
        ``lexqp``/``lexsdp``: ``slack_weight`` :math:`\rho` (default 1), ``tol`` (violation
        above which a row is locked, default 1e-7), ``eliminate`` (null-space reduction of
        locked equalities, default True), ``polish`` (default True), ``keep_problems``
        (store each :class:`~lexsdp_teach.problems.LevelProblem`), ``solver_options`` (dict
        passed to the solver), ``shortcut`` (skip the solver on levels whose unconstrained
        least-squares optimum is feasible, default False), and for ``lexsdp`` with Clarabel
        ``single_cone`` (the whole :math:`F` in one PSD cone).

    Returns
    -------
    Solution
        ``x`` of shape ``(n,)`` and one :class:`~lexsdp_teach.LevelResult` per level.
    """
    if method not in METHODS:
        raise MethodError(f"unknown method {method!r}", hint=f"choose one of {list(METHODS)}")
    tasks = list(tasks)
    levels = group_levels(tasks)
    n = tasks[0].n
    bounds = check_bounds(bounds, n)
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
    return handler(levels, n, bounds, method, backend, **options)


def solve_qp(qp, backend: str = "clarabel", **options):
    r"""Solve one QP given as :class:`~lexsdp_teach.QPData` (thesis (34)) with a backend.

    For printing and experimenting with exactly what a method hands to its solver, e.g.
    ``solve_qp(build_level_qp(problem))``. Returns the backend's
    :class:`~lexsdp_teach.backends.BackendResult` (``.y``, ``.status``, ``.raw_status``);
    ``options`` (e.g. ``solver_options={...}``) go to the backend.
    """
    return get_backend(backend, "lexqp").solve_qp(qp, **options)


def solve_sdp(sdp, backend: str = "clarabel", **options):
    r"""Solve one SDP given as :class:`~lexsdp_teach.SDPData` (thesis (67)) with a backend.

    The SDP counterpart of :func:`solve_qp`, e.g. ``solve_sdp(build_level_sdp(problem),
    backend="sdpa")``; for Clarabel, ``single_cone=True`` puts the whole :math:`F` in one PSD
    cone.
    """
    return get_backend(backend, "lexsdp").solve_sdp(sdp, **options)
