r"""DAQP's hierarchical least-squares solver: the whole task stack in one call.

DAQP (a dual active-set QP solver) solves hierarchical problems directly: the constraints
:math:`b_l \le A x \le b_u` are split by *break points* into priority levels, and DAQP works
down the levels with one active set, making each level's constraints soft,

.. math::

    \min_{x,\,s}\; \tfrac12 x^\top H x + \sum_{i \in \text{level}}
    \frac{s_i^2}{2\rho_i}
    \quad\text{s.t.}\quad b_l - s \le A x \le b_u + s,\ \text{levels above hard},

then moving the level's bounds by the slacks it reached and making them hard for the levels
below. With :math:`\rho_i \to 0` this is exactly the lexicographic QP of thesis (39)-(47): the
level cost :math:`\sum s_i^2 / \rho_i` is :math:`\|E x - g\|^2 + \rho\|w\|^2` when
:math:`\rho_i = \rho_0` for equality rows and :math:`\rho_i = \rho_0/\rho` for inequality
rows (:math:`\rho` the ``slack_weight``), and :math:`H = I` only breaks ties among what the
levels leave free (the minimum-norm point), at a relative cost of order :math:`\rho_0`.

Three details make the answer agree with the level-by-level cascade:

* DAQP normalises every constraint row to unit norm internally, and its default soft penalty
  is written in those normalised units, which weights the residual of row :math:`a_i` by
  :math:`1/\|a_i\|^2`. Here each row is normalised first (:math:`a_i/\|a_i\|`,
  :math:`b_i/\|a_i\|`) and given its own weight :math:`\rho_i = \rho_0 / \|a_i\|^2` (times
  :math:`1/\rho` for inequality rows), so every original residual counts once, as in (39);
* a row of zeros cannot be normalised: its residual does not depend on :math:`x`, so it is left
  out of the solver and only reported;
* a level whose equality and inequality rows are violated keeps exactly the slacks it reached,
  like Algorithm 1's locking (lines 11-15): DAQP's relaxed bound :math:`c_k^\top x \le d_k +
  w_k^*` allows no smaller slack without raising the level's optimal cost, so it is the same
  set as :math:`c_k^\top x = c_k^\top x^*`.

The solver workspace is built once per *structure* (number of unknowns, rows per level,
whether there is a box) and reused with :meth:`daqp.Model.update` at every later call with
the same structure, e.g. every control step of a simulation.
"""

from __future__ import annotations

import time

import daqp
import numpy as np

from ..errors import InfeasibleError, LexError, MethodError, SolverError
from ..methods.cascade import LOCK_TOL, level_results, run_cascade
from ..solution import LevelResult, Solution
from ..tasks import Level
from . import StructureCache

__all__ = ["solve_hierarchy", "RHO", "FALLBACK_RHO", "SETTINGS", "HierarchyLevelResult",
           "clear_cache", "cache_info"]

RHO = 1e-7
r"""Base reciprocal soft weight :math:`\rho_0`: a residual's penalty is
:math:`s^2 / (2\rho_0)` against the tie-breaking :math:`\tfrac12\|x\|^2`. Smaller values
shrink the tie-breaking bias (of order :math:`\rho_0\|x\|`) but make DAQP's inner problems
worse conditioned; 1e-7 with :data:`SETTINGS` agrees with the cascade to about 1e-7 on the
benchmark stacks."""

FALLBACK_RHO = (1e-6, 1e-5)
"""Weights tried in turn when DAQP fails with :data:`RHO` (rarely: an inner problem too badly
conditioned); each costs another solve, and a larger weight a larger bias."""

SETTINGS = {"primal_tol": 1e-10}
"""DAQP settings used unless ``solver_options`` overrides them. DAQP's default primal
tolerance (1e-6) lets a level's rows drift by that much, which is visible in the answer."""

