r"""Algorithm 1's loop, shared by the lexicographic QP and the lexicographic SDP.

Levels are solved in priority order. After a level with optimum :math:`x^*`:

* its equality rows are locked at the value they reached, :math:`E x = E x^*` (line 11;
  thesis (40));
* each inequality row that holds at :math:`x^*` (within ``tol``) is kept as a hard
  inequality for the levels below (line 13, (45)); to stay feasible despite round-off it is
  kept as :math:`c_k^\top x \le \max(d_k,\; c_k^\top x^*)`;
* each violated row is locked as the equality :math:`c_k^\top x = c_k^\top x^*` (line 15):
  the slack :math:`w_k > 0` it reached is then preserved exactly — at the optimum
  :math:`w_k = c_k^\top x^* - d_k`, and any optimal point of the level has the same
  :math:`w^*` because the cost is strictly convex in :math:`(E x, w)`.

Row by row, as the thesis insists. The locked equalities are either *eliminated*
(``eliminate=True``, the default): the levels below work in :math:`x = x^* + N z` with
:math:`N` an orthonormal basis of the null space of all locked rows, so the locks hold exactly
and every later problem is smaller; or passed to the solver as equality constraints
(``eliminate=False``), which is Algorithm 1 to the letter.

Interior-point solvers stop at a tolerance; the epigraph SDP recovers :math:`x` only to about
the square root of it. ``polish=True`` (the default) therefore re-solves each level's KKT
system on the active set the solver found, and keeps the polished point only if it satisfies
the KKT conditions, which certify it optimal (a wrong guess of the active set is rejected, and
the solver's point is kept). The certificate does two more jobs: a solver that stopped early
(iteration limit, slow progress) is accepted when its point polishes to a certified optimum,
and hard rows with a positive multiplier, active at every optimum of the level, are locked as
equalities, so the levels below keep an interior for interior-point solvers.

Tolerances: the Clarabel backend asks for 1e-10 gaps and residuals; with polishing, the
lexicographic QP and SDP agree to about 1e-9 on the test stacks, where without it the SDP's
:math:`x` is off by about 1e-5 to 1e-7 (the square root of the solver's tolerance).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import scipy.linalg

from ..errors import InfeasibleError, SolverError
from ..linalg import SV_CUTOFF, null_space, pinv
from ..problems import LevelProblem
from ..solution import LevelResult, Solution
from ..tasks import Level

__all__ = ["run_cascade", "bound_rows", "polish_level", "level_results"]

LOCK_TOL = 1e-7
"""Default: an inequality row violated by more than this is locked as an equality."""


def bound_rows(bounds, n: int) -> tuple[np.ndarray, np.ndarray, list[str]]:
    r"""Return the box :math:`l \le x \le u` as rows :math:`[I; -I] x \le [u; -l]`.

    Only finite entries give rows; each row comes with a label. Shapes ``(s, n)``, ``(s,)``.
    """
    if bounds is None:
        return np.zeros((0, n)), np.zeros(0), []
    lower, upper = bounds
    eye = np.eye(n)
    up, lo = np.flatnonzero(np.isfinite(upper)), np.flatnonzero(np.isfinite(lower))
    labels = [f"upper bound on x[{i}]" for i in up] + [f"lower bound on x[{i}]" for i in lo]
    return (np.vstack([eye[up], -eye[lo]]), np.concatenate([upper[up], -lower[lo]]), labels)


POLISH_TOLERANCES = (1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3)
"""Active-set thresholds tried in turn by :func:`polish_level`."""


def _active_guess(problem: LevelProblem, z: np.ndarray, active_tol: float):
    """The (violated, boundary, hard-active) row masks that ``active_tol`` reads off ``z``."""
    res_cur = problem.C @ z - problem.d
    return (res_cur > active_tol, np.abs(res_cur) <= active_tol,
            problem.C_hard @ z - problem.d_hard > -active_tol)


def _kkt_point(problem: LevelProblem, z: np.ndarray, guess, sweeps: int = 4):
    r"""Solve the level's KKT system on the active set ``guess`` (see :func:`_active_guess`).

    Rows whose multiplier has the wrong sign leave the active set and the system is solved
    again (a few sweeps of a primal active-set method). Returns ``(z_new, ok, binding)``:
    ``ok`` says the KKT conditions hold; ``binding`` marks the hard rows whose multiplier is
    clearly positive.
    """
    rho = np.sqrt(problem.slack_weight)
    violated, boundary, hard_active = (mask.copy() for mask in guess)
    k = problem.k
    eps = 1e-7 * (1.0 + np.linalg.norm(problem.A.T @ problem.b))
    for _ in range(sweeps):
        A_bar = np.vstack([problem.A, rho * problem.C[violated]])
        b_bar = np.concatenate([problem.b, rho * problem.d[violated]])
        G = np.vstack([problem.C[boundary], problem.C_hard[hard_active], problem.E_lock])
        h = np.concatenate([problem.d[boundary], problem.d_hard[hard_active], problem.g_lock])
        kkt = np.zeros((k + G.shape[0], k + G.shape[0]))
        kkt[:k, :k] = 2.0 * A_bar.T @ A_bar
        kkt[:k, k:] = G.T
        kkt[k:, :k] = G
        # Solve for the step from z, so that directions the level leaves free stay where the
        # solver put them (the minimum-norm step, not the minimum-norm point).
        grad = 2.0 * A_bar.T @ (A_bar @ z - b_bar)
        try:
            sol = scipy.linalg.lstsq(kkt, np.concatenate([-grad, h - G @ z]),
                                     lapack_driver="gelsd")[0]
        except (np.linalg.LinAlgError, ValueError):
            return z, False, None
        lam = sol[k:]
        nb, nh = int(boundary.sum()), int(hard_active.sum())
        lam_b, lam_h = lam[:nb], lam[nb : nb + nh]
        idx_b, idx_h = np.flatnonzero(boundary), np.flatnonzero(hard_active)
        if np.all(np.abs(lam_b) <= eps) and np.all(lam_h >= -eps):
            z_new = z + sol[:k]
            consistent = np.linalg.norm(kkt @ sol - np.concatenate([-grad, h - G @ z])) <= eps
            binding = np.zeros(problem.C_hard.shape[0], dtype=bool)
            binding[idx_h[lam_h > 1e3 * eps]] = True
            ok = consistent and _certified(problem, z_new, violated, boundary)
            return z_new, bool(ok), binding
        # A boundary row pushing outwards (lambda < 0) wants to be violated; pulling
        # inwards (lambda > 0), to be inactive. A hard row with lambda < 0 is inactive.
        violated[idx_b[lam_b < -eps]] = True
        boundary[idx_b[np.abs(lam_b) > eps]] = False
        hard_active[idx_h[lam_h < -eps]] = False
    return z, False, None


def _certified(problem: LevelProblem, z: np.ndarray, violated, boundary, tol=1e-9) -> bool:
    """True if ``z`` is feasible and each current row is on the side its class assumed."""
    if problem.C_hard.shape[0] and np.max(problem.C_hard @ z - problem.d_hard) > tol:
        return False
    if problem.E_lock.shape[0] and np.max(np.abs(problem.E_lock @ z - problem.g_lock)) > 1e2 * tol:
        return False
    res = problem.C @ z - problem.d
    inactive = ~violated & ~boundary
    return bool(np.all(res[violated] >= -tol) and np.all(res[inactive] <= tol))


class Polished(NamedTuple):
    """What :func:`polish_level` found."""

    z: np.ndarray
    certified: bool
    binding: np.ndarray | None  # hard rows with a positive multiplier (active at every optimum)


def polish_level(problem: LevelProblem, z: np.ndarray) -> Polished:
    r"""Return a more accurate optimum of ``problem`` near the solver's answer ``z``.

    For each threshold :math:`a` of :data:`POLISH_TOLERANCES`, rows of :math:`C z \le d + w`
    with :math:`c_k^\top z - d_k > a` are taken as violated (their slack
    :math:`c_k^\top z - d_k` enters the cost), rows with :math:`|c_k^\top z - d_k| \le a` as
    on their boundary, and hard rows with :math:`c^\top z - d > -a` as active; the
    equality-constrained least squares

    .. math:: \min_z \|\bar A z - \bar b\|^2 \;\text{s.t.}\; G z = h

    is solved through its KKT system. The first candidate that satisfies the KKT conditions —
    the system solved exactly, multipliers of the right signs (active hard rows
    :math:`\lambda \ge 0`, boundary rows :math:`\lambda = 0`), every hard row satisfied to
    1e-9, every current row on the side its class assumed — is returned: for a convex problem
    these conditions certify the optimum. Otherwise ``z`` is returned unchanged, uncertified.

    A hard row whose multiplier is positive is active at *every* optimum of the level (for a
    convex QP one multiplier vector serves all optimal points, and complementarity holds for
    each), so the cascade may lock it as an equality: ``binding`` marks those rows.
    """
    if problem.k == 0:
        return Polished(z, True, np.zeros(problem.C_hard.shape[0], dtype=bool))
    tried = set()
    for active_tol in POLISH_TOLERANCES:
        guess = _active_guess(problem, z, active_tol)
        key = b"".join(np.packbits(mask).tobytes() for mask in guess)
        if key in tried:  # the same active set again: its answer is known
            continue
        tried.add(key)
        z_new, ok, binding = _kkt_point(problem, z, guess)
        if ok:
            return Polished(z_new, True, binding)
    return Polished(z, False, None)


def analytic_level(problem: LevelProblem, tol: float = 1e-9) -> np.ndarray | None:
    r"""Return the level's optimum without a solver when it is the unconstrained one, else None.

    The unconstrained minimiser of the level cost (thesis (44), (47)) with all slacks zero is
    the least-squares step :math:`z = A^+ b` (:math:`z = 0` for a level of inequalities only:
    stay where the levels above left :math:`x`). If it satisfies the level's inequality rows
    (so every slack is zero, the smallest possible) and every hard row, no constrained point can
    do better: it is optimal, and its multipliers are all zero. Otherwise return None.
    """
    z = pinv(problem.A, SV_CUTOFF) @ problem.b if problem.A.shape[0] else np.zeros(problem.k)
    if problem.C.shape[0] and np.max(problem.C @ z - problem.d) > tol:
        return None
    if problem.C_hard.shape[0] and np.max(problem.C_hard @ z - problem.d_hard) > tol:
        return None
    if problem.E_lock.shape[0] and np.max(np.abs(problem.E_lock @ z - problem.g_lock)) > tol:
        return None
    return z


def level_results(levels: list[Level], x: np.ndarray, slack_weight: float) -> list[LevelResult]:
    """Return one :class:`LevelResult` per level, residuals and slacks evaluated at ``x``."""
    out = []
    for lv in levels:
        res = LevelResult(priority=lv.priority, task_names=lv.names)
        cost = 0.0
        for t in lv.tasks:
            r = t.residual(x)
            if t.is_equality:
                res.residuals[t.name] = r
                cost += float(r @ r)
            else:
                w = np.maximum(r, 0.0)
                res.slacks[t.name] = w
                cost += slack_weight * float(w @ w)
        res.cost = cost
        out.append(res)
    return out


def _live_hard_rows(C_hard_x, d_hard, N, x0, labels, priority) -> np.ndarray:
    r"""Indices of the hard rows that still depend on the free unknowns :math:`z`.

    A row with :math:`c^\top N = 0` is a constant, :math:`c^\top x_0 \le d`, which the levels
    above satisfied; it is left out of the level problem (an interior-point solver would choke
    on a constraint :math:`0 \le 0`).
    """
    if C_hard_x.shape[0] == 0:
        return np.zeros(0, dtype=int)
    scale = np.linalg.norm(C_hard_x, axis=1)
    reduced = np.linalg.norm(C_hard_x @ N, axis=1)
    constant = reduced <= 1e-10 * np.maximum(scale, 1.0)
    excess = C_hard_x[constant] @ x0 - d_hard[constant]
    if excess.size and np.max(excess) > 1e-6:
        i = np.flatnonzero(constant)[int(np.argmax(excess))]
        raise InfeasibleError(
            f"{labels[i]} is violated by {np.max(excess):.3g} and no freedom is left to fix it",
            level=priority,
            hint="the hard constraints (bounds and rows kept from the levels above) conflict",
        )
    return np.flatnonzero(~constant)


def _normalise_rows(L: np.ndarray, LN: np.ndarray) -> np.ndarray:
    """Scale each reduced row by the norm of its full row, so the rank cutoff is scale-free."""
    norms = np.linalg.norm(L, axis=1)
    norms[norms == 0] = 1.0
    return LN / norms[:, None]


def run_cascade(
    levels: list[Level],
    n: int,
    bounds,
    solve_level: Callable[[LevelProblem], tuple[np.ndarray, str]],
    *,
    method: str,
    backend: str | None,
    eliminate: bool = True,
    slack_weight: float = 1.0,
    tol: float = LOCK_TOL,
    polish: bool = True,
    keep_problems: bool = False,
    shortcut: bool = False,
) -> Solution:
    r"""Run Algorithm 1 over ``levels`` with ``solve_level`` solving one level problem.

    Parameters
    ----------
    levels
        The stack grouped by :func:`lexsdp_teach.tasks.group_levels`.
    n
        Number of unknowns.
    bounds
        Validated hard box ``(lower, upper)`` or ``None``.
    solve_level
        ``solve_level(problem) -> (z, status)``: one level's optimum in reduced unknowns.
    eliminate
        Eliminate locked equalities by null-space reduction (default) or pass them to the
        solver as constraints (Algorithm 1 literally).
    slack_weight
        :math:`\rho` in the level cost :math:`\|E x - g\|^2 + \rho\|w\|^2`.
    tol
        A row violated by more than ``tol`` is locked as an equality.
    polish
        Refine each level's solution on its active set (see :func:`polish_level`).
    keep_problems
        Store each level's :class:`LevelProblem` in its result.
    shortcut
        Skip the solver on levels whose unconstrained least-squares optimum already satisfies
        every row (see :func:`analytic_level`); their status is ``"analytic"``. The answer is
        the same optimum; off by default, so that every level goes to the solver as in
        Algorithm 1.
    """
    t_start = time.perf_counter()
    C_hard_x, d_hard, hard_labels = bound_rows(bounds, n)
    x0 = np.zeros(n)
    x_current = x0
    N = np.eye(n)
    E_lock_x, g_lock = np.zeros((0, n)), np.zeros(0)
    records = []
    for lv in levels:
        t0 = time.perf_counter()
        rec = {"kept": {}, "locked": {}, "status": "determined", "problem": None,
               "dof_before": N.shape[1]}
        if N.shape[1] > 0:
            live = _live_hard_rows(C_hard_x, d_hard, N, x0, hard_labels, lv.priority)
            problem = LevelProblem(
                priority=lv.priority,
                task_names=lv.names,
                A=lv.E @ N,
                b=lv.g - lv.E @ x0,
                C=lv.C @ N,
                d=lv.d - lv.C @ x0,
                C_hard=C_hard_x[live] @ N,
                d_hard=d_hard[live] - C_hard_x[live] @ x0,
                E_lock=E_lock_x @ N,
                g_lock=g_lock - E_lock_x @ x0,
                x0=x0,
                N=N,
                slack_weight=slack_weight,
                hard_labels=[hard_labels[i] for i in live],
            )
            z = analytic_level(problem) if shortcut else None
            status = "analytic"
            if z is None:
                z, status = solve_level(problem)
            binding = None
            if status != "analytic" and (polish or status == "inaccurate"):
                polished = polish_level(problem, z)
                if status == "inaccurate" and not polished.certified:
                    raise SolverError(
                        "the solver stopped early and its point could not be certified optimal",
                        status=status, level=lv.priority, problem=problem,
                        hint="try another backend, or pass looser solver_options=",
                    )
                z = polished.z
                if status == "inaccurate":
                    status = "certified"  # stopped early, but its point polished to an optimum
                if polished.certified and eliminate:
                    binding = live[polished.binding]
            x_star = problem.x_of(z)
            rec["status"] = status
            if keep_problems:
                rec["problem"] = problem
        else:
            x_star = x_current
            binding = None
        # Bookkeeping of Algorithm 1, lines 11-15, row by row.
        res_in = lv.C @ x_star - lv.d
        violated = res_in > tol
        lock_rows = np.vstack([lv.E, lv.C[violated]])
        if binding is not None and binding.size:
            # Hard rows with a positive multiplier hold with equality at every optimum: lock
            # them too, so the levels below keep an interior (interior-point solvers need one).
            lock_rows = np.vstack([lock_rows, C_hard_x[binding]])
            alive = np.ones(C_hard_x.shape[0], dtype=bool)
            alive[binding] = False
            C_hard_x, d_hard = C_hard_x[alive], d_hard[alive]
            hard_labels = [lab for lab, a in zip(hard_labels, alive, strict=True) if a]
        for i, t in enumerate(lv.tasks):
            if t.is_equality:
                continue
            own = np.flatnonzero(lv.in_owner == i)
            first = own[0]
            rec["kept"][t.name] = own[~violated[own]] - first
            rec["locked"][t.name] = own[violated[own]] - first
        keep = ~violated
        if np.any(keep):
            C_hard_x = np.vstack([C_hard_x, lv.C[keep]])
            d_hard = np.concatenate([d_hard, np.maximum(lv.d[keep], lv.C[keep] @ x_star)])
            for i in np.flatnonzero(keep):
                name = lv.tasks[lv.in_owner[i]].name
                hard_labels.append(f"row {i} of inequality level {lv.priority} ({name})")
        if lock_rows.shape[0] and N.shape[1] > 0:
            if eliminate:
                LN = _normalise_rows(lock_rows, lock_rows @ N)
                N = N @ null_space(LN, SV_CUTOFF)
            else:
                E_lock_x = np.vstack([E_lock_x, lock_rows])
                g_lock = np.concatenate([g_lock, lock_rows @ x_star])
        if eliminate:
            x0 = x_star
        x_current = x_star
        rec["dof_after"] = N.shape[1] if eliminate else None
        rec["time"] = time.perf_counter() - t0
        records.append(rec)
    x = x_current
    results = level_results(levels, x, slack_weight)
    for res, rec in zip(results, records, strict=True):
        res.kept_rows, res.locked_rows = rec["kept"], rec["locked"]
        res.status, res.solve_time, res.problem = rec["status"], rec["time"], rec["problem"]
        res.dof_before, res.dof_after = rec["dof_before"], rec["dof_after"]
    if bounds is not None:
        over = max(np.max(x - bounds[1]), np.max(bounds[0] - x))
        if over > 1e-6:
            raise InfeasibleError(
                f"the solution violates the hard bounds by {over:.3g}",
                hint="the solver returned an inaccurate point; tighten its tolerances",
            )
    return Solution(x=x, levels=results, method=method, backend=backend,
                    solve_time=time.perf_counter() - t_start)
