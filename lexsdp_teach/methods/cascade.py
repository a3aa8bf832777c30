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
:math:`N` an orthonormal basis of the directions the locked rows leave free, so the locks hold
exactly and every later problem is smaller; or passed to the solver as equality constraints
(``eliminate=False``), Algorithm 1 to the letter (a row repeated below is locked again at the
same value: a redundant but consistent equality, which the interior-point solvers accept).

**Rank decisions** are made in :mod:`lexsdp_teach.linalg`, relative to each row's norm
(:data:`~lexsdp_teach.linalg.RANK_RTOL`): a level row whose reduced form :math:`e N` is
round-off is *constant* — the levels above fixed its value — and is no row of the level problem
(``LevelResult.constant_rows``); the free directions are an SVD complement of the locked rows.

**Rows that cannot matter.** An inequality row with right-hand side ``+inf`` holds everywhere
and is dropped. A row (the level's own or a hard one, including the box) whose distance from the
current point is more than :data:`FAR_RATIO` times the stack's scale (``1 + |x|`` plus the
largest :math:`|g|/\|e\|` of the equality rows) is left out of the level problem — huge finite
right-hand sides such as 1e12 or 1e30 written for "no bound" would otherwise wreck the solver's
scaling — and checked at the level's answer: if it is violated, the level is solved again with
it. So these rows never change an answer.

**Certificate.** Every level's point is checked by
:func:`lexsdp_teach.certify.certify_level` (feasibility and KKT conditions, tolerances relative
to the data) before it is accepted. ``polish=True`` (the default) re-solves the level's KKT
system on the active set the solver found (:func:`polish_level`) unless the solver's own point
is already exact to round-off (:data:`ACCEPT_RAW`): interior-point solvers stop at a
tolerance, and the epigraph SDP recovers :math:`x` only to about the square root of it; the
polished point is exact to round-off. When no candidate passes, the next level solver is tried
(a retry with another backend, see :func:`lexsdp_teach.solve`), and when none does, a
:class:`~lexsdp_teach.SolverError` names the level and its tasks. Every attempt is recorded in
``LevelResult.attempts``. Hard rows with a positive multiplier, active at every optimum of the
level, are locked as equalities, so the levels below keep an interior for interior-point
solvers.

**Shortcut.** ``shortcut=True`` (the default) first tries the level's unconstrained optimum,
the minimum-norm least-squares point (which is also what a level whose reduced rows all vanish
gets: :math:`z = 0`); when the certificate accepts it, no solver is called (status
``"analytic"``). It is exact, not an approximation: a certified point is optimal.

Tolerances: the Clarabel backend asks for 1e-10 gaps and residuals; with polishing, the
lexicographic QP and SDP agree to about 1e-12 on the test stacks.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from ..certify import STAT_RTOL, Certificate, certify_level
from ..errors import SolverError
from ..linalg import complement, constrained_lstsq, lstsq_min_norm, reduce_rows, row_norms
from ..problems import LevelProblem
from ..solution import LevelResult, Solution
from ..tasks import Level

__all__ = ["run_cascade", "bound_rows", "polish_level", "analytic_level", "LOCK_TOL",
           "FAR_RATIO", "LevelSolver"]

LOCK_TOL = 1e-7
r"""Default: an inequality row violated by more than this (times :math:`\max(1, \|c_k\|)`) is
locked as an equality."""

FAR_RATIO = 1e6
"""A row farther than this many times the stack's scale from the current point is left out of
the level problem and checked at its answer."""

POLISH_TOLERANCES = (1e-8, 1e-6, 1e-4)
"""Relative active-set thresholds tried in turn by :func:`polish_level`."""

ACCEPT_RAW = 1e-13
r"""A point a level solver calls ``"exact"`` (an active-set solver's, DAQP's) is accepted
without polishing when its KKT residual is at round-off (DAQP's reach 1e-15); interior-point
points (1e-9 to 1e-11 for the QP, about 1e-5 for the SDP) are always polished, so that every
accepted point is exact to round-off."""