_EQUALITY = 5  # DAQP sense flags: 5 = equality (active and immutable), 0 = inequality
_INF = 1e30  # DAQP's infinity
_STATUS = {1: "solved", 2: "solved"}  # 2 = optimal with some soft constraint violated
_EXIT_NAMES = {
    1: "OPTIMAL",
    2: "SOFT_OPTIMAL",
    -1: "INFEASIBLE",
    -2: "CYCLE",
    -3: "UNBOUNDED",
    -4: "ITERLIMIT",
    -5: "NONCONVEX",
    -6: "OVERDETERMINED_INITIAL",
    -7: "TIMELIMIT",
    -8: "UNSUPPORTED",
    3: "LEVEL_FAILED",  # hierarchical mode: a level failed, the point before it is returned
}
_cache = StructureCache(32)
clear_cache = _cache.clear
cache_info = _cache.info


class _Workspace:
    """A DAQP model and the arrays that depend only on the structure of the stack."""

    def __init__(self, n: int, ms: int, eq_mask: np.ndarray, break_points: np.ndarray,
                 options: tuple) -> None:
        self.n, self.ms = n, ms
        self.sense = np.zeros(ms + eq_mask.size, dtype=np.intc)
        self.sense[ms:][eq_mask] = _EQUALITY
        self.eq_mask = eq_mask
        self.break_points = break_points
        self.model = daqp.Model()
        self.options = dict(options)
        self.ready = False

    def run(self, A, bu, bl, rho) -> tuple[np.ndarray, int, dict]:
        if not self.ready:
            flag, _ = self.model.setup(np.eye(self.n), np.zeros(self.n), A, bu, bl,
                                       self.sense.copy(), break_points=self.break_points)
            if flag < 0:
                return np.full(self.n, np.nan), int(flag), {}
            self.model.settings = self.options
            self.ready = True
        else:
            self.model.update(A=A, bupper=bu, blower=bl, sense=self.sense.copy())
        self.model.soft_weights(rho_l=rho, rho_u=rho)
        x, _, flag, info = self.model.solve()
        return x, int(flag), info


_KNOWN_SETTINGS: frozenset | None = None


def _check_options(options: dict | None) -> tuple:
    global _KNOWN_SETTINGS
    if options:
        if _KNOWN_SETTINGS is None:
            _KNOWN_SETTINGS = frozenset(daqp.Model().settings)
        unknown = sorted(set(options) - _KNOWN_SETTINGS)
        if unknown:
            raise MethodError(f"DAQP has no setting {', '.join(map(repr, unknown))}",
                              hint=f"its settings are {sorted(_KNOWN_SETTINGS)}")
    return tuple(sorted({**SETTINGS, **(options or {})}.items()))


def _assemble(levels: list[Level], n: int):
    """Stack every level's rows: returns A, b, equality mask, rows per level."""
    blocks, rhs, eq, counts = [], [], [], []
    for lv in levels:
        re, ri = lv.E.shape[0], lv.C.shape[0]
        if re:
            blocks.append(lv.E)
            rhs.append(lv.g)
        if ri:
            blocks.append(lv.C)
            rhs.append(lv.d)
        eq.append((re, ri))
        counts.append(re + ri)
    A = np.concatenate(blocks) if blocks else np.zeros((0, n))
    b = np.concatenate(rhs) if rhs else np.zeros(0)
    return A, b, tuple(eq), counts


def _eq_mask(eq: tuple) -> np.ndarray:
    return np.concatenate([np.r_[np.ones(re, bool), np.zeros(ri, bool)] for re, ri in eq])


