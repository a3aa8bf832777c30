r"""Clarabel called directly: the package assembles the cone program itself.

Clarabel solves :math:`\min \tfrac12 y^\top P y + q^\top y` s.t. :math:`A y + s = b`,
:math:`s \in \mathcal K`. For the QP, :math:`\mathcal K` is a zero cone (equalities) times the
non-negative orthant (inequalities). For the SDP (67), the epigraph block :math:`M(\tilde z)`
goes into a PSD cone in Clarabel's layout: the upper triangle read column by column, with
off-diagonal entries scaled by :math:`\sqrt 2` (see :func:`lexsdp_teach.lmi.svec`). The diagonal
LMI's :math:`1 \times 1` blocks are the non-negative orthant (a :math:`1\times 1` PSD cone *is*
:math:`s \ge 0`), unless ``single_cone=True``, which puts the whole block-diagonal
:math:`-F(\tilde z)` into one PSD cone, exactly as (67) is written (Clarabel's chordal
decomposition then finds the blocks again).
"""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.sparse as sp

from ..problems import QPData, SDPData
from . import BackendResult

__all__ = ["solve_qp", "solve_sdp", "settings"]

_STATUS = {
    "Solved": "solved",
    "AlmostSolved": "almost_solved",
    "PrimalInfeasible": "infeasible",
    "AlmostPrimalInfeasible": "infeasible",
    # stopped early: the point may still be optimal, which the cascade checks (polishing)
    "MaxIterations": "inaccurate",
    "MaxTime": "inaccurate",
    "InsufficientProgress": "inaccurate",
    "NumericalError": "inaccurate",
}

QP_TOLERANCES = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10,
                 "tol_ktratio": 1e-8}
SDP_TOLERANCES = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10,
                  "tol_ktratio": 1e-8}


def settings(defaults: dict, options: dict | None) -> clarabel.DefaultSettings:
    """Return Clarabel settings: quiet, ``defaults``, then the caller's ``options``."""
    s = clarabel.DefaultSettings()
    s.verbose = False
    for key, value in {**defaults, **(options or {})}.items():
        if not hasattr(s, key):
            raise ValueError(f"Clarabel has no setting {key!r}")
        setattr(s, key, value)
    return s


def _run(P, q, A, b, cones, opts) -> BackendResult:
    solver = clarabel.DefaultSolver(P, q, A, b, cones, opts)
    sol = solver.solve()
    raw = str(sol.status)
    status = _STATUS.get(raw, "failed")
    y = np.array(sol.x) if status in ("solved", "almost_solved", "inaccurate") else None
    return BackendResult(y=y, status=status, raw_status=raw,
                         info={"iterations": sol.iterations, "solve_time": sol.solve_time})


def solve_qp(qp: QPData, *, solver_options: dict | None = None) -> BackendResult:
    r"""Solve the QP ``qp``; :math:`P = H`, :math:`q = f`, :math:`A = [E; C]`."""
    P = sp.triu(sp.csc_matrix(qp.H), format="csc")
    A = sp.csc_matrix(np.vstack([qp.E, qp.C]))
    b = np.concatenate([qp.g, qp.d])
    cones = []
    if qp.g.size:
        cones.append(clarabel.ZeroConeT(qp.g.size))
    if qp.d.size:
        cones.append(clarabel.NonnegativeConeT(qp.d.size))
    if not cones:  # an unconstrained QP still needs one (empty) constraint block
        A = sp.csc_matrix((1, qp.n_y))
        b = np.zeros(1)
        cones = [clarabel.ZeroConeT(1)]
    return _run(P, qp.f, A, b, cones, settings(QP_TOLERANCES, solver_options))


def _psd_rows(order: int, rows: np.ndarray, cols: np.ndarray, const: np.ndarray,
              coef: sp.spmatrix):
    r"""Return :math:`A, b` such that :math:`b - A\tilde z = \mathrm{svec}(S(\tilde z))`.

    ``S`` is symmetric of the given order with upper-triangle entries
    :math:`S_{ij} = \text{const} + \text{coef}\,\tilde z` at (``rows``, ``cols``),
    ``rows <= cols``; other entries are zero.
    """
    idx = cols * (cols + 1) // 2 + rows
    scale = np.where(rows == cols, 1.0, np.sqrt(2.0))
    n_rows = order * (order + 1) // 2
    b = np.zeros(n_rows)
    b[idx] = scale * const
    coef = sp.csr_matrix(coef).multiply(-scale[:, None]).tocoo()
    A = sp.csr_matrix((coef.data, (idx[coef.row], coef.col)), shape=(n_rows, coef.shape[1]))
    return A, b


def _epigraph_entries(sdp: SDPData, offset: int = 0):
    r"""Return the upper-triangle entries of :math:`M = [[\gamma, r^\top], [r, I]]`.

    Here :math:`r = R\tilde z - s`; returns row and column indices, constants, coefficients.
    """
    p = sdp.R.shape[0]
    nv = sdp.n_var
    k = np.arange(p)
    rows = np.concatenate([[0], np.zeros(p, dtype=int), k + 1]) + offset
    cols = np.concatenate([[0], k + 1, k + 1]) + offset
    const = np.concatenate([[0.0], -sdp.s, np.ones(p)])
    coef = sp.vstack([sp.csr_matrix(sdp.c[None, :]), sp.csr_matrix(sdp.R),
                      sp.csr_matrix((p, nv))])
    return rows, cols, const, coef


def solve_sdp(sdp: SDPData, *, single_cone: bool = False,
              solver_options: dict | None = None) -> BackendResult:
    r"""Solve the SDP ``sdp`` of (67).

    Minimise :math:`\gamma` subject to :math:`F(\tilde z) \preceq 0` and
    :math:`E\tilde z = g`.
    """
    nv, p, q = sdp.n_var, sdp.R.shape[0], sdp.G.shape[0]
    blocks_A, blocks_b, cones = [], [], []
    if sdp.g.size:
        blocks_A.append(sp.csr_matrix(sdp.E))
        blocks_b.append(sdp.g)
        cones.append(clarabel.ZeroConeT(sdp.g.size))
    rows, cols, const, coef = _epigraph_entries(sdp)
    if single_cone:
        # -F = diag(M, diag(h - G z)): append the diagonal entries after the epigraph block.
        d = np.arange(q) + p + 1
        rows = np.concatenate([rows, d])
        cols = np.concatenate([cols, d])
        const = np.concatenate([const, sdp.h])
        coef = sp.vstack([coef, -sp.csr_matrix(sdp.G)])
        A_psd, b_psd = _psd_rows(p + 1 + q, rows, cols, const, coef)
        blocks_A.append(A_psd)
        blocks_b.append(b_psd)
        cones.append(clarabel.PSDTriangleConeT(p + 1 + q))
    else:
        if q:
            blocks_A.append(sp.csr_matrix(sdp.G))
            blocks_b.append(sdp.h)
            cones.append(clarabel.NonnegativeConeT(q))
        A_psd, b_psd = _psd_rows(p + 1, rows, cols, const, coef)
        blocks_A.append(A_psd)
        blocks_b.append(b_psd)
        cones.append(clarabel.PSDTriangleConeT(p + 1))
    A = sp.vstack(blocks_A, format="csc")
    b = np.concatenate(blocks_b)
    P = sp.csc_matrix((nv, nv))
    return _run(P, sdp.c, A, b, cones, settings(SDP_TOLERANCES, solver_options))
