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

The arrays that depend only on the *structure* (number of unknowns, rows per level, whether
there is a box) are built once and kept; the model is set up afresh at every call, so that the
answer does not depend on what was solved before (a warm active set changes the point where a
level leaves it free). The point DAQP returns is certified level by level by the cascade
(:func:`lexsdp_teach.solve`), which solves a level again with Clarabel where it fails.
"""

from __future__ import annotations

import time

import daqp
import numpy as np

from ..errors import MethodError
from ..tasks import Level
from . import HierarchyResult, StructureCache

__all__ = [
    "solve_hierarchy",
    "check_options",
    "RHO",
    "FALLBACK_RHO",
    "SOFT_WEIGHT_FLOOR",
    "SETTINGS",
    "clear_cache",
    "cache_info",
]

RHO = 1e-7
r"""Base reciprocal soft weight :math:`\rho_0`: a residual's penalty is
:math:`s^2 / (2\rho_0)` against the tie-breaking :math:`\tfrac12\|x\|^2`. Smaller values
shrink the tie-breaking bias (of order :math:`\rho_0\|x\|`) but make DAQP's inner problems
worse conditioned; the cascade's certificate and polish remove the bias level by level."""

FALLBACK_RHO = (1e-6, 1e-5)
"""Weights tried in turn when DAQP fails with :data:`RHO` (rarely: an inner problem too badly
conditioned); each costs another solve."""

SOFT_WEIGHT_FLOOR = 1e-14
r"""The smallest reciprocal soft weight handed to DAQP. A row's weight is
:math:`\rho_0/\|c_i\|^2`, so a row of norm :math:`10^6` would get :math:`10^{-19}`; on such
weights DAQP 0.11.0 writes outside its arrays (``free(): invalid next size``, then the process
aborts, found by the property search on a level with rows of norm 9e5 and 1e-6 in two
unknowns; weights down to 1e-17 ran 200 times without harm). Rows of norm above
:math:`\sqrt{\rho_0/10^{-14}} \approx 3000` are then weighted less than their cost, and where
that changes DAQP's point the certificate refuses it and the cascade answers."""

SETTINGS = {"primal_tol": 1e-10}
"""DAQP settings used unless ``solver_options`` overrides them. DAQP's default primal
tolerance (1e-6) lets a level's rows drift by that much, which is visible in the answer."""

_EQUALITY = 5  # DAQP sense flags: 5 = equality (active and immutable), 0 = inequality
_INF = 1e30  # DAQP's infinity: larger bounds, and +-inf, are clipped to it
_OK = (1, 2)  # 2 = optimal with some soft constraint violated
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
    """The arrays of a stack structure, and a DAQP model set up afresh at every call.

    A model *updated* in place warm-starts from the previous active set, and where a level
    leaves the answer free that changes the point it returns: set up afresh, the same stack
    gives the same point, cold or warm.
    """

    def __init__(
        self, n: int, ms: int, eq_mask: np.ndarray, break_points: np.ndarray, options: tuple
    ) -> None:
        self.n, self.ms = n, ms
        self.sense = np.zeros(ms + eq_mask.size, dtype=np.intc)
        self.sense[ms:][eq_mask] = _EQUALITY
        self.eq_mask = eq_mask
        self.break_points = break_points
        self.options = dict(options)
        self.H, self.f = np.eye(n), np.zeros(n)

    def run(self, A, bu, bl, rho) -> tuple[np.ndarray, int, dict]:
        model = daqp.Model()
        flag, _ = model.setup(
            self.H, self.f, A, bu, bl, self.sense.copy(), break_points=self.break_points
        )
        if flag < 0:
            return np.full(self.n, np.nan), int(flag), {}
        model.settings = self.options
        model.soft_weights(rho_l=rho, rho_u=rho)
        x, _, flag, info = model.solve()
        return x, int(flag), info


_KNOWN_SETTINGS: frozenset | None = None


def check_options(options: dict | None) -> tuple:
    """Return DAQP's settings with ``options`` applied; unknown keys raise MethodError."""
    global _KNOWN_SETTINGS
    if options:
        if _KNOWN_SETTINGS is None:
            _KNOWN_SETTINGS = frozenset(daqp.Model().settings)
        unknown = sorted(set(options) - _KNOWN_SETTINGS)
        if unknown:
            raise MethodError(
                f"DAQP has no setting {', '.join(map(repr, unknown))}",
                hint=f"its settings are {sorted(_KNOWN_SETTINGS)}",
            )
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


