r"""Checkers for the exercises of notebook 06, the lexicographic SDP (thesis 3.2, Algorithm 1).

Each exercise asks for a function; the checker calls it on stacks it makes (random rows, rows
exactly on their boundary, rows repeated across levels, badly scaled data) and compares with a
reference it computes itself:

* :func:`check_lock_or_keep` — Algorithm 1 lines 11-15: which inequality rows are locked and
  which are kept after a level;
* :func:`check_free_directions` — the freedom left after the locked rows, a rank decision;
* :func:`check_hard_rows` — the hard rows (86) a level receives, padded for :math:`w, \gamma`;
* :func:`check_two_levels` — the strict hierarchy of two equality levels, including a row of
  level 2 that repeats a row of level 1.

The feedback names the kind of mistake and never prints the expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import solve
from ..linalg import (
    complement,
    constrained_lstsq,
    lstsq_min_norm,
    null_space,
    pinv,
    rank,
    rank_svd,
    reduce_rows,
)
from ..lmi import build_level_sdp
from ..methods.lexqp import build_level_qp
from ._feedback import Feedback, Verdict, as_array, call_own

__all__ = ["check_lock_or_keep", "check_free_directions", "check_hard_rows", "check_two_levels"]

_EPS = np.finfo(float).eps
# the package's solvers and every rank and least-squares helper of lexsdp_teach.linalg
_FORBIDDEN = [
    solve,
    build_level_sdp,
    build_level_qp,
    pinv,
    rank,
    rank_svd,
    null_space,
    lstsq_min_norm,
    constrained_lstsq,
    reduce_rows,
    complement,
]


def _index_set(fb: Feedback, value: object, n_rows: int, what: str) -> set[int] | None:
    """Read a list, tuple, set or array of row indices, or a True/False mask of the rows."""
    if isinstance(value, set | frozenset):
        value = sorted(value)
    try:
        arr = np.atleast_1d(np.asarray(value))
        if arr.dtype == bool and arr.size == n_rows:  # a mask says the same as its indices
            arr = np.flatnonzero(arr)
        vals = [int(v) for v in arr.reshape(-1)]
    except (TypeError, ValueError, OverflowError):  # OverflowError: int(inf)
        fb.fail(f"{what} is not a list of row indices", "return e.g. [0, 2] (0-based), or []")
        return None
    if any(v < 0 or v >= n_rows for v in vals):
        fb.fail(f"{what} holds an index outside 0..{n_rows - 1}")
        return None
    return set(vals)


def _lock_cases(rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Rows violated, inside, exactly on the boundary and violated by round-off only."""
    cases = []
    for n, m in [(3, 6), (4, 8), (2, 5)]:
        C = rng.normal(size=(m, n))
        x = rng.normal(size=n)
        margin = np.array([0.8, -0.5, 0.0, 3e-9, 0.0, -2.0, 1.5, 0.0][:m])
        rng.shuffle(margin)
        d = C @ x - margin  # margin > 0: violated, 0: on the boundary
        d[margin == 0.0] = C[margin == 0.0] @ x
        cases.append((C, d, x))
    return cases


def check_lock_or_keep(func: Callable) -> Verdict:
    r"""Check ``func(C, d, x, tol) -> (locked, kept)``, Algorithm 1 lines 11-15.

    After a level with inequality rows :math:`C x \le d` has reached :math:`x^*`, a row whose
    violation :math:`c_k x^* - d_k` exceeds ``tol`` is locked (as :math:`c_k x = c_k x^*`); every
    other row, including one exactly on its boundary (zero slack), is kept as a hard inequality
    (Erratum (c) of the notebook).

    Parameters
    ----------
    func : callable
        ``func(C, d, x, tol)`` with ``C`` of shape ``(m, n)``, ``d`` ``(m,)``, ``x`` ``(n,)``
        and a float ``tol``; returns two lists of 0-based row indices.

    Returns
    -------
    Verdict
        True when every generated case is answered right.
    """
    fb = Feedback("nb06, exercise 1: lock or keep")
    tol = 1e-7
    for C, d, x in _lock_cases(np.random.default_rng(61)):
        out = call_own(
            fb,
            func,
            C.copy(),
            d.copy(),
            x.copy(),
            tol,
            forbidden=_FORBIDDEN,
            returns="two lists of row indices (locked, kept)",
        )
        if out is None:
            return fb.done()
        try:
            locked_out, kept_out = out
        except (TypeError, ValueError):
            fb.fail("the function does not return two lists", "return locked, kept")
            return fb.done()
        m = C.shape[0]
        locked, kept = _index_set(fb, locked_out, m, "locked"), _index_set(fb, kept_out, m, "kept")
        if locked is None or kept is None:
            return fb.done()
        violation = C @ x - d
        ref_locked = {k for k in range(m) if violation[k] > tol}
        ref_kept = set(range(m)) - ref_locked
        if locked == ref_locked and kept == ref_kept:
            continue
        boundary = {k for k in range(m) if violation[k] == 0.0}
        tiny = {k for k in range(m) if 0.0 < violation[k] <= tol}
        if locked & kept or (locked | kept) != set(range(m)):
            fb.fail(
                "every row is either locked or kept, exactly once",
                "the two lists must split the row indices 0..m-1",
            )
        elif locked == ref_kept and kept == ref_locked:
            fb.fail(
                "locked and kept are swapped",
                "a row is locked when it is violated at the level's optimum",
            )
        elif boundary and boundary <= locked:
            fb.fail(
                "rows exactly on their boundary were locked",
                "Algorithm 1 line 12 as printed tests C x < d strictly; a row with zero "
                "slack is satisfied and is kept (2.4.2 locks only violated rows)",
            )
        elif tiny and locked >= ref_locked | tiny:
            fb.fail(
                "rows violated by less than tol were locked",
                "compare the violation c_k x - d_k with tol, not with zero: a violation of "
                "round-off size is no violation",
            )
        elif locked < ref_locked:
            fb.fail("some violated rows were kept", "test c_k x - d_k > tol for each row k")
        else:
            fb.fail(
                "the split into locked and kept rows is wrong",
                "violation c_k x - d_k > tol: locked; otherwise: kept",
            )
        return fb.done()
    return fb.done("Correct: violated rows are locked, satisfied ones (boundary included) kept.")


