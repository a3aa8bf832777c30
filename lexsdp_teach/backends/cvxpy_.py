r"""cvxpy models of the QP and the SDP, solved by Clarabel underneath.

The models read like the mathematics: the QP is ``sum_squares(L @ y - m)`` under ``C @ y <= d``
and ``E @ y == g``; the SDP minimises :math:`\gamma` under the epigraph LMI written with
``cp.bmat`` and ``>> 0``. The diagonal LMI (73) is written as the linear inequalities it is
equivalent to (a diagonal matrix is PSD exactly when its diagonal is non-negative).
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from ..problems import QPData, SDPData
from . import BackendResult

__all__ = ["solve_qp", "solve_sdp", "qp_model", "sdp_model"]

_STATUS = {
    cp.OPTIMAL: "solved",
    cp.OPTIMAL_INACCURATE: "almost_solved",
    cp.INFEASIBLE: "infeasible",
    cp.INFEASIBLE_INACCURATE: "infeasible",
}

TOLERANCES = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}


def qp_model(qp: QPData) -> tuple[cp.Problem, cp.Variable]:
    """Return the cvxpy problem of ``qp`` and its variable."""
    y = cp.Variable(qp.n_y, name="y")
    cons = []
    if qp.d.size:
        cons.append(qp.C @ y <= qp.d)
    if qp.g.size:
        cons.append(qp.E @ y == qp.g)
    return cp.Problem(cp.Minimize(cp.sum_squares(qp.L @ y - qp.m)), cons), y


def sdp_model(sdp: SDPData) -> tuple[cp.Problem, cp.Variable]:
    r"""Return the cvxpy problem of ``sdp`` (minimise :math:`\gamma` s.t. the LMIs)."""
    zt = cp.Variable(sdp.n_var, name="z_tilde")
    p = sdp.R.shape[0]
    gamma = sdp.c @ zt
    r = sdp.R @ zt - sdp.s
    M = cp.bmat([
        [cp.reshape(gamma, (1, 1), order="F"), cp.reshape(r, (1, p), order="F")],
        [cp.reshape(r, (p, 1), order="F"), np.eye(p)],
    ])
    cons = [M >> 0]
    if sdp.h.size:
        cons.append(sdp.G @ zt <= sdp.h)
    if sdp.g.size:
        cons.append(sdp.E @ zt == sdp.g)
    return cp.Problem(cp.Minimize(gamma), cons), zt


def _solve(problem: cp.Problem, var: cp.Variable, options: dict | None) -> BackendResult:
    try:
        problem.solve(solver=cp.CLARABEL, **{**TOLERANCES, **(options or {})})
    except cp.error.SolverError as exc:
        return BackendResult(y=None, status="failed", raw_status=f"SolverError: {exc}")
    status = _STATUS.get(problem.status, "failed")
    y = None if var.value is None else np.asarray(var.value, dtype=float)
    return BackendResult(y=y, status=status, raw_status=str(problem.status))


def solve_qp(qp: QPData, *, solver_options: dict | None = None) -> BackendResult:
    """Solve ``qp`` through cvxpy."""
    return _solve(*qp_model(qp), solver_options)


def solve_sdp(sdp: SDPData, *, solver_options: dict | None = None) -> BackendResult:
    """Solve ``sdp`` through cvxpy."""
    return _solve(*sdp_model(sdp), solver_options)
