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
gets: :math:`z = 0`), then the KKT point of the active set read off it (a level of
inequalities that can all be met is solved so, onto the boundaries of the rows the
unconstrained point violates); when the certificate accepts one, no solver is called (status
``"analytic"``). It is exact, not an approximation: a certified point is optimal.
``shortcut="fallback"`` tries it only once the first solver's point has failed (DAQP's point
for every level is there before the cascade starts), before the other solvers.

Tolerances: the Clarabel backend asks for 1e-10 gaps and residuals; with polishing, the
lexicographic QP and SDP agree to about 1e-12 on the test stacks.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from typing import NamedTuple

import numpy as np

from ..certify import (
    ACTIVE_RTOL,
    STAT_RTOL,
    Certificate,
    certify_level,
    data_scales,
)
from ..errors import SolverError
from ..linalg import (
    complement,
    constrained_lstsq,
    lstsq,
    lstsq_min_norm,
    norm,
    reduce_rows,
    row_norms,
)
from ..problems import LevelProblem
from ..solution import LevelResult, Solution
from ..tasks import Level

__all__ = [
    "run_cascade",
    "bound_rows",
    "polish_level",
    "analytic_level",
    "LOCK_TOL",
    "FAR_RATIO",
    "LevelSolver",
]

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
``status`` is a :class:`~lexsdp_teach.backends.BackendResult` status, ``"exact"`` for an
active-set solver's point (tried as it is before polishing), or ``"skipped"`` when the solver
does not apply to the level (no attempt is recorded)."""


def bound_rows(
    bounds: tuple[np.ndarray, np.ndarray] | None, n: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Return the box :math:`l \le x \le u` as rows :math:`[I; -I] x \le [u; -l]`.

    Only finite entries give rows; each row comes with a label (an object array of str).
    Shapes ``(s, n)``, ``(s,)``, ``(s,)``.
    """
    if bounds is None:
        return np.zeros((0, n)), np.zeros(0), np.zeros(0, dtype=object)
    lower, upper = bounds
    rows, labels = _box_parts(n)
    up_ok, lo_ok = np.isfinite(upper), np.isfinite(lower)
    if up_ok.all() and lo_ok.all():  # the common case: every row, made once per size
        return rows, np.concatenate([upper, -lower]), labels
    use = np.concatenate([up_ok, lo_ok])
    return rows[use], np.concatenate([upper[up_ok], -lower[lo_ok]]), labels[use]


