r"""The certificate every level's answer must pass before it is called solved.

A level of the cascade (thesis (44), (47), (112)) minimises, over the reduced unknowns
:math:`z`,

.. math:: f(z) = \|A z - b\|^2 + \rho\,\|\max(C z - d, 0)\|^2
          \quad\text{s.t.}\quad C_h z \le d_h,\;\; E_l z = g_l .

With the slacks at their optimum :math:`w = \max(Cz - d, 0)`, :math:`f` is convex and
continuously differentiable, with gradient
:math:`\nabla f = 2A^\top(Az - b) + 2\rho\,C^\top w`. For a convex problem the KKT conditions

.. math:: \nabla f(z) + C_{h,\mathcal A}^\top \mu + E_l^\top \nu = 0,\qquad \mu \ge 0,

on the hard rows :math:`\mathcal A` active at :math:`z`, together with feasibility, are
sufficient: they *prove* :math:`z` optimal, whatever produced it. :func:`certify_level` checks
exactly that, with tolerances relative to the data: the *face decrement* — how much the best
step keeping the active rows active would lower the cost, as far as that step stays feasible,
at most :data:`COST_RTOL` of it (a test in units of the cost, which nearly parallel rows cannot
fool: there a small gradient may hide a large suboptimality) — feasibility of every hard row
and lock (:data:`FEAS_RTOL` of :math:`\|c\|(1 + \|z\| + \|x_0\|) + |d|`), and the
stationarity residual (:data:`STAT_RTOL` of the size of the gradient's terms). The multipliers
come from a non-negative least-squares fit on the rows scaled to unit norm (a QR/SVD-based
solve, never normal equations).

A hard row whose multiplier is clearly positive is active at *every* optimum of the level
(the multiplier set of a convex QP is shared by all its optimal points), so the cascade may lock
it as an equality: :attr:`Certificate.binding`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from .linalg import complement, independent_rows_solve, lstsq, norm, rank_svd, row_norms
from .problems import LevelProblem

__all__ = [
    "Certificate",
    "certify_level",
    "data_scales",
    "DataScales",
    "FEAS_RTOL",
    "STAT_RTOL",
    "COST_RTOL",
    "ACTIVE_RTOL",
]

FEAS_RTOL = 1e-9
r"""A hard row :math:`c^\top z \le d` holds if :math:`c^\top z - d \le` ``FEAS_RTOL``
:math:`(\|c\|(1 + \|z\| + \|x_0\|) + |d|)`; a lock likewise, on :math:`|e^\top z - g|`
(ten times)."""
STAT_RTOL = 1e-7
r"""The KKT residual must be below ``STAT_RTOL`` times the size of the gradient's terms,
:math:`2\|A\|_F(\|A\|_F s + \|b\|) + 2\rho\|C\|_F(\|C\|_F s + \|d\|)`,
:math:`s = \|z\| + \|x_0\|`, with :math:`C, d` the inequality rows violated or on their
boundary (a row that holds strictly is no term of the cost, however large it is). A point
off the optimum by :math:`\delta` has a residual of
about :math:`\|A^\top A\|\,\delta`; polished points reach 1e-14,
interior-point points 1e-9 to 1e-11 (QP) and 1e-5 (SDP, the square root of its tolerance)."""
COST_RTOL = 1e-9
r"""The best step along the active rows may lower the level's cost by at most this fraction of
it (plus round-off): the test that catches wrong points on ill-conditioned levels."""
ACTIVE_RTOL = 1e-7
"""A hard row whose slack is below this fraction of its scale counts as active."""
_TINY = np.finfo(float).tiny


@dataclass(frozen=True)
class Certificate:
    r"""The outcome of :func:`certify_level`.

    Attributes
    ----------
    ok
        True when the point is feasible and satisfies the KKT conditions to tolerance.
    feasibility
        Largest violation of a hard row or lock, relative to its scale (:data:`FEAS_RTOL`).
    stationarity
        KKT residual relative to the gradient's scale (:data:`STAT_RTOL`).
    active
        Number of hard rows active at the point.
    reason
        Why the point failed, empty when ``ok``.
    binding
        Hard rows with a clearly positive multiplier, boolean ``(s,)``.
    release
        An active hard row that the point should let go (its multiplier has the wrong sign in
        units of the cost), or -1.
    """

    ok: bool
    feasibility: float
    stationarity: float
    active: int = 0
    reason: str = ""
    binding: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool), repr=False)
    release: int = -1

    def describe(self) -> str:
        """Return a one-line account of what was checked."""
        verdict = "certified" if self.ok else f"not certified ({self.reason})"
        return (
            f"{verdict}: feasibility {self.feasibility:.1e} (<= {FEAS_RTOL:g}), "
            f"KKT residual {self.stationarity:.1e} (<= {STAT_RTOL:g}), "
            f"{self.active} active hard rows"
        )


class DataScales:
    """Norms of a level problem's data, computed once per problem.

    The polish certifies the same problem several times.
    """

    __slots__ = ("C_rows", "Ch_rows", "El_rows", "nA", "nC", "nb", "nd", "nx0")

    def __init__(self, problem: LevelProblem) -> None:
        self.C_rows = row_norms(problem.C)
        self.Ch_rows = row_norms(problem.C_hard)
        self.El_rows = row_norms(problem.E_lock)
        self.nA, self.nC = norm(problem.A.ravel()), norm(problem.C.ravel())
        self.nb, self.nd = norm(problem.b), norm(problem.d)
        self.nx0 = norm(problem.x0)


def data_scales(problem: LevelProblem) -> DataScales:
    """The norms of the problem's data (rows of ``C``, ``C_hard``, ``E_lock``; ``A``, ``b``...)."""
    # kept on the problem while it holds the same arrays (held here, so no id is reused)
    arrays = (
        problem.A,
        problem.b,
        problem.C,
        problem.d,
        problem.C_hard,
        problem.E_lock,
        problem.x0,
    )
    found = problem.__dict__.get("_scales")
    if found is None or any(a is not b for a, b in zip(found[0], arrays, strict=True)):
        found = problem.__dict__["_scales"] = (arrays, DataScales(problem))
    return found[1]