def _direction_cases(rng: np.random.Generator) -> list[tuple[str, np.ndarray]]:
    """Locked rows with repeats across levels, combinations in floating point and bad scaling."""
    a = rng.normal(size=(2, 4))
    combo = 0.1 * a[0] + 0.7 * a[1]  # depends on the others up to round-off
    b = rng.normal(size=(3, 5))
    return [
        ("independent rows", rng.normal(size=(3, 5))),
        ("a row repeated at a lower level", np.array([[1.0, 1.0], [1.0, 1.0]])),
        ("a row that combines two others", np.vstack([a, combo])),
        ("the same rows scaled by 1e-12", 1e-12 * np.vstack([b, b[0] - b[2]])),
        ("the same rows scaled by 1e8", 1e8 * np.vstack([b, b[0] - b[2]])),
        ("no locked row yet", np.zeros((0, 3))),
        ("a zero row", np.vstack([rng.normal(size=(1, 3)), np.zeros((1, 3))])),
    ]


def check_free_directions(func: Callable) -> Verdict:
    r"""Check ``func(E) -> int``: the free directions left by the locked rows ``E``.

    With :math:`E \in \mathbb{R}^{k\times n}` all rows locked so far, the answer is
    :math:`n - \operatorname{rank} E`. The rank decision must hold for rows repeated across
    levels (whose dependence shows only up to round-off) and for data of any scale, so its
    cutoff is relative to the data.

    Parameters
    ----------
    func : callable
        ``func(E)`` with ``E`` of shape ``(k, n)``, ``k`` possibly 0; returns an integer.

    Returns
    -------
    Verdict
        True when every generated case is answered right.
    """
    fb = Feedback("nb06, exercise 2: the freedom left")
    wrong = []
    for name, E in _direction_cases(np.random.default_rng(62)):
        out = call_own(fb, func, E.copy(), forbidden=_FORBIDDEN, returns="an integer")
        if out is None:
            return fb.done()
        try:
            got = float(out)
        except (TypeError, ValueError):
            fb.fail(f"the function returned a {type(out).__name__}, not a number")
            return fb.done()
        n = E.shape[1]
        s = np.linalg.svd(E, compute_uv=False) if E.size else np.zeros(0)
        cutoff = max(E.shape) * _EPS * (s.max() if s.size else 0.0)
        ref = n - int(np.sum(s > cutoff))
        if got != ref:
            wrong.append((name, got, n - E.shape[0], bool(np.any((s > 0) & (s <= cutoff)))))
    if not wrong:
        return fb.done("Correct: n - rank(E), with a cutoff relative to the data.")
    name = wrong[0][0]
    if all(got == rows for _, got, rows, _ in wrong) and any(
        "zero row" in w[0] or "independent" in w[0] for w in wrong
    ):
        fb.fail(
            f"for {name} you counted rows, not independent rows",
            "a locked row that depends on rows locked before removes no freedom: the count "
            "is n minus the rank",
        )
    elif any(got < 0 for _, got, _, _ in wrong):
        fb.fail(f"for {name} the count is negative", "it is n minus the rank of E")
    elif all("scaled" in w[0] for w in wrong):
        fb.fail(
            f"for {name} the rank decision goes wrong",
            "an absolute cutoff (like 1e-9) cannot fit data of every scale: compare each "
            "singular value with the largest one",
        )
    elif all(w[3] for w in wrong):
        fb.fail(
            f"for {name} a round-off singular value was counted as an independent row",
            "a dependent row's singular value is about 1e-16 times the largest, not "
            "exactly 0: use a cutoff relative to the largest singular value",
        )
    else:
        fb.fail(f"for {name} the count is wrong", "n minus the rank of E (via the SVD)")
    return fb.done()