class _Replay:
    r"""Computes, when first asked, the cascade's ``dof_before``, ``dof_after`` and ``status``.

    The records depend on which hard rows *bind* at each level (the cascade locks rows with a
    positive multiplier), which a one-call solver does not report. They are found by running
    the cascade itself with DAQP's point as every level's answer: it is optimal at every level,
    so each level's KKT check certifies it and yields the multipliers. This costs about one
    cascade without solver calls, and only when a record is read.
    """

    def __init__(self, levels, x, n, bounds, slack_weight, tol):
        self.args = (levels, x, n, bounds, slack_weight, tol)
        self.records: list[tuple[int | None, int | None, str]] | None = None

    def get(self, index: int) -> tuple[int | None, int | None, str]:
        if self.records is None:
            levels, x, n, bounds, slack_weight, tol = self.args

            def at_x(problem):
                return problem.N.T @ (x - problem.x0), "solved"

            try:
                sol = run_cascade(levels, n, bounds, at_x, method="lexqp", backend="daqp",
                                  slack_weight=slack_weight, tol=tol)
                self.records = [(lv.dof_before, lv.dof_after, lv.status) for lv in sol.levels]
            except LexError:  # round-off pushed the point out of a hard row: no count
                self.records = [(None, None, "solved")] * len(levels)
        return self.records[index]


class HierarchyLevelResult(LevelResult):
    r"""A :class:`~lexsdp_teach.LevelResult` from a one-call hierarchical solver.

    ``dof_before``, ``dof_after`` and ``status`` (``"solved"``, or ``"determined"`` when the
    levels above left no freedom) are computed the first time one is read, with the cascade's
    own bookkeeping at the final :math:`x` (see :class:`_Replay`), because counting them level
    by level costs more than the whole solve. Assigning any of them stores the value given.
    ``solve_time`` is 0: the time of the single call is :attr:`Solution.solve_time`.
    """

    def _lazy(self, name: str):
        stored = self.__dict__.get("_stored", {})
        if name in stored:
            return stored[name]
        replay = self.__dict__.get("_replay")
        if replay is None:
            return "" if name == "status" else None
        before, after, status = replay.get(self.__dict__["_index"])
        return {"dof_before": before, "dof_after": after, "status": status}[name]

    def _store(self, name: str, value) -> None:
        self.__dict__.setdefault("_stored", {})[name] = value

    dof_before = property(lambda self: self._lazy("dof_before"),
                          lambda self, v: self._store("dof_before", v))
    dof_after = property(lambda self: self._lazy("dof_after"),
                         lambda self, v: self._store("dof_after", v))
    status = property(lambda self: self._lazy("status"),
                      lambda self, v: self._store("status", v))


def _results(levels, x, n, bounds, slack_weight, tol) -> list[LevelResult]:
    replay = _Replay(levels, x, n, bounds, slack_weight, tol)
    results = level_results(levels, x, slack_weight)
    for i, res in enumerate(results):
        # The records level_results made become lazy ones: same fields, three computed on
        # first read (their plain values, set by the constructor, are dropped).
        for name in ("dof_before", "dof_after", "status"):
            res.__dict__.pop(name, None)
        res.__class__ = HierarchyLevelResult
        res.__dict__["_replay"], res.__dict__["_index"] = replay, i
        for name, w in res.slacks.items():
            locked = w > tol
            if locked.any():
                res.kept_rows[name] = np.flatnonzero(~locked)
                res.locked_rows[name] = np.flatnonzero(locked)
            else:
                res.kept_rows[name] = np.arange(w.size)
                res.locked_rows[name] = np.zeros(0, dtype=np.intp)
    return results