LevelSolver = Callable[[LevelProblem], tuple]
"""``solver(problem) -> (z, status, raw_status)``: one level's point in the reduced unknowns;
``status`` is a :class:`~lexsdp_teach.backends.BackendResult` status, or ``"exact"`` for an
active-set solver's point (tried as it is before polishing)."""


def bound_rows(bounds: tuple[np.ndarray, np.ndarray] | None,
               n: int) -> tuple[np.ndarray, np.ndarray, list[str]]:
    r"""Return the box :math:`l \le x \le u` as rows :math:`[I; -I] x \le [u; -l]`.

    Only finite entries give rows; each row comes with a label. Shapes ``(s, n)``, ``(s,)``.
    """
    if bounds is None:
        return np.zeros((0, n)), np.zeros(0), []
    lower, upper = bounds
    eye, up_labels, lo_labels = _box_parts(n)
    up, lo = np.flatnonzero(np.isfinite(upper)), np.flatnonzero(np.isfinite(lower))
    labels = [up_labels[i] for i in up] + [lo_labels[i] for i in lo]
    return (np.vstack([eye[up], -eye[lo]]), np.concatenate([upper[up], -lower[lo]]), labels)


@functools.lru_cache(maxsize=8)
def _box_parts(n: int) -> tuple[np.ndarray, list[str], list[str]]:
    """The identity and the bound labels of ``n`` unknowns, made once per size (read only)."""
    eye = np.eye(n)
    eye.setflags(write=False)
    return (eye, [f"upper bound on x[{i}]" for i in range(n)],
            [f"lower bound on x[{i}]" for i in range(n)])