def check_hard_rows(func: Callable) -> Verdict:
    r"""Check ``func(C, d, r_i) -> (G, h)``: the hard rows (86) in :math:`z = [x;\, w;\, \gamma]`.

    The kept rows :math:`C x \le d` of the levels above (``s`` rows) enter the level's SDP as
    :math:`[C,\ 0_{s\times(r_i+1)}]\, z \le d`: zero over the level's :math:`r_i` slacks and over
    :math:`\gamma`.

    Parameters
    ----------
    func : callable
        ``func(C, d, r_i)`` with ``C`` of shape ``(s, n)``, ``d`` ``(s,)``, an integer
        ``r_i``; returns ``G`` of shape ``(s, n + r_i + 1)`` and ``h`` of shape ``(s,)``.

    Returns
    -------
    Verdict
        True when every generated case is answered right.
    """
    fb = Feedback("nb06, exercise 3: the hard rows (86)")
    rng = np.random.default_rng(63)
    for s_rows, n, r_i in [(2, 3, 1), (3, 4, 0), (1, 2, 3), (0, 3, 2)]:
        C, d = rng.normal(size=(s_rows, n)), rng.normal(size=s_rows)
        out = call_own(fb, func, C.copy(), d.copy(), r_i, forbidden=_FORBIDDEN, returns="G and h")
        if out is None:
            return fb.done()
        try:
            G, h = out
        except (TypeError, ValueError):
            fb.fail("the function does not return two arrays", "return G, h")
            return fb.done()
        G = as_array(fb, G, None, "G")
        h = as_array(fb, h, None, "h")
        if G is None or h is None:
            return fb.done()
        width = n + r_i + 1
        if G.size == 0 and s_rows == 0:
            G = np.zeros((0, width))
        elif G.ndim == 1:
            G = G[None, :]
        if G.shape != (s_rows, width):
            if G.shape == (s_rows, n):
                fb.fail(
                    "G has one column per unknown x only",
                    "(86) pads with zeros over the level's slacks w and over gamma",
                )
            elif G.shape == (s_rows, n + r_i):
                fb.fail(
                    "G has no column for gamma",
                    "z = [x; w; gamma]: the zero block is s x (r_i + 1)",
                )
            elif G.shape == (s_rows, n + 1) and r_i:
                fb.fail(
                    "G has no columns for the level's slacks",
                    "z = [x; w; gamma]: the zero block is s x (r_i + 1)",
                )
            else:
                fb.fail(
                    f"G has shape {G.shape} for s = {s_rows} kept rows, n = {n}, r_i = {r_i}",
                    "one row per kept row, n + r_i + 1 columns",
                )
            return fb.done()
        if h.reshape(-1).shape != (s_rows,):
            fb.fail(f"h has {h.size} entries for {s_rows} kept rows")
            return fb.done()
        if np.any(G[:, n:] != 0):
            fb.fail(
                "a hard row has a nonzero coefficient on w or gamma",
                "hard rows carry no slack: the block over w and gamma is zero",
            )
        elif not np.allclose(G[:, :n], C, atol=1e-12) or not np.allclose(
            h.reshape(-1), d, atol=1e-12
        ):
            if np.allclose(G[:, :n], -C, atol=1e-12):
                fb.fail("the rows have the wrong sign", "the rows read G z <= h with G = [C, 0]")
            else:
                fb.fail(
                    "the x block of G or h is not the kept rows C, d",
                    "copy C into the first n columns and d into h",
                )
        if not fb.ok:
            return fb.done()
    return fb.done("Correct: [C, 0] z <= d, zero over the slacks and gamma.")