def solve_hierarchy(levels: list[Level], n: int, bounds, *, method: str = "lexqp",
                    slack_weight: float = 1.0, tol: float = LOCK_TOL,
                    solver_options: dict | None = None) -> Solution:
    r"""Solve the whole stack with DAQP's hierarchical solver; the lexicographic QP's answer.

    Parameters
    ----------
    levels
        The stack grouped by :func:`lexsdp_teach.tasks.group_levels`.
    n
        Number of unknowns.
    bounds
        Validated box ``(lower, upper)``, shapes ``(n,)``, or ``None``; it is the first
        (always feasible) level, so it holds at every level below.
    method
        Only ``"lexqp"``.
    slack_weight
        :math:`\rho > 0` of the level cost :math:`\|E x - g\|^2 + \rho\|w\|^2`; enters as the
        inequality rows' soft weights :math:`\rho_0 / (\rho\,\|c_k\|^2)`.
    tol
        A row violated by more than ``tol`` at the answer is reported as locked (Algorithm 1,
        line 15), otherwise as kept.
    solver_options
        DAQP settings (``primal_tol``, ``iter_limit``, ...), see ``daqp.Model().settings``;
        they override :data:`SETTINGS`.

    Returns
    -------
    Solution
        ``x`` of shape ``(n,)`` and one :class:`HierarchyLevelResult` per level, with the
        residuals, slacks, costs and kept/locked rows the cascade reports.
    """
    if method != "lexqp":
        raise MethodError(f"backend 'daqp' solves method 'lexqp', not {method!r}",
                          hint="use backend='clarabel' for the SDP")
    if not (np.isfinite(slack_weight) and slack_weight > 0):
        raise MethodError(f"slack_weight must be positive, got {slack_weight}")
    t_start = time.perf_counter()
    options = _check_options(solver_options)
    A, b, eq, counts = _assemble(levels, n)
    norms = np.sqrt(np.einsum("ij,ij->i", A, A))
    zero = norms == 0.0
    has_zero = bool(zero.any())
    ms = n if bounds is not None else 0
    key = (n, ms, eq, float(slack_weight), options, zero.tobytes() if has_zero else None)
    ws = _cache.get(key)
    if ws is None:
        mask = _eq_mask(eq)
        cuts = np.cumsum([0] + counts)  # where each level's rows start in A
        if has_zero:
            mask = mask[~zero]
            cuts = np.concatenate([[0], np.cumsum(~zero)])[cuts]
        cuts = np.unique(cuts)  # a level left without rows has no break point
        bp = np.concatenate([[0], cuts + ms]) if ms else cuts  # the box is level 0
        ws = _Workspace(n, ms, mask, bp.astype(np.intc), options)
        _cache.put(key, ws)
    if has_zero:
        keep = ~zero
        A, b, norms = A[keep], b[keep], norms[keep]
    An = A / norms[:, None]
    bn = b / norms
    scale = 1.0 / (norms * norms)  # rho_i / rho_0
    scale[~ws.eq_mask] /= slack_weight
    bl = np.where(ws.eq_mask, bn, -_INF)
    if ms:
        lower, upper = bounds
        bu = np.concatenate([upper, bn])
        bl = np.concatenate([lower, bl])
        scale = np.concatenate([np.ones(ms), scale])
    else:
        bu = bn
    if A.shape[0] == 0 and not ms:  # nothing depends on x: the minimum-norm point
        x, flag, info, rho0 = np.zeros(n), 1, {}, RHO
    else:
        for rho0 in (RHO, *FALLBACK_RHO):
            x, flag, info = ws.run(An, bu, bl, rho0 * scale)
            if flag in _STATUS and np.all(np.isfinite(x)):
                break
    if flag not in _STATUS or not np.all(np.isfinite(x)):
        _cache.drop(key)  # do not warm-start from a failed workspace
        raw = _EXIT_NAMES.get(flag, str(flag))
        if flag == -1:
            raise InfeasibleError(f"DAQP found the hierarchy infeasible (exit flag {flag}, "
                                  f"{raw})", hint="check the bounds", problem=(A, b, bounds))
        raise SolverError(f"backend 'daqp' did not solve the hierarchy (exit flag {flag}, "
                          f"{raw})", status=raw,
                          hint="try backend='clarabel', or raise iter_limit with "
                          "solver_options=", problem=(A, b, bounds))
    x = np.array(x, dtype=float)
    results = _results(levels, x, n, bounds, slack_weight, tol)
    return Solution(x=x, levels=results, method="lexqp", backend="daqp",
                    solve_time=time.perf_counter() - t_start,
                    info={"exitflag": flag, "iterations": info.get("iterations"),
                          "daqp_solve_time": info.get("solve_time"), "rho": rho0})
