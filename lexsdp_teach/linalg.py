r"""Linear algebra shared by the methods and the notebooks, and every rank decision in one place.

Two kinds of cutoff live here, for two different questions.

* :func:`pinv`, :func:`rank` and :func:`null_space` take an *absolute* singular-value cutoff
  (:data:`SV_CUTOFF`): the textbook tools of notebook 02, where the matrix is given as it is.
* The hierarchy's own rank decisions — is a row reduced to the null space of the levels above
  still a row? how many directions does a set of fixed rows use up? — are made *relative to
  the data* by :func:`reduce_rows` and :func:`complement`, with the single threshold
  :data:`RANK_RTOL`, as the production hierarchical solvers do (LexLS, SOTH: a rank-revealing
  factorisation of the rows fixed so far, with a cutoff relative to the rows' own size).

Why relative to each row. A task row :math:`e` (norm :math:`\|e\|`) reduced to the free
directions :math:`N` of the levels above becomes :math:`e N`. If the levels above already fix
:math:`e x` (the same joints appear in the CoG, pose and limit tasks), :math:`e N` is zero in
exact arithmetic and round-off, about :math:`10^{-16}\|e\|`, in floating point. A solver fed that
round-off as a real row inverts it and returns accelerations of :math:`10^{16}`. A row of
:math:`10^{6}` and a row of :math:`10^{-6}` have round-offs of :math:`10^{-10}` and
:math:`10^{-22}`: no single absolute threshold separates both from real rows, while
:math:`\|e N\| \le \epsilon\,\|e\|` does, whatever the units of the row.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import lapack

__all__ = [
    "SV_CUTOFF",
    "RANK_RTOL",
    "pinv",
    "null_space",
    "rank",
    "norm",
    "row_norms",
    "reduce_rows",
    "complement",
    "lstsq_min_norm",
    "rank_svd",
    "independent_rows_solve",
    "constrained_lstsq",
    "svd",
    "singular_values",
    "lstsq",
]

SV_CUTOFF = 1e-9
"""Default absolute singular-value cutoff of :func:`pinv`, :func:`rank` and :func:`null_space`."""

RANK_RTOL = 1e-9
r"""The hierarchy's rank threshold, relative to each row's own norm: a reduced row
:math:`e N` with :math:`\|e N\| \le` ``RANK_RTOL`` :math:`\|e\|` is no row (its value is fixed
by the levels above), and a set of rows, each scaled to unit norm, has as many independent
directions as singular values above ``RANK_RTOL``. Round-off in :math:`e N` is about
:math:`10^{-16}\|e\|` per level; 1e-9 leaves seven orders of margin to it, and keeps rows that
are parallel to the ones above up to an angle of about 1e-9 rad (condition numbers to 1e9)."""


def _finite_matrix(A: ArrayLike, what: str) -> np.ndarray:
    """``A`` as a 2-D float array, or a ValueError naming the first NaN or inf entry."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.ndim != 2:
        raise ValueError(f"{what}: A must be a matrix, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        row, column = np.argwhere(~np.isfinite(A))[0]
        raise ValueError(
            f"{what}: A contains NaN or inf (first at row {row}, column {column}); "
            "check what computed it"
        )
    return A


def pinv(A: np.ndarray, cutoff: float = SV_CUTOFF, damping: float = 0.0) -> np.ndarray:
    r"""Return the (optionally damped) Moore-Penrose pseudo-inverse :math:`A^+`, shape ``(n, r)``.

    With the SVD :math:`A = U \Sigma V^\top`, singular values :math:`s_k \le` ``cutoff`` are
    treated as zero, and the others are inverted as

    .. math:: s_k \mapsto \frac{s_k}{s_k^2 + \lambda^2},

    with :math:`\lambda` = ``damping`` (damped least squares; :math:`\lambda = 0` gives
    :math:`1/s_k`, the pseudo-inverse of thesis (17)).

    Parameters
    ----------
    A
        Matrix, shape ``(r, n)``.
    cutoff
        Absolute singular-value cutoff.
    damping
        Damping factor :math:`\lambda \ge 0`.

    Returns
    -------
    numpy.ndarray
        :math:`A^+`, shape ``(n, r)``.
    """
    A = _finite_matrix(A, "pinv")
    if A.size == 0:
        return np.zeros((A.shape[1], A.shape[0]))
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > cutoff
    inv = np.zeros_like(s)
    inv[keep] = s[keep] / (s[keep] ** 2 + damping**2)
    return (Vt.T * inv) @ U.T


def rank(A: np.ndarray, cutoff: float = SV_CUTOFF) -> int:
    """Return the number of singular values of ``A`` above the absolute ``cutoff``."""
    A = _finite_matrix(A, "rank")
    if A.size == 0:
        return 0
    return int(np.count_nonzero(singular_values(A) > cutoff))


def null_space(A: np.ndarray, cutoff: float = SV_CUTOFF) -> np.ndarray:
    r"""Return an orthonormal basis :math:`N` of :math:`\mathcal{N}(A)`, shape ``(n, n - rank)``.

    :math:`A N = 0` up to ``cutoff``, :math:`N^\top N = I`, and
    :math:`N N^\top = I - A^+ A` is the null-space projector of thesis (21).
    """
    A = _finite_matrix(A, "null_space")
    n = A.shape[1]
    if A.shape[0] == 0:
        return np.eye(n)
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.count_nonzero(s > cutoff))
    return Vt[r:].T.copy()


