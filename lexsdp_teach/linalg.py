r"""Small linear-algebra helpers shared by the methods and the notebooks.

The pseudo-inverse and the null-space basis use an *absolute* singular-value cutoff: in a
hierarchy, the projected Jacobian :math:`J_i P_{i-1}` of thesis (28)-(32) keeps singular values
of the size of the original Jacobian until a direction is used up, where they collapse to
round-off (about 1e-16). A cutoff relative to the largest singular value would then invert that
round-off and return huge, meaningless joint accelerations.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SV_CUTOFF", "pinv", "null_space", "rank"]

SV_CUTOFF = 1e-9
"""Default absolute singular-value cutoff: smaller singular values count as zero."""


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
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.size == 0:
        return np.zeros((A.shape[1], A.shape[0]))
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > cutoff
    inv = np.zeros_like(s)
    inv[keep] = s[keep] / (s[keep] ** 2 + damping**2)
    return (Vt.T * inv) @ U.T


def rank(A: np.ndarray, cutoff: float = SV_CUTOFF) -> int:
    """Return the number of singular values of ``A`` above the absolute ``cutoff``."""
    A = np.atleast_2d(np.asarray(A, dtype=float))
    if A.size == 0:
        return 0
    return int(np.sum(np.linalg.svd(A, compute_uv=False) > cutoff))


def null_space(A: np.ndarray, cutoff: float = SV_CUTOFF) -> np.ndarray:
    r"""Return an orthonormal basis :math:`N` of :math:`\mathcal{N}(A)`, shape ``(n, n - rank)``.

    :math:`A N = 0` up to ``cutoff``, :math:`N^\top N = I`, and
    :math:`N N^\top = I - A^+ A` is the null-space projector of thesis (21).
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[1]
    if A.shape[0] == 0:
        return np.eye(n)
    _, s, Vt = np.linalg.svd(A, full_matrices=True)
    r = int(np.sum(s > cutoff))
    return Vt[r:].T.copy()