def _nonneg_fit(M: np.ndarray, rhs: np.ndarray, n_sign: int) -> np.ndarray:
    r"""Least squares :math:`M y \approx rhs` with :math:`y_i \ge 0` for the first ``n_sign``."""
    if M.shape[1] == 0:
        return np.zeros(0)
    y = lstsq(M, rhs)
    if n_sign == 0 or np.all(y[:n_sign] >= 0):
        return y
    free = M[:, n_sign:]
    split = np.hstack([M[:, :n_sign], free, -free])
    try:
        v = scipy.optimize.nnls(split, rhs, maxiter=50 * split.shape[1])[0]
    except RuntimeError:  # nnls did not converge: fall back to the signed fit
        return y
    return np.concatenate(
        [v[:n_sign], v[n_sign : n_sign + free.shape[1]] - v[n_sign + free.shape[1] :]]
    )


def _model(
    problem: LevelProblem,
    z: np.ndarray,
    Az: np.ndarray,
    Cz: np.ndarray,
    in_model: np.ndarray,
    drop: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    r"""The least-squares model of the level cost near ``z``: :math:`(\bar A, r)`.

    The level's rows, and its own inequality rows violated or on their boundary (``in_model``,
    see :func:`_in_model`; scaled by :math:`\sqrt\rho`) as two-sided squares, less the rows
    ``drop``.
    """
    rho = np.sqrt(problem.slack_weight)
    res = Cz - problem.d
    v = in_model & ~drop if drop is not None else in_model
    if not v.any():
        return problem.A, Az - problem.b
    return np.vstack([problem.A, rho * problem.C[v]]), np.concatenate(
        [Az - problem.b, rho * res[v]]
    )


def _face_decrement(
    problem: LevelProblem,
    z: np.ndarray,
    Az: np.ndarray,
    Cz: np.ndarray,
    in_model: np.ndarray,
    G_hard: np.ndarray,
    G_lock: np.ndarray,
    drop: np.ndarray | None = None,
) -> tuple[float, np.ndarray | None]:
    r"""How much the best step that keeps the active hard rows and locks lowers the level's cost.

    The model of the cost near :math:`z` holds the level's rows and its own inequality rows that
    are violated or on their boundary, as two-sided squares: it is at least the true cost (a soft
    row's slack is :math:`\max(0, r)`) and equal to it at :math:`z` to first order, so a step it
    finds downhill is downhill for the level too, whichever side of a boundary it goes. It is the
    least squares :math:`\|\bar A z - \bar b\|^2`; over steps :math:`Z u` in the null space of
    the active hard rows and the locks its decrease is
    :math:`\|r\|^2 - \min_u \|r + \bar A Z u\|^2`, computed by SVDs with the relative rank of
    :mod:`lexsdp_teach.linalg`. It is zero at an optimum; unlike the gradient, it is measured in
    units of the cost, so rows nearly parallel to one another (a small gradient, a large
    suboptimality) cannot hide a wrong point.

    ``in_model``: the level's inequality rows in the model (:func:`_in_model`); ``drop``: those
    left out of it all the same, boolean ``(q,)`` (see :func:`_release_gain`). Returns the
    decrease and that best step, shape ``(k,)`` (None when there is no step).
    """
    A_bar, r = _model(problem, z, Az, Cz, in_model, drop)
    if A_bar.shape[0] == 0:
        return 0.0, None
    G = np.vstack([G_hard, G_lock])
    AZ, Z = A_bar, None
    if G.shape[0]:
        Z, _ = complement(G, row_norms(G))
        if Z.shape[1] == 0:
            return 0.0, None
        AZ = A_bar @ Z
    if AZ.shape[1] == 0:
        return 0.0, None
    # the decrease is the part of r in the range of A Z: |U_k^T r|^2 over its rank k, decided
    # on the rows scaled to unit norm as every rank decision (the polish's included); rows
    # that are independent have the whole space as range
    model_norms = row_norms(A_bar)
    rank = None
    if AZ.shape[0] <= AZ.shape[1] and np.all(model_norms > 0):
        solved, rank = independent_rows_solve(AZ, r, model_norms)
        if solved is not None:
            return float(r @ r), -(solved if Z is None else Z @ solved)
    found = rank_svd(AZ, model_norms, rank)
    if found is None:
        return 0.0, None
    rank, U, s, Vt = found
    if rank == 0:
        return 0.0, None
    proj = U[:, :rank].T @ r
    step = -(Vt[:rank].T @ (proj / s[:rank]))
    if Z is not None:
        step = Z @ step
    if rank == AZ.shape[0]:  # the rows are independent: their range is everything
        return float(r @ r), step
    return float(proj @ proj), step


def _in_model(problem: LevelProblem, z: np.ndarray, res: np.ndarray) -> np.ndarray:
    """The level's own inequality rows violated or on their boundary at ``z``, boolean ``(q,)``.

    ``res``: :math:`C z - d`.
    """
    sc = data_scales(problem)
    scale = sc.C_rows * (1.0 + norm(z) + sc.nx0) + np.abs(problem.d)
    return (res > 0) | (np.abs(res) <= ACTIVE_RTOL * scale)


def _release_gain(
    problem: LevelProblem,
    z: np.ndarray,
    Az: np.ndarray,
    Cz: np.ndarray,
    in_model: np.ndarray,
    active: np.ndarray,
    weak: np.ndarray,
    tol: float,
) -> tuple[float, str, int]:
    r"""The largest cost decrease from letting one row on its boundary go inwards.

    A multiplier is in units of the gradient; where a level's rows are nearly parallel the
    gradient is tiny while the cost it hides is not, so a sign within the stationarity
    tolerance may still hold the point on a face that is not optimal. Two kinds of rows hold
    it there: an active hard row in ``weak`` (multiplier not clearly positive), and one of the
    level's own inequality rows on its boundary, which the model of :func:`_face_decrement`
    counts as a two-sided square. For each, the best step :math:`u` of the model without that
    hold (the hard row out of the face, the own row out of the cost) is computed; if it moves
    the row inwards (:math:`c_j^\top u < 0`) the model without the hold is an upper bound of
    the cost along :math:`t u`, and convexity gives a decrease of at least
    :math:`t\,\delta_j`, with :math:`t \le 1` the largest step that keeps the inactive hard
    rows and the level's satisfied rows satisfied. Returns that decrease, the kind of row
    (``"hard"``, ``"own"``) and its index; ``(0.0, "", -1)`` if no row gains.

    First every hold is let go at once: that model is below each one-hold model and its face
    holds theirs, so if its decrease is within ``tol`` so is every one's, and the rows need
    not be tried one by one (the common case, at the price of one least squares).
    """
    Ch, dh, El, C = problem.C_hard, problem.d_hard, problem.E_lock, problem.C
    slack_h, slack_c = dh - Ch @ z, problem.d - Cz
    best: tuple[float, str, int] = (0.0, "", -1)
    own = in_model & (slack_c >= 0)
    if not (weak.any() or own.any()):
        return best
    if _face_decrement(problem, z, Az, Cz, in_model, Ch[active & ~weak], El, drop=own)[0] <= tol:
        return best
    holds = [("hard", int(j)) for j in np.flatnonzero(weak)]
    holds += [("own", int(j)) for j in np.flatnonzero(own)]
    for kind, j in holds:
        if kind == "hard":
            keep = active.copy()
            keep[j] = False
            dec, u = _face_decrement(problem, z, Az, Cz, in_model, Ch[keep], El)
            row = Ch[j]
        else:
            alone = np.zeros(C.shape[0], dtype=bool)
            alone[j] = True
            dec, u = _face_decrement(problem, z, Az, Cz, in_model, Ch[active], El, drop=alone)
            row = C[j]
        if u is None or dec <= best[0] or row @ u >= 0:
            continue
        t = _step_limit(u, ((Ch, slack_h, ~active), (C, slack_c, ~in_model)))
        if t * dec > best[0]:
            best = (t * dec, kind, j)
    if best[0] <= tol:  # no one hold gains alone: all of them together, if the step can
        found = _inward_step(problem, z, Az, Cz, in_model, Ch[active & ~weak], own, Ch[weak])
        if found is not None:
            dec, u = found
            t = _step_limit(u, ((Ch, slack_h, ~active), (C, slack_c, ~in_model)))
            best = max(best, (t * dec, "holds", -1))
    return best


def _step_limit(u: np.ndarray, groups) -> float:
    """The largest ``t <= 1`` keeping every ``(M, slack, mask)`` row satisfied along ``t u``."""
    t = 1.0
    for M, slack, rows in groups:
        rate = M[rows] @ u
        out = rate > 0
        if out.any():
            t = min(t, float(np.min(np.maximum(slack[rows][out], 0.0) / rate[out])))
    return t


def _inward_step(
    problem: LevelProblem,
    z: np.ndarray,
    Az: np.ndarray,
    Cz: np.ndarray,
    in_model: np.ndarray,
    G_face: np.ndarray,
    own: np.ndarray,
    released: np.ndarray,
) -> tuple[float, np.ndarray] | None:
    r"""The decrease of the model with every hold let go, if one of its best steps goes inwards.

    The best steps of the relaxed model (the hard rows ``released`` out of the face, the own
    rows ``own`` out of the cost) form :math:`u_0 + N w` with :math:`N` the null space of the
    model's rows on the face; a small linear programme looks for one that moves every released
    row inwards (:math:`c_j^\top u \le 0`). Returns ``(decrease, step)`` or None.
    """
    A_bar, r = _model(problem, z, Az, Cz, in_model, own)
    G = np.vstack([G_face, problem.E_lock])
    Z, _ = complement(G, row_norms(G))
    if A_bar.shape[0] == 0 or Z.shape[1] == 0:
        return None
    AZ = A_bar @ Z
    model_norms = row_norms(A_bar)
    found = rank_svd(AZ, model_norms)
    if found is None or found[0] == 0:
        return None
    rank, U, s, Vt = found
    proj = U[:, :rank].T @ r
    u0 = Z @ (-(Vt[:rank].T @ (proj / s[:rank])))
    N = Z @ complement(AZ, model_norms)[0]
    R = np.vstack([released, problem.C[own]])
    norms = row_norms(R)
    norms[norms == 0] = 1.0
    R = R / norms[:, None]
    lead = R @ u0
    if N.shape[1] == 0 or np.all(lead <= 0):
        return (float(proj @ proj), u0) if np.all(lead <= 0) else None
    # min t  s.t.  R u0 + R N y <= t,  |y| <= a generous multiple of the step's size
    RN = R @ N
    m = N.shape[1]
    span = 1e3 * (1.0 + norm(u0))
    lp = scipy.optimize.linprog(
        np.r_[np.zeros(m), 1.0],
        A_ub=np.hstack([RN, -np.ones((R.shape[0], 1))]),
        b_ub=-lead,
        bounds=[(-span, span)] * m + [(-1.0, None)],
        method="highs",
    )
    if lp.status != 0 or lp.x[-1] > 0:
        return None
    return float(proj @ proj), u0 + N @ lp.x[:m]


COST_FLOOR_RTOL = 1e-10
"""Residual error, relative to the sizes of the data and of the point, below which a cost
decrease counts as round-off (its square is the floor of the decrement test)."""

GUESS_FLOOR_RTOL = 1e-12
"""The same for a point guessed without a solver (the shortcut's active-set try): no solver
vouches for it, so only round-off is forgiven."""


def certify_level(problem: LevelProblem, z: np.ndarray, guessed: bool = False) -> Certificate:
    r"""Check that ``z`` is an optimum of the level ``problem``; see the module docstring.

    Parameters
    ----------
    problem
        The level, reduced unknowns :math:`z \in \mathbb{R}^k`.
    z
        The candidate, shape ``(k,)``.
    guessed
        True for a point no converged solver vouches for (the shortcut's active-set try, a
        solver that stopped early): the decrement test then forgives only round-off
        (:data:`GUESS_FLOOR_RTOL` instead of :data:`COST_FLOOR_RTOL`).

    Returns
    -------
    Certificate
    """
    if not np.isfinite(z).all():
        return Certificate(False, np.inf, np.inf, reason="the point is not finite")
    # sizes of the point in the full unknowns, so that scales do not vanish where the level
    # is met exactly at z = 0 (its reduced rhs is then round-off)
    sc = data_scales(problem)
    zn = norm(z) + sc.nx0
    feas = 0.0
    Ch, dh = problem.C_hard, problem.d_hard
    s = Ch.shape[0]
    active = np.zeros(s, dtype=bool)
    if s:
        scale_h = sc.Ch_rows * (1.0 + zn) + np.abs(dh) + _TINY
        rel = (Ch @ z - dh) / scale_h
        feas = max(feas, float(np.max(rel)))
        active = rel >= -ACTIVE_RTOL
    El, gl = problem.E_lock, problem.g_lock
    if El.shape[0]:
        scale_l = sc.El_rows * (1.0 + zn) + np.abs(gl) + _TINY
        feas = max(feas, float(np.max(np.abs(El @ z - gl) / scale_l)) / 10.0)
    if feas > FEAS_RTOL:
        return Certificate(
            False, feas, np.nan, int(active.sum()), reason="a hard row or lock is violated"
        )
    rho = problem.slack_weight
    Az, Cz = problem.A @ z, problem.C @ z
    w = np.maximum(Cz - problem.d, 0.0)
    grad = 2.0 * (problem.A.T @ (Az - problem.b)) + 2.0 * rho * (problem.C.T @ w)
    # the scales of the terms of the cost: the level's rows and its inequality rows violated or
    # on their boundary (a row that holds strictly adds nothing, however large it is)
    in_cost = _in_model(problem, z, Cz - problem.d)
    nA = sc.nA
    nC = norm(sc.C_rows[in_cost]) if in_cost.any() else 0.0
    nd = norm(problem.d[in_cost]) if in_cost.any() else 0.0
    gscale = 2.0 * nA * (nA * zn + sc.nb) + 2.0 * rho * nC * (nC * zn + nd)
    n_act = int(active.sum())
    decrement, step = _face_decrement(problem, z, Az, Cz, in_cost, Ch[active], El)
    floor_rtol = GUESS_FLOOR_RTOL if guessed else COST_FLOOR_RTOL
    cost = float((Az - problem.b) @ (Az - problem.b)) + rho * float(w @ w)
    floor = (floor_rtol * (sc.nb + nA * zn + math.sqrt(rho) * (nd + nC * zn))) ** 2
    if decrement > COST_RTOL * cost + floor and step is not None:
        # only the part of the step before the first inactive hard row or satisfied own row
        # counts: there the model is still above the cost, and it falls by Δ t (2 - t) at t.
        # A row of round-off (6e-17 from cos(pi/2)) with a residual would else "lower" the cost
        # by a step of 1e15 through the box, and refuse every point of the level.
        t = _step_limit(step, ((Ch, dh - Ch @ z, ~active), (problem.C, problem.d - Cz, ~in_cost)))
        decrement *= t * (2.0 - t)
    if decrement > COST_RTOL * cost + floor:
        return Certificate(
            False,
            feas,
            np.nan,
            n_act,
            reason=(
                f"a step along the active rows lowers the cost by {decrement:.3g} (of {cost:.3g})"
            ),
            binding=np.zeros(s, dtype=bool),
        )
    gnorm = float(np.sqrt(grad @ grad))
    binding = np.zeros(s, dtype=bool)
    if gnorm <= 1e-3 * STAT_RTOL * gscale or (n_act == 0 and El.shape[0] == 0):
        # No multiplier needed, or none available: the decrement above, taken over every
        # direction, has certified stationarity (in units of the cost) but for the holds that
        # the release test below looks at.
        stat = gnorm / gscale if gscale > 0 else gnorm
        ok = stat <= STAT_RTOL or n_act + El.shape[0] == 0
    else:
        G = np.vstack([Ch[active], El])
        norms = row_norms(G)
        norms[norms == 0] = 1.0
        mult = _nonneg_fit((G / norms[:, None]).T, -grad, n_act)
        resid = grad + (G / norms[:, None]).T @ mult if G.shape[0] else grad
        stat = norm(resid) / gscale if gscale > 0 else norm(resid)
        if n_act:
            binding[np.flatnonzero(active)[mult[:n_act] > 1e3 * STAT_RTOL * gscale]] = True
        ok = stat <= STAT_RTOL
    if ok:
        tol = COST_RTOL * cost + floor
        gain, kind, row = _release_gain(problem, z, Az, Cz, in_cost, active, active & ~binding, tol)
        if gain > tol:
            what = {
                "hard": f"active hard row {row}",
                "own": f"the level's inequality row {row}",
                "holds": "the rows held on their boundary",
            }[kind]
            return Certificate(
                False,
                feas,
                stat,
                n_act,
                reason=(f"letting {what} go inwards lowers the cost by {gain:.3g} (of {cost:.3g})"),
                binding=binding,
                release=row if kind == "hard" else -1,
            )
    return Certificate(
        bool(ok),
        feas,
        stat,
        n_act,
        reason="" if ok else "the KKT conditions do not hold",
        binding=binding,
    )