def norm(v: np.ndarray) -> float:
    """Return the Euclidean norm of a vector, as ``numpy.linalg.norm(v)`` (without its wrapper)."""
    return math.sqrt(float(v @ v))


def row_norms(M: np.ndarray) -> np.ndarray:
    """Return the Euclidean norm of every row of ``M``, shape ``(rows,)``."""
    if M.shape[0] == 0:  # the empty blocks of a stack are many; einsum's call costs more
        return np.zeros(0)
    return np.sqrt(np.einsum("ij,ij->i", M, M))


def reduce_rows(
    M: np.ndarray, N: np.ndarray, norms: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    r"""Return the rows of ``M`` in the free directions ``N``, with used-up rows set to zero.

    Parameters
    ----------
    M
        Rows :math:`m_i` in the full unknowns, shape ``(r, n)``.
    N
        Orthonormal basis of the directions the levels above left free, shape ``(n, k)``.
    norms
        :math:`\|m_i\|`, if already known, shape ``(r,)``.

    Returns
    -------
    MN : numpy.ndarray
        :math:`M N`, shape ``(r, k)``; a row with :math:`\|m_i N\| \le`
        :data:`RANK_RTOL` :math:`\|m_i\|` is exactly zero (its value :math:`m_i x` is fixed).
    constant : numpy.ndarray
        Boolean mask of those rows, shape ``(r,)``.
    """
    MN = M @ N
    if norms is None:
        norms = row_norms(M)
    constant = row_norms(MN) <= RANK_RTOL * norms
    if constant.any():
        MN[constant] = 0.0
    return MN, constant


def complement(MN: np.ndarray, norms: np.ndarray) -> tuple[np.ndarray, int]:
    r"""Return an orthonormal basis of the directions the reduced rows ``MN`` leave free.

    Each row is first divided by the norm of the full row it came from (``norms``), so that
    the singular values measure angles, not units; singular values above :data:`RANK_RTOL`
    count as used-up directions (the same threshold as :func:`reduce_rows`).

    Parameters
    ----------
    MN
        Reduced rows, shape ``(r, k)``.
    norms
        Norms of the full rows, shape ``(r,)``; zero rows are ignored.

    Returns
    -------
    basis : numpy.ndarray
        :math:`B` with :math:`MN\,B \approx 0`, :math:`B^\top B = I`, shape ``(k, k - rank)``.
    rank : int
        Number of directions used up.
    """
    k = MN.shape[1]
    live = norms > 0
    if not live.any() or k == 0:
        return np.eye(k), 0
    S = MN[live] / norms[live, None]
    _, s, Vt = svd(S, full_matrices=True)
    r = int(np.count_nonzero(s > RANK_RTOL))
    return Vt[r:].T.copy(), r


def svd(A: np.ndarray, full_matrices: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Return the SVD :math:`A = U \Sigma V^\top`, as ``numpy.linalg.svd(A, full_matrices)``.

    LAPACK's ``dgesdd`` is called directly: the small matrices of a control step spend more
    time in numpy's wrapper than in LAPACK. numpy's own call takes empty matrices and any
    that ``dgesdd`` fails to converge on.
    """
    if A.size == 0:
        return np.linalg.svd(A, full_matrices=full_matrices)
    u, s, vt, info = lapack.dgesdd(A, full_matrices=int(full_matrices))
    if info != 0:
        return np.linalg.svd(A, full_matrices=full_matrices)
    return u, s, vt


def singular_values(A: np.ndarray) -> np.ndarray:
    """Return the singular values of ``A``, as ``numpy.linalg.svd(A, compute_uv=False)``."""
    if A.size == 0:
        return np.zeros(0)
    _, s, _, info = lapack.dgesdd(A, compute_uv=0)
    return np.linalg.svd(A, compute_uv=False) if info != 0 else s


def lstsq(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    r"""Return the minimum-norm least-squares solution of :math:`M y \approx rhs`.

    As ``numpy.linalg.lstsq(M, rhs, rcond=None)[0]``: singular values below
    :math:`\epsilon \max(m, n)\, s_{max}` are dropped; through :func:`svd`.
    """
    if M.size == 0:
        return np.zeros(M.shape[1])
    U, s, Vt = svd(M)
    keep = s > np.finfo(float).eps * max(M.shape) * s[0]
    return Vt[keep].T @ ((U[:, keep].T @ rhs) / s[keep])


def independent_rows_solve(
    A: np.ndarray, b: np.ndarray, norms: np.ndarray
) -> tuple[np.ndarray | None, int]:
    r"""The minimum-norm solution of :math:`A z = b` when the rows of ``A`` are independent.

    The rows are divided by ``norms`` (all positive) and factorised, :math:`D^{-1} A = U \Sigma
    V^\top`; the rank :math:`r` counts the singular values above :data:`RANK_RTOL`, as in
    :func:`rank_svd`. If :math:`r` is the number of rows, :math:`A^+ = (D^{-1} A)^+ D^{-1}`
    and :math:`z = V \Sigma^{-1} U^\top D^{-1} b` comes from that one factorisation (the
    general case needs a second, of :math:`A` itself). Returns ``(z, r)``, or ``(None, r)``
    when the rows are dependent.
    """
    U, s, Vt = svd(A / norms[:, None])
    rank = int(np.count_nonzero(s > RANK_RTOL))
    if rank < A.shape[0]:
        return None, rank
    return Vt.T @ ((U.T @ (b / norms)) / s), rank


def lstsq_min_norm(
    A: np.ndarray,
    b: np.ndarray,
    norms: np.ndarray | None = None,
    *,
    cutoff: float = 0.0,
    damping: float = 0.0,
    factors: tuple | None = None,
) -> tuple[np.ndarray, int]:
    r"""Return the minimum-norm least-squares solution of :math:`A z \approx b` and the rank.

    The rank is decided on the rows scaled to unit norm (by ``norms``, default the rows' own
    norms): :math:`r` = the number of singular values of :math:`D^{-1} A` above
    :data:`RANK_RTOL`. The solution is then the rank-:math:`r` truncated SVD solve of
    :math:`A` itself, so rows of :math:`10^6` and :math:`10^{-6}` both count (a cutoff relative
    to the largest singular value of :math:`A` would drop the small row), and reduced rows
    that are round-off of their full rows (``norms``) do not. Singular values of :math:`A` at
    or below the absolute ``cutoff`` are dropped too; ``damping`` :math:`\lambda` inverts
    :math:`s` as :math:`s/(s^2 + \lambda^2)`. Independent rows (without cutoff or damping)
    are solved from the one factorisation of :func:`independent_rows_solve`: the same solution.

    Parameters
    ----------
    A, b
        Shapes ``(r, k)``, ``(r,)``.
    norms
        Norms the rows are measured against, shape ``(r,)``.
    cutoff
        Absolute singular-value cutoff on :math:`A`.
    damping
        Damping :math:`\lambda \ge 0`.
    factors
        What :func:`rank_svd` returned for ``A`` and ``norms``, if already computed.

    Returns
    -------
    z : numpy.ndarray
        Shape ``(k,)``.
    rank : int
        Number of directions used.
    """
    k = A.shape[1]
    if A.shape[0] == 0 or k == 0:
        return np.zeros(k), 0
    rank = None
    if factors is None and cutoff == 0.0 and damping == 0.0 and A.shape[0] <= k:
        if norms is None:
            norms = row_norms(A)
        if np.all(norms > 0):
            z, rank = independent_rows_solve(A, b, norms)
            if z is not None:
                return z, rank
    found = rank_svd(A, norms, rank) if factors is None else factors
    if found is None:
        return np.zeros(k), 0
    r, U, s, Vt = found
    keep = np.zeros(s.size, dtype=bool)
    keep[:r] = True
    keep &= s > cutoff
    if not keep.any():
        return np.zeros(k), 0
    inv = s[keep] / (s[keep] ** 2 + damping**2)
    return Vt[keep].T @ (inv * (U[:, keep].T @ b)), int(keep.sum())


def rank_svd(
    A: np.ndarray, norms: np.ndarray | None = None, rank: int | None = None
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray] | None:
    r"""Return the rank of ``A`` decided on unit rows, and the SVD of ``A`` itself.

    The rank :math:`r` is the number of singular values of :math:`D^{-1} A` above
    :data:`RANK_RTOL` (:math:`D` = ``norms``, default the rows' own norms; zero rows left
    out), as in :func:`lstsq_min_norm`; then :math:`A = U \Sigma V^\top` (thin).

    Parameters
    ----------
    A
        Shape ``(p, k)``, ``p, k >= 1``.
    norms
        Norms the rows are measured against, shape ``(p,)``.
    rank
        :math:`r`, if already decided on these rows and norms.

    Returns
    -------
    tuple or None
        ``(r, U, s, Vt)``, shapes ``(p, m)``, ``(m,)``, ``(m, k)`` with
        :math:`m = \min(p, k)`; None when every row norm is zero.
    """
    if norms is None:
        norms = row_norms(A)
    live = norms > 0
    if not live.any():
        return None
    if rank is None:
        rank = int(np.count_nonzero(singular_values(A[live] / norms[live, None]) > RANK_RTOL))
    U, s, Vt = svd(A)
    return rank, U, s, Vt


def constrained_lstsq(
    A: np.ndarray, b: np.ndarray, G: np.ndarray, h: np.ndarray, z: np.ndarray
) -> tuple[np.ndarray, bool]:
    r"""Move ``z`` the least to the minimiser of :math:`\|A z - b\|` subject to :math:`G z = h`.

    The null-space method, without normal equations (whose :math:`A^\top A` would square the
    condition number, which rows of :math:`10^6` and :math:`10^{-6}` in one task cannot
    afford): the rows of :math:`G` are scaled to unit norm, an SVD
    :math:`G = U \Sigma V^\top` gives the minimum-norm step :math:`p` onto :math:`G z = h` and
    an orthonormal basis :math:`Z` of its null space, and :math:`u` is the minimum-norm
    least-squares solution of :math:`A Z u \approx b - A(z + p)`. Rank decisions use
    :data:`RANK_RTOL`.

    Parameters
    ----------
    A, b
        Cost rows, shapes ``(p, k)``, ``(p,)``.
    G, h
        Equality constraints, shapes ``(m, k)``, ``(m,)``.
    z
        Starting point, shape ``(k,)``; directions the problem leaves free keep its value.

    Returns
    -------
    z_new : numpy.ndarray
        Shape ``(k,)``.
    consistent : bool
        False if :math:`G z = h` has no solution (to :data:`RANK_RTOL` relative accuracy).
    """
    k = z.size
    if G.shape[0]:
        norms = row_norms(G)
        norms[norms == 0] = 1.0
        Gs, hs = G / norms[:, None], h / norms
        U, s, Vt = svd(Gs, full_matrices=True)
        r = int(np.count_nonzero(s > RANK_RTOL))
        gap = hs - Gs @ z
        p = Vt[:r].T @ ((U[:, :r].T @ gap) / s[:r])
        scale = 1.0 + np.abs(hs) + norm(z)
        consistent = bool(np.all(np.abs(Gs @ p - gap) <= 1e-8 * scale))
        Z = Vt[r:].T
    else:
        p, consistent, Z = np.zeros(k), True, np.eye(k)
    z1 = z + p
    if Z.shape[1] and A.shape[0]:
        u, _ = lstsq_min_norm(A @ Z, b - A @ z1, row_norms(A))
        z1 = z1 + Z @ u
    return z1, consistent