def _row_scale(M: np.ndarray, rhs: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """Each row's scale: its norm times the size of the point above, plus its rhs.

    Not the candidate's own size, which a drifting solver makes huge.
    """
    return row_norms(M) * (1.0 + np.linalg.norm(x0)) + np.abs(rhs)


def _kkt_point(problem: LevelProblem, z: np.ndarray, active_tol: float,
               sweeps: int = 4) -> tuple[np.ndarray, Certificate] | None:
    r"""Solve the level's KKT system on the active set read off ``z``; certify the result.

    Rows of :math:`Cz \le d` more than ``active_tol`` (relative) violated enter the cost, rows
    within it are held on their boundary, hard rows within it are held active; the
    equality-constrained least squares is solved by
    :func:`~lexsdp_teach.linalg.constrained_lstsq` (no normal equations). Rows whose multiplier
    has the wrong sign leave the active set and the system is solved again (a few sweeps of a
    primal active-set method). Returns the first certified point, or None.
    """
    rho = np.sqrt(problem.slack_weight)
    res = problem.C @ z - problem.d
    scale = _row_scale(problem.C, problem.d, problem.x0)
    violated, boundary = res > active_tol * scale, np.abs(res) <= active_tol * scale
    res_h = problem.C_hard @ z - problem.d_hard
    hard = res_h > -active_tol * _row_scale(problem.C_hard, problem.d_hard, problem.x0)
    for _ in range(sweeps):
        A_bar = np.vstack([problem.A, rho * problem.C[violated]])
        b_bar = np.concatenate([problem.b, rho * problem.d[violated]])
        G = np.vstack([problem.C[boundary], problem.C_hard[hard], problem.E_lock])
        h = np.concatenate([problem.d[boundary], problem.d_hard[hard], problem.g_lock])
        # First the point of the face nearest to the solver's point; if the solver drifted
        # along directions the level leaves free (an SDP solver may wander 1e10 along them,
        # and lower levels then lose precision), the one nearest to where the levels above
        # left x (z = 0) instead.
        free = ~violated & ~boundary
        starts = (np.zeros_like(z),) if _wandered(problem, z) else (z, np.zeros_like(z))
        for start in starts:
            z_new, consistent = constrained_lstsq(A_bar, b_bar, G, h, start)
            if not consistent:
                return None
            # cheap test first: rows assumed inactive must not be violated at the candidate
            if np.any(problem.C[free] @ z_new - problem.d[free] > active_tol * scale[free]):
                continue
            cert = certify_level(problem, z_new)
            if cert.ok:
                return z_new, cert
        # multipliers of the held rows: a boundary row pushing outwards wants to be violated,
        # pulling inwards to be free; a hard row pulling inwards is inactive
        grad = 2.0 * A_bar.T @ (A_bar @ z_new - b_bar)
        norms = row_norms(G)
        norms[norms == 0] = 1.0
        lam = np.linalg.lstsq((G / norms[:, None]).T, -grad, rcond=None)[0] if G.size else []
        nb, nh = int(boundary.sum()), int(hard.sum())
        eps = STAT_RTOL * (1.0 + np.linalg.norm(grad))
        lam_b, lam_h = np.asarray(lam[:nb]), np.asarray(lam[nb : nb + nh])
        idx_b, idx_h = np.flatnonzero(boundary), np.flatnonzero(hard)
        changed = False
        if np.any(lam_b < -eps):
            violated[idx_b[lam_b < -eps]] = True
            changed = True
        if np.any(np.abs(lam_b) > eps):
            boundary[idx_b[np.abs(lam_b) > eps]] = False
            changed = True
        if np.any(lam_h < -eps):
            hard[idx_h[lam_h < -eps]] = False
            changed = True
        if not changed:
            return None
    return None


class Polished(NamedTuple):
    """What :func:`polish_level` found: the point and its certificate."""

    z: np.ndarray
    certificate: Certificate


def polish_level(problem: LevelProblem, z: np.ndarray) -> Polished:
    r"""Return a certified optimum of ``problem`` near the solver's answer ``z``, if one is found.

    For each relative threshold of :data:`POLISH_TOLERANCES` the active set is read off ``z``
    and the KKT system solved on it (:func:`_kkt_point`); the first candidate that passes
    :func:`~lexsdp_teach.certify.certify_level` is returned. If none does, ``z`` itself is
    certified and returned with its (possibly failing) certificate.
    """
    if problem.k == 0:
        return Polished(z, certify_level(problem, z))
    for active_tol in POLISH_TOLERANCES:
        found = _kkt_point(problem, z, active_tol)
        if found is not None:
            return Polished(*found)
    return Polished(z, certify_level(problem, z))


def analytic_level(problem: LevelProblem) -> Polished | None:
    r"""Return the level's optimum without a solver when it is the unconstrained one, else None.

    The unconstrained minimiser of the level cost (thesis (44), (47)) with all slacks zero is
    the minimum-norm least-squares step :math:`z = A^+ b` (:math:`z = 0` for a level of
    inequalities only, or one whose reduced rows all vanish: stay where the levels above left
    :math:`x`). It is accepted only if it passes the certificate.
    """
    z, _ = lstsq_min_norm(problem.A, problem.b)
    if problem.C.shape[0] and np.any(problem.C @ z - problem.d > 0):
        return None
    cert = certify_level(problem, z)
    return Polished(z, cert) if cert.ok else None


def _wandered(problem: LevelProblem, z: np.ndarray) -> bool:
    r"""True if ``z`` is a million times beyond the level's own distances.

    The distances are :math:`|b_i|/\|a_i\|` of every row and :math:`\|x_0\|`: a point beyond
    them comes from a solver that drifted along directions the level leaves free. Such a point
    is optimal but ruins the precision of the levels below.
    """
    scale = 1.0 + float(np.linalg.norm(problem.x0))
    size = float(np.linalg.norm(z))
    if size <= 1e6 * scale:  # the common case, without looking at the rows
        return False
    for M, v in ((problem.A, problem.b), (problem.C, problem.d), (problem.C_hard, problem.d_hard)):
        if M.shape[0]:
            norms = row_norms(M)
            live = norms > 0
            if live.any():
                scale = max(scale, float(np.max(np.abs(v[live]) / norms[live])))
    return size > 1e6 * scale


def _normalise(out) -> tuple:
    z, status = out[0], out[1]
    raw = out[2] if len(out) > 2 else status
    return z, status, raw


def _solve_level(problem: LevelProblem, solvers: Sequence[tuple[str, LevelSolver]],
                 polish: bool, shortcut: bool) -> tuple[np.ndarray, str, Certificate, list[str]]:
    attempts: list[str] = []
    if shortcut:
        found = analytic_level(problem)
        if found is not None:
            return found.z, "analytic", found.certificate, ["unconstrained optimum, certified"]
    for name, solver in solvers:
        try:
            z, status, raw = _normalise(solver(problem))
        except SolverError as exc:
            attempts.append(f"{name}: {str(exc).split(' -> ')[0]}")
            continue
        if z is None or status in ("infeasible", "failed") or not np.all(np.isfinite(z)):
            attempts.append(f"{name}: {raw}, no usable point")
            continue
        z = np.asarray(z, dtype=float)
        if not polish:
            cert = certify_level(problem, z)
            attempts.append(f"{name}: {raw}, {'certified' if cert.ok else 'not certified'}")
            return z, "solved" if cert.ok else "uncertified", cert, attempts
        if status == "exact":  # an active-set solver's point (DAQP): exact unless wrong
            raw_cert = certify_level(problem, z)
            if (raw_cert.ok and raw_cert.stationarity <= ACCEPT_RAW
                    and not _wandered(problem, z)):
                attempts.append(f"{name}: {raw}, certified")
                return z, "solved", raw_cert, attempts
        found = polish_level(problem, z)
        if found.certificate.ok and not _wandered(problem, found.z):
            attempts.append(f"{name}: {raw}, certified")
            return found.z, ("certified" if status == "inaccurate" else "solved"), \
                found.certificate, attempts
        attempts.append(f"{name}: {raw}, not certified ({found.certificate.reason})")
    raise SolverError(
        f"no solver's point could be certified optimal ({'; '.join(attempts)})",
        status=attempts[-1] if attempts else None, level=problem.priority, problem=problem,
        hint=f"tasks {', '.join(problem.task_names)}: check the scales of their rows, try "
        "another backend, or pass looser solver_options=",
    )


def _far(slack: np.ndarray, norms: np.ndarray, scale: float) -> np.ndarray:
    """Rows whose distance from the current point exceeds :data:`FAR_RATIO` times ``scale``."""
    return (norms > 0) & (slack > FAR_RATIO * scale * norms)


def _stack_scale(levels: list[Level]) -> float:
    r"""1 plus the largest distance :math:`|g|/\\|e\\|` of an equality row from the origin."""
    scale = 1.0
    for lv in levels:
        if lv.E.shape[0]:
            norms = row_norms(lv.E)
            live = norms > 0
            if live.any():
                scale = max(scale, 1.0 + float(np.max(np.abs(lv.g[live]) / norms[live])))
    return scale


def _as_solvers(solve_level, backend) -> list[tuple[str, LevelSolver]]:
    if callable(solve_level):
        return [(backend or "solver", solve_level)]
    return list(solve_level)


def run_cascade(
    levels: list[Level],
    n: int,
    bounds: tuple[np.ndarray, np.ndarray] | None,
    solve_level: LevelSolver | Sequence[tuple[str, LevelSolver]],
    *,
    method: str,
    backend: str | None,
    eliminate: bool = True,
    slack_weight: float = 1.0,
    tol: float = LOCK_TOL,
    polish: bool = True,
    keep_problems: bool = False,
    shortcut: bool = True,
) -> Solution:
    r"""Run Algorithm 1 over ``levels``, certifying every level's point.

    Parameters
    ----------
    levels
        The stack grouped by :func:`lexsdp_teach.tasks.group_levels`.
    n
        Number of unknowns.
    bounds
        Validated hard box ``(lower, upper)`` or ``None``.
    solve_level
        A :data:`LevelSolver`, or a sequence of ``(name, solver)`` tried in turn until one's
        point is certified.
    method, backend
        Recorded in the :class:`~lexsdp_teach.Solution`.
    eliminate
        Eliminate locked equalities by null-space reduction (default) or pass them to the
        solver as constraints (Algorithm 1 literally).
    slack_weight
        :math:`\rho` in the level cost :math:`\|E x - g\|^2 + \rho\|w\|^2`.
    tol
        A row violated by more than ``tol`` (times :math:`\max(1, \|c_k\|)`) is locked as an
        equality.
    polish
        Refine each level's solution on its active set (see :func:`polish_level`); with
        ``False`` the solver's point is kept as it is, certified or not (status
        ``"uncertified"`` when not).
    keep_problems
        Store each level's :class:`LevelProblem` in its result.
    shortcut
        Try each level's unconstrained optimum first (see :func:`analytic_level`).

    Returns
    -------
    Solution
    """
    solvers = _as_solvers(solve_level, backend)
    t_start = time.perf_counter()
    C_hard_x, d_hard, hard_labels = bound_rows(bounds, n)
    base_scale = _stack_scale(levels)
    x0 = np.zeros(n)
    x_current = x0
    eye = np.eye(n)
    N = eye
    E_lock_x, g_lock = np.zeros((0, n)), np.zeros(0)
    results = []
    for lv in levels:
        t0 = time.perf_counter()
        e_norms, c_norms = row_norms(lv.E), row_norms(lv.C)
        record = LevelResult(lv.priority, lv.names, tasks=lv.tasks, slack_weight=slack_weight,
                             dof_before=N.shape[1])
        finite_d = np.isfinite(lv.d)
        omitted = np.zeros(lv.C.shape[0], dtype=bool)
        binding_rows = np.zeros(0, dtype=int)
        # reduced to the free directions N: what is still a row (rank decisions in linalg)
        A_free, e_const = reduce_rows(lv.E, N, e_norms)
        C_free, c_const = reduce_rows(lv.C, N, c_norms)
        hard_norms = row_norms(C_hard_x)
        CH_free, h_const = reduce_rows(C_hard_x, N, hard_norms)
        if eliminate:  # the level problem in z, x = x0 + N z
            P, A, C_p, CH_p = N, A_free, C_free, CH_free
        else:  # in x itself, with the locks as constraints
            P, A, C_p, CH_p = eye, lv.E, lv.C, C_hard_x
        if N.shape[1] > 0:
            scale = base_scale + float(np.linalg.norm(x_current))
            hard_slack = d_hard - C_hard_x @ x_current
            _check_constant_hard(hard_slack[h_const], hard_norms[h_const], x_current,
                                 [hard_labels[i] for i in np.flatnonzero(h_const)], lv)
            own_slack = lv.d - lv.C @ x_current  # +inf where rhs is +inf
            far_own = _far(own_slack, c_norms, scale) | ~finite_d
            far_hard = _far(hard_slack, hard_norms, scale)
            for _ in range(3):
                use_c = ~c_const & ~far_own
                live = ~h_const & ~far_hard
                problem = LevelProblem(
                    priority=lv.priority, task_names=lv.names,
                    A=A, b=lv.g - lv.E @ x0,
                    C=C_p[use_c], d=lv.d[use_c] - lv.C[use_c] @ x0,
                    C_hard=CH_p[live], d_hard=d_hard[live] - C_hard_x[live] @ x0,
                    E_lock=E_lock_x @ P, g_lock=g_lock - E_lock_x @ x0,
                    x0=x0, N=P, slack_weight=slack_weight,
                    hard_labels=[hard_labels[i] for i in np.flatnonzero(live)])
                z, status, cert, attempts = _solve_level(problem, solvers, polish, shortcut)
                x_star = problem.x_of(z)
                wake_own = far_own & finite_d & (lv.C @ x_star - lv.d >= 0)
                wake_hard = far_hard & (C_hard_x @ x_star - d_hard >= 0)
                if not (wake_own.any() or wake_hard.any()):
                    break
                far_own &= ~wake_own  # a far row the answer reached: solve again with it
                far_hard &= ~wake_hard
                attempts.append("a row left out as far away was reached: solved again")
            omitted = far_own
            record.status, record.certificate, record.attempts = status, cert, attempts
            if keep_problems:
                record.problem = problem
            if eliminate and cert is not None and cert.ok and cert.binding.size:
                binding_rows = np.flatnonzero(live)[cert.binding]
        else:
            x_star = x_current
            record.status = "determined"
        # Bookkeeping of Algorithm 1, lines 11-15, row by row.
        violated = finite_d & (lv.C @ x_star - lv.d > tol * np.maximum(1.0, c_norms))
        keep = finite_d & ~violated
        for i, t in enumerate(lv.tasks):
            if t.is_equality:
                own = np.flatnonzero(lv.eq_owner == i)
                record.constant_rows[t.name] = own[e_const[own]] - own[0]
                continue
            own = np.flatnonzero(lv.in_owner == i)
            first = own[0]
            record.kept_rows[t.name] = own[~violated[own]] - first  # rhs +inf rows hold too
            record.locked_rows[t.name] = own[violated[own]] - first
            record.constant_rows[t.name] = own[c_const[own]] - first
            record.inactive_rows[t.name] = own[omitted[own]] - first
        lock_full = np.vstack([lv.E, lv.C[violated], C_hard_x[binding_rows]])
        lock_red = np.vstack([A_free, C_free[violated], CH_free[binding_rows]])
        lock_norms = np.concatenate([e_norms, c_norms[violated],
                                     row_norms(C_hard_x[binding_rows])])
        if binding_rows.size:
            alive = np.ones(C_hard_x.shape[0], dtype=bool)
            alive[binding_rows] = False
            C_hard_x, d_hard = C_hard_x[alive], d_hard[alive]
            hard_labels = [lab for lab, a in zip(hard_labels, alive, strict=True) if a]
        if np.any(keep):
            C_hard_x = np.vstack([C_hard_x, lv.C[keep]])
            d_hard = np.concatenate([d_hard, np.maximum(lv.d[keep], lv.C[keep] @ x_star)])
            for i in np.flatnonzero(keep):
                name = lv.tasks[lv.in_owner[i]].name
                hard_labels.append(f"row {i} of inequality level {lv.priority} ({name})")
        if lock_full.shape[0] and N.shape[1] > 0:
            B, _ = complement(lock_red, lock_norms)
            if not eliminate:  # Algorithm 1 to the letter: every row, at the value it reached
                E_lock_x = np.vstack([E_lock_x, lock_full])
                g_lock = np.concatenate([g_lock, lock_full @ x_star])
            N = N @ B
        if eliminate:
            x0 = x_star
        x_current = x_star
        record.dof_after = N.shape[1]
        record.solve_time = time.perf_counter() - t0
        results.append(record)
    x = x_current
    for record in results:
        record._source = (record._source[0], x, slack_weight)
    _check_final(x, bounds)
    return Solution(x=x, levels=results, method=method, backend=backend,
                    solve_time=time.perf_counter() - t_start)


def _check_constant_hard(slack: np.ndarray, norms: np.ndarray, x: np.ndarray, labels: list[str],
                         lv: Level) -> None:
    """Hard rows the levels above fixed must hold where they left ``x`` (up to round-off)."""
    if slack.size == 0:
        return
    excess = -slack / (norms * (1.0 + np.linalg.norm(x)) + 1.0)
    if np.max(excess) > 1e-8:
        i = int(np.argmax(excess))
        raise SolverError(
            f"{labels[i]} is violated by {-slack[i]:.3g} where the levels above left x, and no "
            "freedom is left to fix it", level=lv.priority,
            hint=f"tasks {', '.join(lv.names)}: a level above was solved inaccurately; try "
            "another backend")


def _check_final(x: np.ndarray, bounds) -> None:
    if bounds is None:
        return
    lower, upper = bounds
    scale = 1e-8 * (1.0 + np.abs(x))
    over = np.maximum(x - upper, lower - x)
    if np.any(over > scale):
        i = int(np.argmax(over - scale))
        raise SolverError(
            f"the solution violates the hard bound on x[{i}] by {over[i]:.3g}",
            hint="a level was solved inaccurately; try another backend")

