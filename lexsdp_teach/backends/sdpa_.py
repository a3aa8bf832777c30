r"""SDPA, the solver the thesis used, through sdpa-python.

sdpa-python takes the conic form :math:`\min c^\top x` s.t. :math:`A x - b \in \mathcal J`,
:math:`x \in \mathcal K`. Here :math:`x = \tilde z` is free (:math:`\mathcal K` = free
variables), and :math:`\mathcal J` stacks: the equalities (:math:`E\tilde z - g = 0`), the
diagonal LMI rows as SDPA's LP block (:math:`h - G\tilde z \ge 0`, a diagonal block in SDPA's
own format), and the epigraph block :math:`M(\tilde z)` as one SDP block, vectorised in full
column-major order.
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings

import numpy as np
import scipy.sparse as sp
import sdpap

from ..problems import SDPData
from . import BackendResult

__all__ = ["solve_sdp"]


def _epigraph_full(sdp: SDPData):
    r"""Rows so that :math:`A\tilde z - b = \mathrm{vec}(M(\tilde z))` (full, column-major)."""
    p, nv = sdp.R.shape[0], sdp.n_var
    m = p + 1
    A = sp.lil_matrix((m * m, nv))
    b = np.zeros(m * m)
    A[0, :] = sdp.c
    for j in range(p):
        for idx in ((j + 1) * m, j + 1):  # entries (0, j+1) and (j+1, 0)
            A[idx, :] = sdp.R[j]
            b[idx] = sdp.s[j]
        b[(j + 1) * m + (j + 1)] = -1.0  # the identity block: 0 - (-1) = 1
    return sp.csr_matrix(A), b


@contextlib.contextmanager
def _quiet():
    """Silence SDPA's C++ diagnostics, written straight to the process's stdout/stderr."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


def solve_sdp(sdp: SDPData, *, solver_options: dict | None = None) -> BackendResult:
    """Solve ``sdp`` with SDPA."""
    A_eq = sp.csr_matrix(sdp.E)
    A_lp = -sp.csr_matrix(sdp.G)
    A_sd, b_sd = _epigraph_full(sdp)
    A = sp.vstack([A_eq, A_lp, A_sd], format="csc")
    b = np.concatenate([sdp.g, -sdp.h, b_sd])
    K = sdpap.SymCone(f=sdp.n_var)
    J = sdpap.SymCone(f=int(sdp.g.size), l=int(sdp.h.size), s=(sdp.R.shape[0] + 1,))
    option = {"print": "no", "epsilonStar": 1e-9, "epsilonDash": 1e-9,
              **(solver_options or {})}
    try:
        with _quiet():
            x, _, info, _, _ = sdpap.solve(A, sp.csc_matrix(b).T, sp.csc_matrix(sdp.c).T, K, J,
                                           option)
    except Exception as exc:  # sdpa-python raises bare exceptions on malformed input
        return BackendResult(y=None, status="failed", raw_status=f"{type(exc).__name__}: {exc}")
    raw = str(info.get("phasevalue", "unknown"))
    status = {"pdOPT": "solved", "pINF_dFEAS": "infeasible", "pdINF": "infeasible",
              "pFEAS": "almost_solved", "pdFEAS": "almost_solved"}.get(raw, "failed")
    y = np.asarray(x.todense()).ravel() if hasattr(x, "todense") else np.asarray(x).ravel()
    return BackendResult(y=y, status=status, raw_status=raw, info=dict(info))
