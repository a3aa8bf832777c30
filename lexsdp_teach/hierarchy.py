r"""The whole hierarchy at once: one pass that certifies a point for every level.

The cascade (:mod:`lexsdp_teach.methods.cascade`) solves and certifies level after level. When
a point for the whole stack is already at hand — DAQP's hierarchical solver returns one, and a
control loop's previous step knows which rows were active — one pass over the levels can check
it with the same conditions, and the level-by-level cascade is needed only when the check fails.

**The conditions.** Let :math:`x` be the candidate. Level :math:`k` minimises
:math:`f_k(x) = \|E_k x - g_k\|^2 + \rho\,\|\max(C_k x - d_k, 0)\|^2` (thesis (44), (47))
over the optimal set of the levels above. That set, read off :math:`x` (Algorithm 1, lines
11-15), is :math:`x` plus the directions :math:`N_k` that keep every row locked above at its
value — the equality rows, the inequality rows violated above (their slack is the same at
every optimum of their level), and the hard rows a level above held with a positive multiplier
(active at every optimum, :mod:`lexsdp_teach.certify`) — within the *holds*: the box and the
inequality rows of the levels above that hold at :math:`x`, with
:math:`c^\top x \le d`. With :math:`z` the reduced unknowns, :math:`x + N_k z`, and
:math:`H` the holds active at :math:`x` (reduced, :math:`H N_k`), :math:`x` is optimal for
level :math:`k` if

* (stationarity) :math:`N_k^\top \nabla f_k + (H N_k)^\top \lambda = 0` for some
  :math:`\lambda \ge 0`, to :data:`STAT_TOL` of the gradient's scale (what
  :func:`~lexsdp_teach.certify.certify_level` measures), fitted by least squares on the
  holds scaled to unit norm; a clearly negative :math:`\lambda_i` fails;
* (in units of the cost) the best step of the least-squares model of :math:`f_k` — its rows and
  its inequality rows with a positive slack, as two-sided squares — that keeps the locks and
  the holds with clearly positive :math:`\lambda` (let go of the others: the release test of
  :func:`~lexsdp_teach.certify.certify_level`, every hold at once) lowers the model by at most
  :data:`~lexsdp_teach.certify.COST_RTOL` of the cost plus round-off. Near :math:`x` the model
  is below :math:`f_k` on that face and equal to it at :math:`x`, so this bounds what any step
  can gain, even where nearly parallel rows make the gradient small;
* the box holds at :math:`x` (:data:`~lexsdp_teach.certify.FEAS_RTOL`).

These are the conditions the cascade checks (feasibility, KKT, the cost-unit decrement, the
release of weak holds), for every level in one pass and with the rank decisions of
:mod:`lexsdp_teach.linalg`. They are sufficient: a point that passes is lexicographically
optimal; a point that fails may still be (a degenerate active set), and then the cascade
decides. A level whose locks leave no direction free is ``"determined"``.

:func:`active_set_point` computes the candidate of a known active set (the previous step's):
level by level, the least squares on the holds and locks as equalities.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from typing import NamedTuple

import numpy as np
from scipy.linalg import lapack

from .certify import (
    ACTIVE_RTOL,
    COST_FLOOR_RTOL,
    COST_RTOL,
    FEAS_RTOL,
    GUESS_FLOOR_RTOL,
    STAT_RTOL,
    Certificate,
)
from .linalg import RANK_RTOL, complement, lstsq, norm, reduce_rows, row_norms, svd
from .methods.cascade import ACCEPT_RAW, LOCK_TOL, far_rows
from .solution import LevelResult, Solution
from .tasks import Level

__all__ = [
    "ActiveSet",
    "HierarchyCertificate",
    "MIXED_SCALE_RATIO",
    "STAT_TOL",
    "active_set_of",
    "active_set_point",
    "certify_hierarchy",
    "solve_in_one_pass",
]

STAT_TOL = ACCEPT_RAW
r"""Stationarity required of a point checked in one pass, relative to the gradient's scale: the
round-off of an exact point (an active-set solver's, or the least squares of an active set), as
for the cascade's raw points (:data:`lexsdp_teach.methods.cascade.ACCEPT_RAW`). Points that
only reach a solver's tolerance are polished level by level by the cascade instead."""

MIXED_SCALE_RATIO = 1e6
r"""A level whose rows' norms (of rows that can be active) differ by more than this is left to the
cascade. Its cost is a sum of squared residuals in the rows' own units, so a row of norm
:math:`10^{-6}` next to one of :math:`10^{6}` is violated by a distance of order 1 at a cost
below the round-off floor of the large row: the one-pass check cannot tell such a point from
the optimum, and a warm start from the previous step's active set came out elsewhere than the
cascade (by a distance of order 1, and then with other costs below; property search, 10 of 400
stacks, all of this kind). The cascade solves such a level on its own and gives the same point
cold or warm."""


@dataclasses.dataclass(frozen=True)
class ActiveSet:
    r"""Which rows a lexicographic optimum holds, read off its point.

    Attributes
    ----------
    upper, lower
        Box rows :math:`x_i \le u_i`, :math:`-x_i \le -l_i` active at the point, boolean ``(n,)``.
    violated
        Per level, its inequality rows violated (locked as equalities below), boolean ``(q_k,)``.
    held
        Per level, its inequality rows that hold and are active at the point (held on their
        boundary by the levels below), boolean ``(q_k,)``.
    """

    upper: np.ndarray
    lower: np.ndarray
    violated: tuple[np.ndarray, ...]
    held: tuple[np.ndarray, ...]


def _box_state(bounds, x: np.ndarray, xn: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Largest relative violation of the box and its rows active at ``x``."""
    if bounds is None:
        empty = np.zeros(x.size, dtype=bool)
        return 0.0, empty, empty
    lower, upper = bounds
    with np.errstate(invalid="ignore"):
        rel_u = (x - upper) / (1.0 + xn + np.abs(upper))
        rel_l = (lower - x) / (1.0 + xn + np.abs(lower))
    rel_u = np.where(np.isfinite(upper), rel_u, -np.inf)
    rel_l = np.where(np.isfinite(lower), rel_l, -np.inf)
    feas = float(max(np.max(rel_u, initial=0.0), np.max(rel_l, initial=0.0)))
    return feas, rel_u >= -ACTIVE_RTOL, rel_l >= -ACTIVE_RTOL


def active_set_of(levels: list[Level], bounds, x: np.ndarray, tol: float = LOCK_TOL) -> ActiveSet:
    """Read the :class:`ActiveSet` of a (certified) point ``x`` of the stack ``levels``."""
    xn = norm(x)
    _, upper, lower = _box_state(bounds, x, xn)
    rows, _ = _read_all(levels, x, xn, tol, 1.0)
    return ActiveSet(upper, lower, tuple(r.violated for r in rows), tuple(r.held for r in rows))


def _box_rows(n: int, upper: np.ndarray, lower: np.ndarray) -> np.ndarray:
    eye = np.eye(n)
    return np.vstack([eye[upper], -eye[lower]])


def active_set_point(
    levels: list[Level],
    n: int,
    bounds,
    active: ActiveSet,
    slack_weight: float = 1.0,
) -> np.ndarray:
    r"""Return the lexicographic optimum of the stack *if* ``active`` is its active set.

    Level by level, from :math:`x = 0` and :math:`N = I`: the holds that start at this level
    (the box at the first, a level's held rows at the next) are met as equalities
    :math:`H(x + N z) = h` by the minimum-norm step, and :math:`N` shrinks to their null space;
    then the level's rows and its ``violated`` inequality rows (weighted by
    :math:`\sqrt\rho`) are solved in least squares over :math:`x + N z`, minimum-norm, and
    locked. One SVD a step; nothing is decided or certified here (:func:`certify_hierarchy`
    does, with the rank decisions of :mod:`lexsdp_teach.linalg`). Shape ``(n,)``.
    """
    rho = math.sqrt(slack_weight)
    x = np.zeros(n)
    N = np.eye(n)
    if bounds is not None and (active.upper.any() or active.lower.any()):
        lower, upper = bounds
        H = _box_rows(n, active.upper, active.lower)
        h = np.concatenate([upper[active.upper], -lower[active.lower]])
        x, N = _least_squares_step(H, h, x, N)
    for k, lv in enumerate(levels):
        if N.shape[1] == 0:
            break
        if k and active.held[k - 1].any():
            prev = levels[k - 1]
            held = active.held[k - 1]
            x, N = _least_squares_step(prev.C[held], prev.d[held], x, N)
            if N.shape[1] == 0:
                break
        V = active.violated[k]
        A = np.vstack([lv.E, rho * lv.C[V]]) if V.any() else lv.E
        b = np.concatenate([lv.g, rho * lv.d[V]]) if V.any() else lv.g
        if A.shape[0]:
            x, N = _least_squares_step(A, b, x, N)
    return x


def _least_squares_step(A, b, x, N):
    r"""Step to the least squares of :math:`A(x + Nz) \approx b`; shrink :math:`N` to its kernel.

    The minimum-norm :math:`z`, by one SVD; rank relative to the largest row of :math:`A`
    (:data:`~lexsdp_teach.linalg.RANK_RTOL`: rows the levels above fixed are round-off).
    """
    AN = A @ N
    U, s, Vt = svd(AN, full_matrices=True)
    r = int(np.count_nonzero(s > RANK_RTOL * float(np.max(row_norms(A)))))
    if r:
        x = x + N @ (Vt[:r].T @ ((U[:, :r].T @ (b - A @ x)) / s[:r]))
    return x, N @ Vt[r:].T


@dataclasses.dataclass(frozen=True)
class HierarchyCertificate:
    """The outcome of :func:`certify_hierarchy`.

    Attributes
    ----------
    ok
        True when every level passed.
    reason
        Why the point failed, with the level's priority; empty when ``ok``.
    results
        One :class:`~lexsdp_teach.LevelResult` per level (when ``ok``; else those checked).
    active
        The point's :class:`ActiveSet`.
    release
        When a hold's multiplier has the wrong sign: that hold, ``("upper", i)``,
        ``("lower", i)`` (a bound on :math:`x_i`) or ``("held", k, j)`` (row ``j`` of the
        ``k``-th level's inequalities), to be let go; else None.
    retry
        False when no other point of the stack would pass either (a level of rows of very
        different norms, :data:`MIXED_SCALE_RATIO`): the cascade decides.
    """

    ok: bool
    reason: str
    results: list[LevelResult]
    active: ActiveSet | None
    release: tuple | None = None
    retry: bool = True


def certify_hierarchy(
    levels: list[Level],
    n: int,
    bounds,
    x: np.ndarray,
    *,
    slack_weight: float = 1.0,
    tol: float = LOCK_TOL,
    guessed: bool = False,
    stat_tol: float = STAT_TOL,
    attempt: str = "",
    status: str = "solved",
) -> HierarchyCertificate:
    r"""Check ``x`` against every level of the stack in one pass; see the module docstring.

    Parameters
    ----------
    levels
        The stack grouped by :func:`lexsdp_teach.tasks.group_levels`.
    n
        Number of unknowns.
    bounds
        Validated hard box ``(lower, upper)``, shapes ``(n,)``, or None.
    x
        The candidate, shape ``(n,)``.
    slack_weight
        :math:`\rho`.
    tol
        The cascade's lock tolerance: a row violated by more than ``tol`` (times
        :math:`\max(1, \|c\|)`) is locked as an equality.
    guessed
        True for a point no solver vouches for (:func:`active_set_point`'s): the decrement
        test forgives only round-off (:data:`~lexsdp_teach.certify.GUESS_FLOOR_RTOL`).
    stat_tol
        Stationarity required, relative (:data:`STAT_TOL`).
    attempt, status
        What the accepted levels' records say (``LevelResult.attempts``, ``.status``).

    Returns
    -------
    HierarchyCertificate
    """
    x = np.asarray(x, dtype=float)
    if x.shape != (n,) or not np.all(np.isfinite(x)):
        return HierarchyCertificate(False, "the point is not finite", [], None)
    rho = slack_weight
    xn = norm(x)
    feas, up, lo = _box_state(bounds, x, xn)
    if feas > FEAS_RTOL:
        return HierarchyCertificate(False, "the point violates the box", [], None)
    floor_rtol = GUESS_FLOOR_RTOL if guessed else COST_FLOOR_RTOL
    rows, mixed = _read_all(levels, x, xn, tol, rho)
    if mixed is not None:
        level, spread = mixed
        return HierarchyCertificate(
            False,
            f"level {level} holds rows whose norms differ by {spread:.1e}: left to the cascade",
            [],
            None,
            retry=False,
        )
    holds = _box_rows(n, up, lo) if (up.any() or lo.any()) else np.zeros((0, n))
    tags = [("upper", int(i)) for i in np.flatnonzero(up)]
    tags += [("lower", int(i)) for i in np.flatnonzero(lo)]
    N = None  # the identity until a level locks a row
    results: list[LevelResult] = []
    for i, lv in enumerate(levels):
        t0 = time.perf_counter()
        lr = rows[i]
        k = n if N is None else N.shape[1]
        record = LevelResult(lv.priority, lv.names, tasks=lv.tasks, slack_weight=rho, dof_before=k)
        # the level's rows in the free directions: its equality rows, and of its inequality
        # rows those in the cost or locked (which rows are constant is worked out when read)
        used = lr.model | lr.violated
        if N is None:
            EN, CN = lv.E, lv.C
            constant = (lr.e_norms == 0, lr.c_norms == 0)
        else:
            EN = reduce_rows(lv.E, N, lr.e_norms)[0]
            CN = np.zeros_like(lv.C, shape=(lv.C.shape[0], k))
            if lr.any_model or lr.any_violated:
                CN[used] = reduce_rows(lv.C[used], N, lr.c_norms[used])[0]
            constant = functools.partial(_constant_rows, lv, N, lr)
        strong = None
        if k == 0:
            record.status = "determined"
        else:
            HN = holds if N is None or not holds.shape[0] else reduce_rows(holds, N, None)[0]
            why, strong, stat, n_act, release = _check_level(
                lv, lr, EN, CN, HN, rho, xn, floor_rtol, stat_tol
            )
            if why:
                return HierarchyCertificate(
                    False,
                    f"level {lv.priority}: {why}",
                    results,
                    None,
                    tags[release] if release >= 0 else None,
                )
            record.status = status
            record.certificate = Certificate(True, feas, stat, n_act)
            record.attempts = [attempt] if attempt else []
        if isinstance(constant, tuple):
            record._set_row_masks(lv.eq_owner, lv.in_owner, *constant, lr.violated, lr.far)
        else:
            record._set_row_masks(lv.eq_owner, lv.in_owner, constant, None, lr.violated, lr.far)
        # Algorithm 1, lines 11-15: lock the level's rows, the violated ones and the holds it
        # needed; the rows that hold at x become holds of the levels below
        if k:
            parts, norms = [], []
            if EN.shape[0]:
                parts.append(EN)
                norms.append(lr.e_norms)
            if lr.any_violated:
                parts.append(CN[lr.violated])
                norms.append(lr.c_norms[lr.violated])
            if strong is not None:
                parts.append(HN[strong])
                norms.append(np.ones(int(strong.sum())))
            if parts:
                L = np.concatenate(parts) if len(parts) > 1 else parts[0]
                B, used = complement(L, np.concatenate(norms) if len(norms) > 1 else norms[0])
                if used:
                    N = B if N is None else N @ B
        if strong is not None:
            holds = holds[~strong]
            tags = [t for t, gone in zip(tags, strong.tolist(), strict=True) if not gone]
        if lr.any_held:
            holds = np.vstack([holds, lv.C[lr.held] / lr.c_norms[lr.held, None]])
            tags += [("held", i, int(j)) for j in np.flatnonzero(lr.held)]
        record.dof_after = n if N is None else N.shape[1]
        record.solve_time = time.perf_counter() - t0
        results.append(record)
    for record in results:
        record._source = (record._source[0], x, rho)
    active = ActiveSet(up, lo, tuple(r.violated for r in rows), tuple(r.held for r in rows))
    return HierarchyCertificate(True, "", results, active)


def _constant_rows(lv: Level, N: np.ndarray, lr) -> tuple[np.ndarray, np.ndarray]:
    """The rows whose value the locks above fixed, as :func:`~lexsdp_teach.linalg.reduce_rows`."""
    return reduce_rows(lv.E, N, lr.e_norms)[1], reduce_rows(lv.C, N, lr.c_norms)[1]


def _check_level(lv, lr, EN, CN, HN, rho, xn, floor_rtol, stat_tol):
    """One level's conditions.

    Returns ``(why, strong holds or None, stationarity, holds, the hold to let go or -1)``.
    """
    cost = lr.cost
    floor = (floor_rtol * (lr.nb + lr.nA * xn + math.sqrt(rho) * (lr.nd + lr.nC * xn))) ** 2
    n_act = HN.shape[0]
    if cost <= floor:  # nothing to lower: optimal, and no hold needed
        return "", None, 0.0, n_act, -1
    model = lr.model
    w = lr.s[model]
    grad = EN.T @ lr.r_e
    if lr.any_model:
        grad = grad + rho * (CN[model].T @ w)
    gscale = lr.nA * (lr.nA * xn + lr.nb) + rho * lr.nC * (lr.nC * xn + lr.nd)
    strong = None
    live = row_norms(HN) > 0 if n_act else None
    if n_act and live.any():
        H = HN[live]
        lam = _multipliers(H, grad)
        resid = grad + H.T @ lam
    else:
        n_act, resid = 0, grad
    stat = math.sqrt(float(resid @ resid))
    stat = stat / gscale if gscale > 0 else stat
    if stat > stat_tol:
        return f"KKT residual {stat:.1e} (above {stat_tol:g})", None, stat, n_act, -1
    if n_act:
        if np.any(lam < -STAT_RTOL * gscale):
            worst = int(np.flatnonzero(live)[np.argmin(lam)])
            why = "a hold has a negative multiplier: it should be let go"
            return why, None, stat, n_act, worst
        strong = np.zeros(n_act, dtype=bool)
        strong[np.flatnonzero(live)[lam > 1e3 * STAT_RTOL * gscale]] = True
        if not strong.any():
            strong = None
    # the model's best step on the face of the locks and the strong holds, in units of the cost
    srho = math.sqrt(rho)
    if lr.any_model:
        A_bar = np.vstack([EN, srho * CN[model]])
        r_bar = np.concatenate([lr.r_e, srho * w])
    else:
        A_bar, r_bar = EN, lr.r_e
    if A_bar.shape[0] == 0:
        return "", strong, stat, n_act, -1
    AZ = A_bar
    if strong is not None:
        Z, _ = complement(HN[strong], np.ones(int(strong.sum())))
        if Z.shape[1] == 0:
            return "", strong, stat, n_act, -1
        AZ = A_bar @ Z
    allowed = COST_RTOL * cost + floor
    if _decrement_within(AZ, r_bar, allowed):
        return "", strong, stat, n_act, -1
    m_norms = np.concatenate([lr.e_norms, srho * lr.c_norms[model]]) if lr.any_model else lr.e_norms
    decrement = _decrement(AZ, r_bar, m_norms)
    if decrement > allowed:
        return (
            f"a step along the active rows lowers the cost by {decrement:.3g} (of {cost:.3g})",
            strong,
            stat,
            n_act,
            -1,
        )
    return "", strong, stat, n_act, -1


def _multipliers(H: np.ndarray, grad: np.ndarray) -> np.ndarray:
    r"""A least-squares fit of :math:`H^\top\lambda \approx -\nabla f`.

    By the Cholesky factor of :math:`H H^\top` (a few holds, most often independent), else by
    an SVD-based least squares; any fit serves, since the residual it leaves is what is
    checked.
    """
    c, info = lapack.dpotrf(H @ H.T)
    if info == 0:
        lam, info = lapack.dpotrs(c, -(H @ grad))
        if info == 0 and np.all(np.isfinite(lam)):
            return lam
    return lstsq(H.T, -grad)


def _decrement(AZ: np.ndarray, r: np.ndarray, norms: np.ndarray) -> float:
    r"""The model's decrease :math:`\|P r\|^2`, :math:`P` the projector onto the range of ``AZ``.

    The rank is decided on the rows scaled to unit norm (by ``norms``, as
    :func:`~lexsdp_teach.linalg.rank_svd` does), from one SVD :math:`D^{-1} AZ = U \Sigma V^\top`;
    the range is then that of :math:`B = D\,U_{:r}`.
    """
    live = norms > 0
    if not live.any():
        return 0.0
    if not live.all():
        AZ, r, norms = AZ[live], r[live], norms[live]
    U, s, _ = svd(AZ / norms[:, None])
    rank = int(np.count_nonzero(s > RANK_RTOL))
    if rank == 0:
        return 0.0
    if rank == AZ.shape[0]:  # independent rows: their range is everything
        return float(r @ r)
    B = norms[:, None] * U[:, :rank]
    # ||P r||^2 = p^T (B^T B)^{-1} p with p = B^T r, by Cholesky where B is well conditioned
    # (rows of like norms), else by an orthonormal basis of B from a QR factorisation
    c, info = lapack.dpotrf(B.T @ B)
    if info == 0 and np.min(np.abs(np.diagonal(c))) > 1e-3 * np.max(np.abs(np.diagonal(c))):
        y, info = lapack.dpotrs(c, B.T @ r)
        if info == 0:
            return float((B.T @ r) @ y)
    proj = np.linalg.qr(B)[0].T @ r
    return float(proj @ proj)


def _decrement_within(AZ: np.ndarray, r: np.ndarray, allowed: float) -> bool:
    r"""True if :math:`\min_u \|r + AZ\,u\|^2 \ge \|r\|^2 -` ``allowed``, shown cheaply.

    The decrease is :math:`p^\top (G^+) p` with :math:`p = (AZ)^\top r` and
    :math:`G = (AZ)^\top AZ`, at most :math:`\|p\|^2/\mu` when :math:`G \succeq \mu I`. A
    Cholesky factorisation of :math:`G - \mu I`, with :math:`\mu = \|p\|^2/` ``allowed`` plus a
    margin for its own round-off, succeeds only if that holds. False means "not shown" (the
    SVD then decides), never "too large".
    """
    if AZ.shape[0] < AZ.shape[1]:  # G is singular; the decrease is at most ||r||^2
        return float(r @ r) <= allowed
    p = AZ.T @ r
    pp = float(p @ p)
    if pp == 0.0:
        return True
    if allowed <= 0.0:
        return False
    G = AZ.T @ AZ
    margin = 1e-12 * float(np.trace(G)) * G.shape[0]
    G.flat[:: G.shape[0] + 1] -= pp / allowed + margin
    _, info = lapack.dpotrf(G)
    return info == 0


class _Rows(NamedTuple):
    r_e: np.ndarray
    s: np.ndarray
    e_norms: np.ndarray
    c_norms: np.ndarray
    violated: np.ndarray
    held: np.ndarray
    far: np.ndarray
    model: np.ndarray
    any_violated: bool
    any_held: bool
    any_model: bool
    cost: float
    nA: float
    nb: float
    nC: float
    nd: float


def _spread(norms: np.ndarray) -> float:
    """The largest over the smallest nonzero norm (1 when there is none)."""
    values = norms[norms > 0]
    return float(values.max() / values.min()) if values.size else 1.0


def _read_all(
    levels: list[Level], x: np.ndarray, xn: float, tol: float, rho: float
) -> tuple[list[_Rows], tuple[int, float] | None]:
    """Residuals, norms and the row classes of every level at ``x``, computed stack-wide.

    Also the first level (priority, spread) whose rows that can be active have norms more
    than :data:`MIXED_SCALE_RATIO` apart, or None.
    """
    E = np.concatenate([lv.E for lv in levels])
    g = np.concatenate([lv.g for lv in levels])
    C = np.concatenate([lv.C for lv in levels])
    d = np.concatenate([lv.d for lv in levels])
    r_e = E @ x - g
    e_norms = row_norms(E)
    c_norms = row_norms(C)
    finite = np.isfinite(d)
    s = np.where(finite, C @ x - np.where(finite, d, 0.0), -np.inf)
    violated = finite & (s > tol * np.maximum(1.0, c_norms))
    d_abs = np.abs(d)
    held = finite & ~violated & (s >= -ACTIVE_RTOL * (c_norms * (1.0 + xn) + d_abs))
    held &= c_norms > 0
    live = e_norms > 0
    # the cascade's rule: cascade.stack_scale (1 + the largest |g|/|e|, here stack-wide) + |x|
    scale = 1.0 + xn
    if live.any():
        scale += float(np.max(np.abs(g[live]) / e_norms[live]))
    far = ~finite | far_rows(-s, c_norms, scale)
    model = s > 0
    w = np.where(model, s, 0.0)
    ce = np.cumsum([0] + [lv.E.shape[0] for lv in levels])
    cc = np.cumsum([0] + [lv.C.shape[0] for lv in levels])
    mixed = None
    active_norms = np.where(finite, c_norms, 0.0)
    if _spread(np.concatenate((e_norms, active_norms))) > MIXED_SCALE_RATIO:  # which level
        for i, lv in enumerate(levels):
            spread = _spread(
                np.concatenate((e_norms[ce[i] : ce[i + 1]], active_norms[cc[i] : cc[i + 1]]))
            )
            if spread > MIXED_SCALE_RATIO:
                mixed = (lv.priority, spread)
                break

    def per_level(columns, cuts):  # each column summed over each level's rows: (levels, k)
        # each level's own sum: a difference of running sums would lose a level's cost below
        # the round-off of the costs above it (0.25 after 1e40 read as 0, and passed)
        padded = np.concatenate((columns, np.zeros((1, columns.shape[1]))))
        sums = np.add.reduceat(padded, cuts[:-1], axis=0)
        sums[cuts[1:] == cuts[:-1]] = 0.0  # reduceat gives an empty level its next row
        return sums

    in_cost = model | held  # violated or on the boundary: a row that holds adds nothing
    e_sums = per_level(np.stack([r_e**2, e_norms**2, g**2], axis=1), ce)
    c_sums = per_level(
        np.stack(
            [
                w**2,
                np.where(in_cost, c_norms**2, 0.0),
                np.where(in_cost, d, 0.0) ** 2,
                violated,
                held,
                model,
            ],
            axis=1,
        ).astype(float),
        cc,
    )
    cost = e_sums[:, 0] + rho * c_sums[:, 0]
    nA, nb = np.sqrt(e_sums[:, 1]), np.sqrt(e_sums[:, 2])
    nC, nd = np.sqrt(c_sums[:, 1]), np.sqrt(c_sums[:, 2])
    counts = c_sums[:, 3:] > 0
    scalars = zip(cost.tolist(), nA.tolist(), nb.tolist(), nC.tolist(), nd.tolist(), strict=True)
    ce, cc, counts = ce.tolist(), cc.tolist(), counts.tolist()
    out = []
    for i, (cost_i, nA_i, nb_i, nC_i, nd_i) in enumerate(scalars):
        a, b, c0, c1 = ce[i], ce[i + 1], cc[i], cc[i + 1]
        any_v, any_h, any_m = counts[i]
        out.append(
            _Rows(
                r_e[a:b],
                s[c0:c1],
                e_norms[a:b],
                c_norms[c0:c1],
                violated[c0:c1],
                held[c0:c1],
                far[c0:c1],
                model[c0:c1],
                any_v,
                any_h,
                any_m,
                cost_i,
                nA_i,
                nb_i,
                nC_i,
                nd_i,
            )
        )
    return out, mixed


ACTIVE_SET_TRIES = 3
"""Candidates a one-pass solve tries: the point of the active set given, then, while the
point leaves the box or meets rows the set missed, the point of the active set read off it."""


def solve_in_one_pass(
    levels: list[Level],
    n: int,
    bounds,
    x: np.ndarray | None,
    method: str,
    backend: str | None,
    slack_weight: float,
    tol: float,
    source: str,
    t_start: float,
    active: ActiveSet | None = None,
) -> Solution | None:
    r"""The stack solved without the cascade, if a point for every level certifies in one pass.

    ``x`` (a hierarchical solver's point) is checked by :func:`certify_hierarchy`; if it is not
    exact to round-off, the point of its own active set (:func:`active_set_point`) is. With
    ``x`` None, the point of ``active`` (the previous step's) is. Where the certificate finds
    a hold to let go, the set without it is tried next; where the point leaves the box or
    reaches rows the active set missed, the active set read off it (up to
    :data:`ACTIVE_SET_TRIES` points: a few steps of a primal active-set method). None when
    nothing certifies: the cascade decides.

    Parameters
    ----------
    levels, n, bounds
        The stack, as for :func:`certify_hierarchy`.
    x
        A point for the whole stack, shape ``(n,)``, or None.
    method, backend
        Recorded in the :class:`~lexsdp_teach.Solution`.
    slack_weight, tol
        :math:`\rho` and the lock tolerance, as for :func:`certify_hierarchy`.
    source
        What produced the candidate, for the records' ``attempts``.
    t_start
        ``time.perf_counter()`` when the step began (the solution's ``solve_time``).
    active
        The active set to start from when ``x`` is None.

    Returns
    -------
    Solution or None
        Its ``info["active_set"]`` is the certified point's :class:`ActiveSet`.
    """
    options = {"slack_weight": slack_weight, "tol": tol}
    if x is not None:
        attempt = f"{source}, certified in one pass"
        cert = certify_hierarchy(levels, n, bounds, x, attempt=attempt, **options)
        if cert.ok:
            return _solution_of(cert, x, method, backend, t_start)
        if not cert.retry:
            return None
        active = active_set_of(levels, bounds, x, tol)
    attempt = (
        f"{source}, polished on its active set and certified in one pass"
        if x is not None
        else f"{source}, solved and certified in one pass"
    )
    for _ in range(ACTIVE_SET_TRIES if active is not None else 0):
        point = active_set_point(levels, n, bounds, active, slack_weight)
        cert = certify_hierarchy(
            levels,
            n,
            bounds,
            point,
            guessed=True,
            attempt=attempt,
            status="solved" if x is not None else "analytic",
            **options,
        )
        if cert.ok:
            return _solution_of(cert, point, method, backend, t_start)
        if not (cert.retry and np.all(np.isfinite(point))):
            return None
        found = (
            _without_hold(active, cert.release)
            if cert.release is not None
            else active_set_of(levels, bounds, point, tol)
        )
        if _same_active_set(found, active):
            return None
        active = found
    return None


def _without_hold(active, hold: tuple):
    """``active`` less one hold (a :attr:`~lexsdp_teach.hierarchy.HierarchyCertificate.release`)."""
    upper, lower = active.upper.copy(), active.lower.copy()
    held = list(active.held)
    if hold[0] == "upper":
        upper[hold[1]] = False
    elif hold[0] == "lower":
        lower[hold[1]] = False
    else:
        held[hold[1]] = held[hold[1]].copy()
        held[hold[1]][hold[2]] = False
    return dataclasses.replace(active, upper=upper, lower=lower, held=tuple(held))


def _same_active_set(a, b) -> bool:
    return all(
        np.array_equal(u, v)
        for u, v in zip(
            (a.upper, a.lower, *a.violated, *a.held),
            (b.upper, b.lower, *b.violated, *b.held),
            strict=True,
        )
    )


def _solution_of(cert, x, method, backend, t_start) -> Solution:
    sol = Solution(
        x=x,
        levels=cert.results,
        method=method,
        backend=backend,
        solve_time=time.perf_counter() - t_start,
    )
    sol.info["one_pass"] = True
    sol.info["active_set"] = cert.active
    return sol