@functools.lru_cache(maxsize=8)
def _box_parts(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The rows :math:`[I; -I]` and their labels for ``n`` unknowns, made once (read only)."""
    eye = np.eye(n)
    rows = np.vstack([eye, -eye])
    labels = np.array(
        [f"upper bound on x[{i}]" for i in range(n)] + [f"lower bound on x[{i}]" for i in range(n)],
        dtype=object,
    )
    rows.setflags(write=False)
    labels.setflags(write=False)
    return rows, labels


@functools.lru_cache(maxsize=256)
def _level_labels(priority: int, names: tuple[str, ...]) -> np.ndarray:
    """Labels of the inequality rows of a level, ``names`` being each row's task (read only)."""
    labels = np.array(
        [f"row {i} of inequality level {priority} ({name})" for i, name in enumerate(names)],
        dtype=object,
    )
    labels.setflags(write=False)
    return labels


def _kept_labels(lv: Level) -> np.ndarray:
    """Labels of the level's inequality rows as hard rows of the levels below."""
    return _level_labels(lv.priority, tuple(lv.tasks[i].name for i in lv.in_owner))


def _row_scales(problem: LevelProblem) -> tuple[np.ndarray, np.ndarray]:
    """Each row's scale, own rows then hard rows: its norm times the point above's size, plus rhs.

    Not the candidate's own size, which a drifting solver makes huge.
    """
    sc = data_scales(problem)
    size = 1.0 + sc.nx0
    return sc.C_rows * size + np.abs(problem.d), sc.Ch_rows * size + np.abs(problem.d_hard)


def _kkt_point(
    problem: LevelProblem,
    z: np.ndarray,
    active_tol: float,
    sweeps: int = 4,
    grow: bool = False,
    guessed: bool = False,
) -> tuple[np.ndarray, Certificate] | None:
    r"""Solve the level's KKT system on the active set read off ``z``; certify the result.

    Rows of :math:`Cz \le d` more than ``active_tol`` (relative) violated enter the cost, rows
    within it are held on their boundary, hard rows within it are held active; the
    equality-constrained least squares is solved by
    :func:`~lexsdp_teach.linalg.constrained_lstsq` (no normal equations). Rows whose multiplier
    has the wrong sign leave the active set and the system is solved again (a few sweeps of a
    primal active-set method). With ``grow``, rows the candidate violates join the active set
    instead (own rows on their boundary, hard rows held), for the next sweep: the shortcut
    starts from a point that knows nothing of the hard rows. Returns the first certified
    point, or None.
    """
    rho = np.sqrt(problem.slack_weight)
    res = problem.C @ z - problem.d
    scale, scale_h = _row_scales(problem)
    violated, boundary = res > active_tol * scale, np.abs(res) <= active_tol * scale
    res_h = problem.C_hard @ z - problem.d_hard
    hard = res_h > -active_tol * scale_h
    for _ in range(sweeps):
        A_bar = np.vstack([problem.A, rho * problem.C[violated]])
        b_bar = np.concatenate([problem.b, rho * problem.d[violated]])
        G = np.vstack([problem.C[boundary], problem.C_hard[hard], problem.E_lock])
        h = np.concatenate([problem.d[boundary], problem.d_hard[hard], problem.g_lock])
        # First the point of the face nearest to where the levels above left x (z = 0): where
        # the level's optimum is not unique, the least motion, whatever the solver drifted
        # along (an SDP solver may wander 1e10 along free directions, and lower levels then
        # lose precision); then the one nearest to the solver's point, unless it drifted.
        free = ~violated & ~boundary
        starts = (
            (np.zeros_like(z),) if not z.any() or _wandered(problem, z) else (np.zeros_like(z), z)
        )
        grown = False
        for start in starts:
            z_new, consistent = constrained_lstsq(A_bar, b_bar, G, h, start)
            if not consistent:
                return None
            if grow or start is not z:
                # the point nearest to z = 0 knows nothing of the hard rows the solver's point
                # kept clear of, nor does the shortcut's: hold the ones it breaks, and again
                over = free & (problem.C @ z_new - problem.d > active_tol * scale)
                if not grow:
                    over[:] = False
                over_h = ~hard & (problem.C_hard @ z_new - problem.d_hard > active_tol * scale_h)
                if over.any() or over_h.any():
                    boundary |= over
                    hard |= over_h
                    grown = True
                    break
            # cheap test first: rows assumed inactive must not be violated at the candidate
            if np.any(problem.C[free] @ z_new - problem.d[free] > active_tol * scale[free]):
                continue
            cert = certify_level(problem, z_new, guessed)
            if cert.ok and not (start is z and _wandered(problem, z_new)):
                if _wandered(problem, z_new, NEARER_RATIO):
                    return _nearer_optimum(
                        problem, (z_new, cert), violated, boundary, hard, active_tol, guessed
                    )
                return z_new, cert
            if cert.ok:  # optimal, but far along free directions: the nearer one instead
                continue
            if cert.release >= 0:  # held on a face it should leave: let that row go
                hard[cert.release] = False
                grown = True
                break
        if grown:
            continue
        # multipliers of the held rows: a boundary row pushing outwards wants to be violated,
        # pulling inwards to be free; a hard row pulling inwards is inactive
        grad = 2.0 * A_bar.T @ (A_bar @ z_new - b_bar)
        norms = row_norms(G)
        norms[norms == 0] = 1.0
        lam = lstsq((G / norms[:, None]).T, -grad) if G.size else []
        nb, nh = int(boundary.sum()), int(hard.sum())
        eps = STAT_RTOL * (1.0 + norm(grad))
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


def polish_level(problem: LevelProblem, z: np.ndarray, guessed: bool = False) -> Polished:
    r"""Return a certified optimum of ``problem`` near the solver's answer ``z``, if one is found.

    For each relative threshold of :data:`POLISH_TOLERANCES` the active set is read off ``z``
    and the KKT system solved on it (:func:`_kkt_point`); the first candidate that passes
    :func:`~lexsdp_teach.certify.certify_level` is returned. If none does, ``z`` itself is
    certified and returned with its (possibly failing) certificate. ``guessed``: ``z`` comes
    from a solver that stopped before its optimum, so it vouches for nothing and the strict
    certificate applies (see :func:`~lexsdp_teach.certify.certify_level`).
    """
    if problem.k == 0:
        return Polished(z, certify_level(problem, z, guessed))
    for active_tol in POLISH_TOLERANCES:
        found = _kkt_point(problem, z, active_tol, guessed=guessed)
        if found is not None:
            return Polished(*found)
    return Polished(z, certify_level(problem, z, guessed))


def analytic_level(problem: LevelProblem) -> Polished | None:
    r"""Return the level's optimum without a solver when it is the unconstrained one, else None.

    The unconstrained minimiser of the level cost (thesis (44), (47)) with all slacks zero is
    the minimum-norm least-squares step :math:`z = A^+ b` (:math:`z = 0` for a level of
    inequalities only, or one whose reduced rows all vanish: stay where the levels above left
    :math:`x`). It is accepted only if it passes the certificate.
    """
    return _shortcut(problem)[0]


GUESS_SWEEPS = 2
"""Active-set sweeps of the shortcut's second try (see :func:`_shortcut`)."""

GUESS_MAX_UNKNOWNS = 50
"""The shortcut's second try is made on level problems with fewer unknowns than this: its dense
factorisations cost about a Clarabel solve at 30 unknowns and several at 100 (measured on the
benchmark stacks), where a failed try is pure loss."""


def _shortcut(problem: LevelProblem) -> tuple[Polished | None, str]:
    r"""The level's optimum found without a solver, certified, and how; ``(None, "")`` if not.

    First the unconstrained optimum :math:`z = A^+ b`. If the certificate refuses it, the
    active set is read off that point (rows it violates enter the cost, rows on their
    boundary are held there) and the KKT system solved on it with :data:`GUESS_SWEEPS` sweeps
    of :func:`_kkt_point`: a level of inequalities that can all be met, or whose violated rows
    are the ones that end up violated, is solved exactly so (tried below
    :data:`GUESS_MAX_UNKNOWNS` unknowns). Either point is accepted only if it passes the
    certificate, like a solver's.
    """
    z = np.zeros(problem.k)
    if problem.A.shape[0] and problem.k:
        z, _ = lstsq_min_norm(problem.A, problem.b)
    if not (problem.C.shape[0] and np.any(problem.C @ z - problem.d > 0)):
        cert = certify_level(problem, z)
        if cert.ok:
            return Polished(z, cert), "unconstrained optimum, certified"
    if not 0 < problem.k < GUESS_MAX_UNKNOWNS:
        return None, ""
    found = _kkt_point(
        problem,
        z,
        POLISH_TOLERANCES[0],
        sweeps=GUESS_SWEEPS,
        grow=True,
        guessed=True,
    )
    if found is None:
        return None, ""
    return Polished(*found), "active set of the unconstrained optimum, certified"


NEARER_RATIO = 1e3
"""A certified point this many times beyond the level's own distances (see :func:`_wandered`)
is checked for a nearer optimum (:func:`_nearer_optimum`)."""

NEARER_TRIES = 20
"""At most this many held rows are tried by :func:`_nearer_optimum`."""


def _nearer_optimum(
    problem: LevelProblem,
    found: tuple[np.ndarray, Certificate],
    violated: np.ndarray,
    boundary: np.ndarray,
    hard: np.ndarray,
    active_tol: float,
    guessed: bool,
) -> tuple[np.ndarray, Certificate]:
    r"""Let go of held rows the optimum does not need, one at a time, while it comes nearer.

    Two nearly parallel inequality rows violated at :math:`z = 0` and met together meet at the
    apex of their wedge, an optimum that may lie :math:`10^5` away while the wedge reaches to
    within 1 of the origin; a level below then starts from there (and an SDP solver drifts
    further). The level's rows met exactly at the point ``found`` are held on their boundary
    instead of counted in the cost; then for each held row (own rows, then hard rows) the face
    without it is solved from :math:`z = 0`, and a point at most half as far that passes the
    certificate replaces the one found. Where the optimum is unique nothing changes.
    """
    z, cert = found
    rho = np.sqrt(problem.slack_weight)
    scale, scale_h = _row_scales(problem)
    met = violated & (np.abs(problem.C @ z - problem.d) <= active_tol * scale)
    violated, boundary, hard = violated & ~met, boundary | met, hard.copy()
    A_bar = np.vstack([problem.A, rho * problem.C[violated]])
    b_bar = np.concatenate([problem.b, rho * problem.d[violated]])
    held = [("own", int(j)) for j in np.flatnonzero(boundary)]
    held += [("hard", int(j)) for j in np.flatnonzero(hard)]
    for kind, j in held[:NEARER_TRIES]:
        own, kept = boundary.copy(), hard.copy()
        (own if kind == "own" else kept)[j] = False
        for _ in range(3):  # nearer the origin, hard rows the far point kept clear of: hold them
            G = np.vstack([problem.C[own], problem.C_hard[kept], problem.E_lock])
            h = np.concatenate([problem.d[own], problem.d_hard[kept], problem.g_lock])
            z_new, consistent = constrained_lstsq(A_bar, b_bar, G, h, np.zeros_like(z))
            broken = ~kept & (problem.C_hard @ z_new - problem.d_hard > active_tol * scale_h)
            if not (consistent and broken.any()):
                break
            kept |= broken
        free = ~violated & ~own
        if not (
            consistent
            and norm(z_new) <= 0.5 * norm(z)
            and not np.any(problem.C[free] @ z_new - problem.d[free] > active_tol * scale[free])
        ):
            continue
        new_cert = certify_level(problem, z_new, guessed)
        if new_cert.ok:
            z, cert, boundary, hard = z_new, new_cert, own, kept
    return z, cert


def _wandered(problem: LevelProblem, z: np.ndarray, ratio: float = 1e6) -> bool:
    r"""True if ``z`` is ``ratio`` (a million) times beyond the level's own distances.

    The distances are :math:`|b_i|/\|a_i\|` of the level's own rows and of the hard rows
    active at ``z``, and :math:`\|x_0\|`: a point beyond them comes from a solver that drifted
    along directions the level leaves free (a far hard row it does not touch, say a bound of
    1e10 that stands for "no bound", is no reason to be far). Such a point is optimal but ruins
    the precision of the levels below.
    """
    scale = 1.0 + norm(problem.x0)
    size = norm(z)
    if size <= ratio * scale:  # the common case, without looking at the rows
        return False
    Ch, dh = problem.C_hard, problem.d_hard
    if Ch.shape[0]:
        touched = dh - Ch @ z <= ACTIVE_RTOL * (row_norms(Ch) * size + np.abs(dh))
        Ch, dh = Ch[touched], dh[touched]
    for M, v in ((problem.A, problem.b), (problem.C, problem.d), (Ch, dh)):
        if M.shape[0]:
            norms = row_norms(M)
            live = norms > 0
            if live.any():
                scale = max(scale, float(np.max(np.abs(v[live]) / norms[live])))
    return size > ratio * scale


def _normalise(out) -> tuple:
    z, status = out[0], out[1]
    raw = out[2] if len(out) > 2 else status
    return z, status, raw


def _solve_level(
    problem: LevelProblem,
    solvers: Sequence[tuple[str, LevelSolver]],
    polish: bool,
    shortcut: bool | str,
) -> tuple[np.ndarray, str, Certificate, list[str]]:
    attempts: list[str] = []
    if shortcut is True:
        found, how = _shortcut(problem)
        if found is not None:
            return found.z, "analytic", found.certificate, [how]
    for i, (name, solver) in enumerate(solvers):
        if i == 1 and shortcut == "fallback":  # the first point failed: the exact try, then
            found, how = _shortcut(problem)  # the interior-point solvers
            if found is not None:
                return found.z, "analytic", found.certificate, [*attempts, how]
        try:
            z, status, raw = _normalise(solver(problem))
        except SolverError as exc:
            attempts.append(f"{name}: {exc.message}")
            continue
        if status == "skipped":  # the solver does not apply to this level
            continue
        if z is None or status in ("infeasible", "failed") or not np.all(np.isfinite(z)):
            attempts.append(f"{name}: {raw}, no usable point")
            continue
        z = np.asarray(z, dtype=float)
        if not polish:
            cert = certify_level(problem, z)
            attempts.append(f"{name}: {raw}, {'certified' if cert.ok else 'not certified'}")
            return z, "solved" if cert.ok else "uncertified", cert, attempts
        note = ""
        if status == "exact":  # an active-set solver's point (DAQP): exact unless wrong
            raw_cert = certify_level(problem, z)
            if raw_cert.ok and raw_cert.stationarity <= ACCEPT_RAW and not _wandered(problem, z):
                attempts.append(f"{name}: {raw}, certified")
                return z, "solved", raw_cert, attempts
            note = (
                "its point not optimal to round-off ("
                + (raw_cert.reason or f"KKT residual {raw_cert.stationarity:.1e}")
                + "), polished and "
            )
        found = polish_level(problem, z, guessed=status == "inaccurate")
        # the solver's own point, if no KKT point was found, must not have drifted far along
        # directions the level leaves free (a KKT point is the nearest one of its face)
        drifted = found.z is z and _wandered(problem, z)
        if found.certificate.ok and not drifted:
            attempts.append(f"{name}: {raw}, {note}certified")
            return (
                found.z,
                ("certified" if status == "inaccurate" else "solved"),
                found.certificate,
                attempts,
            )
        why = (
            f"optimal, but {np.linalg.norm(z):.2g} from where the levels above left x, and no "
            "optimum nearer to it was found"
            if drifted and found.certificate.ok
            else found.certificate.reason
        )
        attempts.append(f"{name}: {raw}, not certified ({why})")
    raise SolverError(
        f"no solver's point could be certified optimal ({'; '.join(attempts)})",
        status=attempts[-1] if attempts else None,
        level=problem.priority,
        problem=problem,
        hint=f"tasks {', '.join(problem.task_names)}: check the scales of their rows, try "
        "another backend, or pass looser solver_options=",
    )


def far_rows(slack: np.ndarray, norms: np.ndarray, scale: float) -> np.ndarray:
    r"""Rows whose distance from the current point exceeds :data:`FAR_RATIO` times ``scale``.

    ``slack``: :math:`d - Cx` per row; ``norms``: :math:`\|c\|` per row. "No bound" written
    as a huge number (1e12, 1e20) is such a row.
    """
    return (norms > 0) & (slack > FAR_RATIO * scale * norms)


def stack_scale(levels: list[Level], e_norms: list[np.ndarray] | None = None) -> float:
    r"""1 plus the largest distance :math:`|g|/\|e\|` of an equality row from the origin.

    ``e_norms``: each level's row norms of :math:`E`, if already computed.
    """
    if e_norms is None:
        e_norms = [row_norms(lv.E) for lv in levels]
    scale = 1.0
    for lv, norms in zip(levels, e_norms, strict=True):
        if lv.E.shape[0]:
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
    shortcut: bool | str = True,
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
        Try each level's unconstrained optimum, and the active set read off it, first (see
        :func:`_shortcut`); ``"fallback"``: once the first solver's point has failed.

    Returns
    -------
    Solution
    """
    solvers = _as_solvers(solve_level, backend)
    t_start = time.perf_counter()
    C_hard_x, d_hard, hard_labels = bound_rows(bounds, n)
    hard_norms = np.ones(d_hard.size)  # the box rows are +-e_j
    norms_of = [(row_norms(lv.E), row_norms(lv.C)) for lv in levels]
    base_scale = stack_scale(levels, [e for e, _ in norms_of])
    x0 = np.zeros(n)
    x_current = x0
    eye = np.eye(n)
    N = eye
    whole = True  # N is still the identity: nothing to reduce
    E_lock_x, g_lock = np.zeros((0, n)), np.zeros(0)
    results = []
    for lv, (e_norms, c_norms) in zip(levels, norms_of, strict=True):
        t0 = time.perf_counter()
        record = LevelResult(
            lv.priority, lv.names, tasks=lv.tasks, slack_weight=slack_weight, dof_before=N.shape[1]
        )
        finite_d = np.isfinite(lv.d)
        omitted = np.zeros(lv.C.shape[0], dtype=bool)
        binding_rows = None
        # reduced to the free directions N: what is still a row (rank decisions in linalg)
        if whole:  # x = x0 + z: the rows as they are (a zero row is the only constant one)
            A_free, e_const = lv.E, e_norms == 0
            C_free, c_const = lv.C, c_norms == 0
            CH_free, h_const = C_hard_x, hard_norms == 0
        else:
            A_free, e_const = reduce_rows(lv.E, N, e_norms)
            C_free, c_const = reduce_rows(lv.C, N, c_norms)
            CH_free, h_const = reduce_rows(C_hard_x, N, hard_norms)
        if eliminate:  # the level problem in z, x = x0 + N z
            P, A, C_p, CH_p = N, A_free, C_free, CH_free
        else:  # in x itself, with the locks as constraints
            P, A, C_p, CH_p = eye, lv.E, lv.C, C_hard_x
        k = N.shape[1]
        if k > 0:
            scale = base_scale + norm(x_current)
            hard_slack = d_hard - C_hard_x @ x_current
            if h_const.any():
                _check_constant_hard(
                    hard_slack[h_const],
                    hard_norms[h_const],
                    x_current,
                    hard_labels[h_const].tolist(),
                    lv,
                )
            own_slack = lv.d - lv.C @ x_current  # +inf where rhs is +inf
            far_own = far_rows(own_slack, c_norms, scale) | ~finite_d
            far_hard = far_rows(hard_slack, hard_norms, scale)
            E_lock, g_lock_p = (
                (E_lock_x @ P, g_lock - E_lock_x @ x0)
                if g_lock.size
                else (np.zeros((0, P.shape[1])), g_lock)
            )
            b = lv.g - lv.E @ x0 if x0.any() else lv.g
            for _ in range(3):
                use_c = ~c_const & ~far_own
                live = ~h_const & ~far_hard
                all_c, all_h = bool(use_c.all()), bool(live.all())
                C_use, d_use = (C_p, lv.d) if all_c else (C_p[use_c], lv.d[use_c])
                CH_use, dh_use = (CH_p, d_hard) if all_h else (CH_p[live], d_hard[live])
                if x0.any():
                    d_use = d_use - (lv.C if all_c else lv.C[use_c]) @ x0
                    dh_use = dh_use - (C_hard_x if all_h else C_hard_x[live]) @ x0
                problem = LevelProblem(
                    priority=lv.priority,
                    task_names=lv.names,
                    A=A,
                    b=b,
                    C=C_use,
                    d=d_use,
                    C_hard=CH_use,
                    d_hard=dh_use,
                    E_lock=E_lock,
                    g_lock=g_lock_p,
                    x0=x0,
                    N=P,
                    slack_weight=slack_weight,
                    hard_labels=(hard_labels if all_h else hard_labels[live]).tolist(),
                )
                z, status, cert, attempts = _solve_level(problem, solvers, polish, shortcut)
                x_star = problem.x_of(z)
                wake_own = far_own & finite_d
                if wake_own.any():
                    wake_own &= lv.C @ x_star - lv.d >= 0
                wake_hard = far_hard.copy()
                if wake_hard.any():
                    wake_hard &= C_hard_x @ x_star - d_hard >= 0
                if not (wake_own.any() or wake_hard.any()):
                    break
                far_own &= ~wake_own  # a far row the answer reached: solve again with it
                far_hard &= ~wake_hard
                attempts.append("a row left out as far away was reached: solved again")
            omitted = far_own
            record.status, record.certificate, record.attempts = status, cert, attempts
            if keep_problems:
                record.problem = problem
            if eliminate and cert is not None and cert.ok and cert.binding.any():
                binding_rows = np.flatnonzero(live)[cert.binding]
        else:
            x_star = x_current
            record.status = "determined"
        # Bookkeeping of Algorithm 1, lines 11-15, row by row (per-task sets made when read).
        violated = finite_d & (lv.C @ x_star - lv.d > tol * np.maximum(1.0, c_norms))
        keep = finite_d & ~violated
        record._set_row_masks(lv.eq_owner, lv.in_owner, e_const, c_const, violated, omitted)
        any_violated = bool(violated.any())
        if k > 0 and (lv.E.shape[0] or any_violated or binding_rows is not None):
            parts_full, parts_red, parts_norm = [lv.E], [A_free], [e_norms]
            if any_violated:
                parts_full.append(lv.C[violated])
                parts_red.append(C_free[violated])
                parts_norm.append(c_norms[violated])
            if binding_rows is not None:
                parts_full.append(C_hard_x[binding_rows])
                parts_red.append(CH_free[binding_rows])
                parts_norm.append(hard_norms[binding_rows])
            lock_red = np.concatenate(parts_red) if len(parts_red) > 1 else A_free
            lock_norms = np.concatenate(parts_norm) if len(parts_norm) > 1 else e_norms
            if lock_red.shape[0]:
                B, used = complement(lock_red, lock_norms)
                if not eliminate:  # Algorithm 1 to the letter: every row, at the value reached
                    lock_full = np.concatenate(parts_full)
                    E_lock_x = np.vstack([E_lock_x, lock_full])
                    g_lock = np.concatenate([g_lock, lock_full @ x_star])
                if used:
                    N = N @ B
                    whole = False
        if binding_rows is not None:
            alive = np.ones(C_hard_x.shape[0], dtype=bool)
            alive[binding_rows] = False
            C_hard_x, d_hard = C_hard_x[alive], d_hard[alive]
            hard_norms, hard_labels = hard_norms[alive], hard_labels[alive]
        if keep.any():
            C_hard_x = np.concatenate([C_hard_x, lv.C[keep]])
            d_hard = np.concatenate([d_hard, np.maximum(lv.d[keep], lv.C[keep] @ x_star)])
            hard_norms = np.concatenate([hard_norms, c_norms[keep]])
            hard_labels = np.concatenate([hard_labels, _kept_labels(lv)[keep]])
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
    return Solution(
        x=x,
        levels=results,
        method=method,
        backend=backend,
        solve_time=time.perf_counter() - t_start,
    )


def _check_constant_hard(
    slack: np.ndarray, norms: np.ndarray, x: np.ndarray, labels: list[str], lv: Level
) -> None:
    """Hard rows the levels above fixed must hold where they left ``x`` (up to round-off)."""
    if slack.size == 0:
        return
    excess = -slack / (norms * (1.0 + np.linalg.norm(x)) + 1.0)
    if np.max(excess) > 1e-8:
        i = int(np.argmax(excess))
        raise SolverError(
            f"{labels[i]} is violated by {-slack[i]:.3g} where the levels above left x, and no "
            "freedom is left to fix it",
            level=lv.priority,
            hint=f"tasks {', '.join(lv.names)}: a level above was solved inaccurately; try "
            "another backend",
        )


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
            hint="a level was solved inaccurately; try another backend",
        )