def _two_level_cases(rng: np.random.Generator):
    """Equality stacks of two levels, some with a row of level 2 repeating a row of level 1."""
    E1 = rng.normal(size=(2, 4))
    E2 = np.vstack([0.3 * E1[0] - 1.2 * E1[1], rng.normal(size=(1, 4))])
    F1 = rng.normal(size=(2, 3))
    F1 = np.vstack([F1, F1[0] + F1[1]])  # level 1 itself rank deficient
    return [
        (
            "a random stack",
            rng.normal(size=(2, 5)),
            rng.normal(size=2),
            rng.normal(size=(2, 5)),
            rng.normal(size=2),
        ),
        (
            "the row [1, 1] repeated at level 2",
            np.array([[1.0, 1.0]]),
            np.array([1.0]),
            np.array([[1.0, 1.0]]),
            np.array([-1.0]),
        ),
        (
            "a level-2 row that combines level-1 rows",
            E1,
            rng.normal(size=2),
            E2,
            rng.normal(size=2),
        ),
        (
            "a rank-deficient level 1",
            F1,
            rng.normal(size=3),
            rng.normal(size=(2, 3)),
            rng.normal(size=2),
        ),
        (
            "a repeated row scaled by 1e6",
            1e6 * E1,
            1e6 * rng.normal(size=2),
            1e6 * E2,
            1e6 * rng.normal(size=2),
        ),
    ]


def check_two_levels(func: Callable) -> Verdict:
    r"""Check ``func(E1, g1, E2, g2) -> x``: the strict hierarchy of two equality levels.

    Level 1 minimises :math:`\|E_1 x - g_1\|^2`; level 2 minimises :math:`\|E_2 x - g_2\|^2`
    among the minimisers of level 1. The point need not be unique: the checker compares the two
    level costs at the student's :math:`x` with the optimal ones, level 1 first (relative 1e-6).
    Some stacks repeat a row of level 1 at level 2, where the reduced row :math:`e^\top N` is
    round-off and must not be inverted.

    Parameters
    ----------
    func : callable
        ``func(E1, g1, E2, g2)`` with shapes ``(r1, n)``, ``(r1,)``, ``(r2, n)``, ``(r2,)``;
        returns ``x`` of shape ``(n,)``.

    Returns
    -------
    Verdict
        True when every generated case is answered right.
    """
    fb = Feedback("nb06, exercise 4: two levels, a repeated row")

    def lexicographic_costs(E1, g1, E2, g2):
        U, s, Vt = np.linalg.svd(E1)
        r = int(np.sum(s > max(E1.shape) * _EPS * s.max()))
        x1 = Vt[:r].T @ ((U[:, :r].T @ g1) / s[:r])
        N = Vt[r:].T
        A, b = E2 @ N, g2 - E2 @ x1
        Ua, sa, Vta = np.linalg.svd(A, full_matrices=False)
        ra = int(np.sum(sa > max(E2.shape) * _EPS * np.linalg.norm(E2, 2)))
        x = x1 + N @ (Vta[:ra].T @ ((Ua[:, :ra].T @ b) / sa[:ra]))
        return [float(np.sum((E1 @ x - g1) ** 2)), float(np.sum((E2 @ x - g2) ** 2))], x

    for name, E1, g1, E2, g2 in _two_level_cases(np.random.default_rng(64)):
        out = call_own(
            fb,
            func,
            E1.copy(),
            g1.copy(),
            E2.copy(),
            g2.copy(),
            forbidden=_FORBIDDEN,
            returns="x, an array of shape (n,)",
        )
        if out is None:
            return fb.done()
        x = as_array(fb, out, None, "x")
        if x is None:
            return fb.done()
        x = x.reshape(-1)
        if x.shape != (E1.shape[1],):
            fb.fail(f"for {name} x has {x.size} entries, expected one per unknown")
            return fb.done()
        (c1, c2), x_ref = lexicographic_costs(E1, g1, E2, g2)
        scale = max(np.sum(g1**2) + np.sum(g2**2), 1.0)
        own1, own2 = float(np.sum((E1 @ x - g1) ** 2)), float(np.sum((E2 @ x - g2) ** 2))
        slack1, slack2 = 1e-6 * c1 + 1e-12 * scale, 1e-6 * c2 + 1e-12 * scale
        if own1 <= c1 + slack1 and own2 <= c2 + slack2:
            continue
        if np.linalg.norm(x) > 1e6 * max(np.linalg.norm(x_ref), 1.0):
            fb.fail(
                f"for {name} x is enormous: a reduced row of round-off size was treated "
                "as a real row and inverted",
                "after projecting level 2 onto the null space of level 1, drop the "
                "directions whose singular value is round-off relative to the original "
                "rows; their residual is a constant no x can change",
            )
        elif own1 > c1 + slack1:
            fb.fail(
                f"for {name} your x makes level 1 worse than it must be",
                "strict priority: first reach level 1's best cost, then use only the "
                "freedom left (x = x1 + N z); weights only approximate this",
            )
        else:
            fb.fail(
                f"for {name} level 1 is optimal but level 2 is not",
                "minimise ||E2 (x1 + N z) - g2|| over z by least squares",
            )
        return fb.done()
    return fb.done("Correct: both level costs optimal, level 1 first, repeated rows included.")
