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

from ..errors import MethodError
from ..problems import SDPData
from . import BackendResult

__all__ = ["solve_sdp", "check_options", "PRESETS", "DEFAULTS"]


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


PRESETS = (
    {},
    {"lambdaStar": 1.0e4, "betaBar": 0.3, "gammaStar": 0.8, "maxIteration": 300},
    {
        "lambdaStar": 1.0e6,
        "omegaStar": 2.0,
        "betaStar": 0.1,
        "betaBar": 0.3,
        "gammaStar": 0.7,
        "maxIteration": 1000,
        "epsilonStar": 1.0e-8,
        "epsilonDash": 1.0e-8,
    },
)
r"""SDPA's parameter sets tried in turn: the package's defaults, then SDPA's "stable but slow"
set (manual, section on parameters: larger initial point :math:`\lambda^*`, shorter steps
:math:`\gamma^*`), then a more cautious one. Each is tried only if the one before failed."""

DEFAULTS = {
    "print": "no",
    "epsilonStar": 1e-9,
    "epsilonDash": 1e-9,
    "lowerBound": -1.0e20,
    "upperBound": 1.0e20,
}
r"""Always passed (unless ``solver_options`` overrides them). SDPA's own objective bounds,
:math:`\pm 10^5`, make it report infeasibility (``pdINF``) for any level whose cost exceeds
:math:`10^5`; the level cost :math:`\gamma` is never negative and may be large."""

_KNOWN = frozenset(
    {
        "maxIteration",
        "epsilonStar",
        "lambdaStar",
        "omegaStar",
        "lowerBound",
        "upperBound",
        "betaStar",
        "betaBar",
        "gammaStar",
        "epsilonDash",
        "isSymmetric",
        "isDimacs",
        "xPrint",
        "yPrint",
        "sPrint",
        "infPrint",
        "print",
        "resultFile",
        "sdpaResult",
        "numThreads",
        "convMethod",
        "domainMethod",
        "rangeMethod",
        "frvMethod",
        "rho",
        "zeroPoint",
    }
)

# SDPA's phase values: only pdOPT is a solution. The others, infeasibility claims included,
# are failures for the cascade, which certifies or retries (a level with slacks is never
# infeasible; SDPA says pdINF or dFEAS on well-posed levels when its iterates diverge).
_STATUS = {"pdOPT": "solved", "pFEAS": "inaccurate", "pdFEAS": "inaccurate"}


def check_options(options: dict | None) -> None:
    """Raise :class:`~lexsdp_teach.MethodError` on an option SDPA does not have."""
    unknown = sorted(set(options or {}) - _KNOWN)
    if unknown:
        raise MethodError(
            f"SDPA has no option {', '.join(map(repr, unknown))}",
            hint=f"its options are {sorted(_KNOWN)}",
        )


def _solve_once(A, b, c, K, J, option) -> tuple[np.ndarray | None, str, dict]:
    try:
        with _quiet():
            x, _, info, _, _ = sdpap.solve(A, b, c, K, J, dict(option))
    except Exception as exc:  # sdpa-python raises bare exceptions on malformed input
        return None, f"{type(exc).__name__}: {exc}", {}
    raw = str(info.get("phasevalue", "unknown"))
    y = np.asarray(x.todense()).ravel() if hasattr(x, "todense") else np.asarray(x).ravel()
    return y, raw, dict(info)


def solve_sdp(sdp: SDPData, *, solver_options: dict | None = None) -> BackendResult:
    """Solve ``sdp`` with SDPA, trying its parameter :data:`PRESETS` in turn."""
    check_options(solver_options)
    A_eq = sp.csr_matrix(sdp.E)
    A_lp = -sp.csr_matrix(sdp.G)
    A_sd, b_sd = _epigraph_full(sdp)
    A = sp.vstack([A_eq, A_lp, A_sd], format="csc")
    b = sp.csc_matrix(np.concatenate([sdp.g, -sdp.h, b_sd])).T
    c = sp.csc_matrix(sdp.c).T
    K = sdpap.SymCone(f=sdp.n_var)
    J = sdpap.SymCone(f=int(sdp.g.size), l=int(sdp.h.size), s=(sdp.R.shape[0] + 1,))
    tried = []
    for preset in PRESETS:
        y, raw, info = _solve_once(A, b, c, K, J, {**DEFAULTS, **preset, **(solver_options or {})})
        tried.append(raw)
        status = _STATUS.get(raw, "failed")
        if y is not None and not np.all(np.isfinite(y)):
            status = "failed"
        if status == "solved":
            break
    info["presets_tried"] = tried
    return BackendResult(
        y=y if status != "failed" else None, status=status, raw_status=" -> ".join(tried), info=info
    )
