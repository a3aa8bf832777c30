r"""From QP to SDP: the epigraph LMI and the diagonal LMI, thesis (67)-(75) and (81)-(86).

A QP in least-squares form :math:`\min_y \|L y - m\|^2` s.t. :math:`C y \le d`, :math:`E y = g`
becomes an SDP in :math:`\tilde y = [y;\, \gamma]`:

1. epigraph (68), Appendix A.2: minimise :math:`\gamma` subject to
   :math:`\|L y - m\|^2 \le \gamma`;
2. Schur complement (69), Appendix A.3: with :math:`r = L y - m`,

   .. math:: \gamma - r^\top r \ge 0 \iff
             M = \begin{bmatrix}\gamma & r^\top\\ r & I\end{bmatrix} \succeq 0,

   because the block :math:`I` is positive definite. We keep the constant :math:`m` inside
   :math:`r`, as in (119), rather than dropping :math:`u = m^\top m` as (68)-(69) do: then
   :math:`\gamma` *is* the level cost (a quantity the cascade uses), and the same problem
   is better scaled;
3. each linear inequality row :math:`c_k^\top y \le d_k` is a :math:`1\times 1` block of the
   diagonal LMI (73): :math:`\operatorname{diag}(C y - d) \preceq 0`;
4. all blocks together form :math:`F(\tilde y) = \operatorname{diag}(-M, \operatorname{diag}(C
   y - d)) \preceq 0` of (75), i.e. :math:`F_0 + \sum_i F_i \tilde y_i \preceq 0` of (67).

For a level of the cascade, :math:`y = [z; w]`, so :math:`\tilde y = z = [\ddot q;\, w;\,
\gamma]` of (81); the slack rows are (85) and the hard rows (86).
"""

from __future__ import annotations

import numpy as np

from .methods.lexqp import build_level_qp
from .problems import LevelProblem, QPData, SDPData

__all__ = ["build_level_sdp", "qp_to_sdp", "svec", "smat"]


def qp_to_sdp(qp: QPData, n_w: int = 0, n_slack_rows: int = 0) -> SDPData:
    r"""Return the SDP (67) equivalent to the least-squares QP ``qp``.

    Parameters
    ----------
    qp
        The QP, variables :math:`y \in \mathbb{R}^{n_y}`.
    n_w
        How many of the last entries of :math:`y` are slacks (for bookkeeping only).
    n_slack_rows
        How many of the first inequality rows carry slacks, (85); the rest are (86).

    Returns
    -------
    SDPData
        Variables :math:`\tilde y = [y; \gamma] \in \mathbb{R}^{n_y + 1}`.
    """
    ny = qp.n_y
    zero_col = lambda a: np.hstack([a, np.zeros((a.shape[0], 1))])  # noqa: E731
    c = np.zeros(ny + 1)
    c[-1] = 1.0
    return SDPData(
        c=c,
        R=zero_col(qp.L),
        s=qp.m.copy(),
        G=zero_col(qp.C),
        h=qp.d.copy(),
        E=zero_col(qp.E),
        g=qp.g.copy(),
        n_x=qp.n_x,
        n_w=n_w,
        n_slack_rows=n_slack_rows,
    )


def build_level_sdp(problem: LevelProblem) -> SDPData:
    r"""Return the SDP of one level of Algorithm 1, (81)-(86).

    Unknown :math:`\tilde z = [z;\, w;\, \gamma]`, shape ``(k + r_i + 1,)``; the epigraph block
    has order :math:`1 + r_e + r_i` (83)-(84), the diagonal LMI has :math:`r_i` slack rows (85)
    and one row per hard inequality (86).
    """
    return qp_to_sdp(build_level_qp(problem), n_w=problem.r_i, n_slack_rows=problem.r_i)


def svec(X: np.ndarray) -> np.ndarray:
    r"""Return the scaled upper-triangular vectorisation used by Clarabel's PSD cone.

    The upper triangle of the symmetric ``X`` (order ``m``) is read column by column,
    :math:`X_{00}, X_{01}, X_{11}, X_{02}, X_{12}, X_{22}, \dots`, and off-diagonal entries are
    multiplied by :math:`\sqrt 2` so that :math:`\langle X, Y\rangle = \mathrm{svec}(X)^\top
    \mathrm{svec}(Y)`. Shape ``(m (m + 1) / 2,)``.
    """
    X = np.asarray(X, dtype=float)
    iu, ju = np.triu_indices(X.shape[0])
    order = np.lexsort((iu, ju))  # column-major: sort by column, then row
    iu, ju = iu[order], ju[order]
    scale = np.where(iu == ju, 1.0, np.sqrt(2.0))
    return X[iu, ju] * scale


def smat(v: np.ndarray) -> np.ndarray:
    """Invert :func:`svec`: return the symmetric matrix of a scaled triangle vector."""
    v = np.asarray(v, dtype=float)
    m = int(round((np.sqrt(8 * v.size + 1) - 1) / 2))
    iu, ju = np.triu_indices(m)
    order = np.lexsort((iu, ju))
    iu, ju = iu[order], ju[order]
    X = np.zeros((m, m))
    vals = v / np.where(iu == ju, 1.0, np.sqrt(2.0))
    X[iu, ju] = vals
    X[ju, iu] = vals
    return X