def solve_hierarchy(
    levels: list[Level],
    n: int,
    bounds: tuple[np.ndarray, np.ndarray] | None,
    *,
    slack_weight: float = 1.0,
    solver_options: dict | None = None,
) -> HierarchyResult:
    r"""Solve the whole stack with DAQP's hierarchical solver; return its point.

    The point is not yet trusted: :func:`lexsdp_teach.solve` certifies it level by level
    (and solves a level again with another backend where it fails, e.g. where DAQP's soft
    weighting gave up a higher level for a lower one on nearly parallel rows).

    Parameters
    ----------
    levels
        The stack grouped by :func:`lexsdp_teach.tasks.group_levels`.
    n
        Number of unknowns.
    bounds
        Validated box ``(lower, upper)``, shapes ``(n,)``, or ``None``; it is the first
        level (always feasible), so it holds at every level below.
    slack_weight
        :math:`\rho > 0`; enters as the inequality rows' soft weights
        :math:`\rho_0 / (\rho\,\|c_k\|^2)`.
    solver_options
        DAQP settings (``primal_tol``, ``iter_limit``, ...), see ``daqp.Model().settings``;
        they override :data:`SETTINGS`.

    Returns
    -------
    HierarchyResult
        ``x`` of shape ``(n,)`` (NaN when DAQP failed), ``ok``, the exit flag and its name.
    """
    t_start = time.perf_counter()
    options = check_options(solver_options)
    A, b, eq, counts = _assemble(levels, n)
    norms = np.sqrt(np.einsum("ij,ij->i", A, A))
    drop = (norms == 0.0) | (b == np.inf)  # no row, or a row that always holds
    has_drop = bool(drop.any())
    ms = n if bounds is not None else 0
    key = (n, ms, eq, float(slack_weight), options, drop.tobytes() if has_drop else None)
    ws = _cache.get(key)
    if ws is None:
        mask = _eq_mask(eq)
        cuts = np.cumsum([0] + counts)  # where each level's rows start in A
        if has_drop:
            mask = mask[~drop]
            cuts = np.concatenate([[0], np.cumsum(~drop)])[cuts]
        cuts = np.unique(cuts)  # a level left without rows has no break point
        bp = np.concatenate([[0], cuts + ms]) if ms else cuts  # the box is level 0
        ws = _Workspace(n, ms, mask, bp.astype(np.intc), options)
        _cache.put(key, ws)
    if has_drop:
        keep = ~drop
        A, b, norms = A[keep], b[keep], norms[keep]
    An = A / norms[:, None]
    bn = np.clip(b / norms, -_INF, _INF)
    scale = 1.0 / (norms * norms)  # rho_i / rho_0
    scale[~ws.eq_mask] /= slack_weight
    bl = np.where(ws.eq_mask, bn, -_INF)
    if ms:
        lower, upper = (np.clip(v, -_INF, _INF) for v in bounds)
        bu = np.concatenate([upper, bn])
        bl = np.concatenate([lower, bl])
        scale = np.concatenate([np.ones(ms), scale])
    else:
        bu = bn
    if A.shape[0] == 0 and not ms:  # nothing depends on x: the minimum-norm point
        x, flag, info, rho0 = np.zeros(n), 1, {}, RHO
    else:
        for rho0 in (RHO, *FALLBACK_RHO):
            x, flag, info = ws.run(An, bu, bl, np.maximum(rho0 * scale, SOFT_WEIGHT_FLOOR))
            if flag in _OK and np.all(np.isfinite(x)):
                break
    x = np.array(x, dtype=float)
    ok = flag in _OK and bool(np.all(np.isfinite(x)))
    return HierarchyResult(
        x=x,
        ok=ok,
        flag=flag,
        raw_status=_EXIT_NAMES.get(flag, str(flag)),
        info={
            "iterations": info.get("iterations"),
            "daqp_solve_time": info.get("solve_time"),
            "rho": rho0,
            "solve_time": time.perf_counter() - t_start,
        },
    )
