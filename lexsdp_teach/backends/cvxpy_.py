r"""cvxpy models of the QP and the SDP, solved by Clarabel underneath.

The models read like the mathematics: the QP is ``sum_squares(L @ y - m)`` under ``C @ y <= d``
and ``E @ y == g``; the SDP minimises :math:`\gamma` under the epigraph LMI written with
``cp.bmat`` and ``>> 0``. The diagonal LMI (73) is written as the linear inequalities it is
equivalent to (a diagonal matrix is PSD exactly when its diagonal is non-negative).

:func:`qp_model` and :func:`sdp_model` build a model with the numbers written in, to print and
read. :func:`solve_qp` and :func:`solve_sdp` solve the *same* models written with
``cp.Parameter`` matrices instead: cvxpy compiles a parametrised model once, and later solves
only copy new numbers into the compiled cone program. Each parameter matrix has the sparsity
pattern of the matrix it stands for, and the compiled models are kept by *structure* (sizes and
patterns of :math:`L, C, E` or :math:`R, G, E`), so the same level at the next control step
reuses its model.
"""

from __future__ import annotations

import warnings

import cvxpy as cp
import numpy as np
import scipy.sparse as sp

from ..errors import MethodError
from ..problems import QPData, SDPData
from . import BackendResult, StructureCache, solver_panicked

__all__ = [
    "solve_qp",
    "solve_sdp",
    "qp_model",
    "sdp_model",
    "check_options",
    "clear_cache",
    "cache_info",
]

_STATUS = {
    cp.OPTIMAL: "solved",
    cp.OPTIMAL_INACCURATE: "almost_solved",
    cp.INFEASIBLE: "infeasible",
    cp.INFEASIBLE_INACCURATE: "infeasible",
}

TOLERANCES = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10}
SDP_OPTIONS = {"chordal_decomposition_merge_method": "none"}
"""Clarabel's clique merging is very slow on the epigraph block's arrow pattern (see
:mod:`lexsdp_teach.backends.clarabel_`); the decomposition itself stays on."""

_cache = StructureCache(32)
clear_cache = _cache.clear
cache_info = _cache.info


_CVXPY_KEYS = frozenset({"verbose", "warm_start"})


def check_options(options: dict | None) -> None:
    """Raise :class:`~lexsdp_teach.MethodError` on an option neither cvxpy nor Clarabel has."""
    if not options:
        return
    import clarabel

    known = clarabel.DefaultSettings()
    unknown = sorted(k for k in options if k not in _CVXPY_KEYS and not hasattr(known, k))
    if unknown:
        raise MethodError(
            f"cvxpy's Clarabel has no setting {', '.join(map(repr, unknown))}",
            hint="pass Clarabel settings such as 'max_iter' or 'tol_gap_abs', or 'verbose'",
        )


def qp_model(qp: QPData) -> tuple[cp.Problem, cp.Variable]:
    """Return the cvxpy problem of ``qp`` and its variable."""
    y = cp.Variable(qp.n_y, name="y")
    cons = []
    if qp.d.size:
        cons.append(qp.C @ y <= qp.d)
    if qp.g.size:
        cons.append(qp.E @ y == qp.g)
    if np.any(qp.L):
        objective = cp.sum_squares(qp.L @ y - qp.m)
    else:  # a constant cost (rows the levels above fixed): only the constraints matter
        objective = float(qp.m @ qp.m) + 0.0 * cp.sum(y)
    return cp.Problem(cp.Minimize(objective), cons), y


def _epigraph(gamma, r, p: int):
    r"""The epigraph block :math:`[[\gamma, r^\top], [r, I_p]]` as a cvxpy expression."""
    return cp.bmat(
        [
            [cp.reshape(gamma, (1, 1), order="F"), cp.reshape(r, (1, p), order="F")],
            [cp.reshape(r, (p, 1), order="F"), np.eye(p)],
        ]
    )


def sdp_model(sdp: SDPData) -> tuple[cp.Problem, cp.Variable]:
    r"""Return the cvxpy problem of ``sdp`` (minimise :math:`\gamma` s.t. the LMIs)."""
    zt = cp.Variable(sdp.n_var, name="z_tilde")
    p = sdp.R.shape[0]
    gamma = sdp.c @ zt
    cons = [_epigraph(gamma, sdp.R @ zt - sdp.s, p) >> 0]
    if sdp.h.size:
        cons.append(sdp.G @ zt <= sdp.h)
    if sdp.g.size:
        cons.append(sdp.E @ zt == sdp.g)
    return cp.Problem(cp.Minimize(gamma), cons), zt


class _Matrix:
    r"""A matrix of the model: a ``cp.Parameter`` with the sparsity pattern of its nonzeros.

    Dense parameters would make every entry a structural nonzero of the compiled cone
    program, e.g. the :math:`-I` and :math:`0` blocks of the slack columns, and Clarabel would
    factorise a much denser system. A pattern with no nonzero is the constant zero.
    """

    def __init__(self, mask: np.ndarray, name: str) -> None:
        self.rows, self.cols = np.nonzero(mask)
        self.shape = mask.shape
        self.expr = (
            cp.Parameter(mask.shape, name=name, sparsity=(self.rows, self.cols))
            if self.rows.size
            else np.zeros(mask.shape)
        )

    def set(self, M: np.ndarray) -> None:
        if self.rows.size:
            self.expr.value_sparse = sp.coo_array(
                (M[self.rows, self.cols], (self.rows, self.cols)), shape=self.shape
            )


class _Template:
    """A parametrised model: the problem, its variable, its matrices and vectors by name."""

    def __init__(
        self, problem: cp.Problem, var: cp.Variable, matrices: dict, vectors: dict
    ) -> None:
        self.problem, self.var = problem, var
        self.matrices, self.vectors = matrices, vectors

    def set(self, **values) -> None:
        for name, value in values.items():
            if name in self.matrices:
                self.matrices[name].set(value)
            elif name in self.vectors:
                self.vectors[name].value = value


def _masks(**matrices) -> dict:
    return {name: M != 0.0 for name, M in matrices.items()}


def _key(kind: str, masks: dict) -> tuple:
    return (kind, *((name, m.shape, np.packbits(m).tobytes()) for name, m in masks.items()))


def _qp_template(n_y: int, masks: dict) -> _Template:
    y = cp.Variable(n_y, name="y")
    mat = {name: _Matrix(mask, name) for name, mask in masks.items()}
    vec = {"m": cp.Parameter(masks["L"].shape[0], name="m")}
    cons = []
    if "C" in mat:
        vec["d"] = cp.Parameter(masks["C"].shape[0], name="d")
        cons.append(mat["C"].expr @ y <= vec["d"])
    if "E" in mat:
        vec["g"] = cp.Parameter(masks["E"].shape[0], name="g")
        cons.append(mat["E"].expr @ y == vec["g"])
    objective = cp.Minimize(cp.sum_squares(mat["L"].expr @ y - vec["m"]))
    return _Template(cp.Problem(objective, cons), y, mat, vec)


def _sdp_template(nv: int, masks: dict) -> _Template:
    zt = cp.Variable(nv, name="z_tilde")
    mat = {name: _Matrix(mask, name) for name, mask in masks.items()}
    p = masks["R"].shape[0]
    vec = {"c": cp.Parameter(nv, name="c"), "s": cp.Parameter(p, name="s")}
    gamma = vec["c"] @ zt
    cons = [_epigraph(gamma, mat["R"].expr @ zt - vec["s"], p) >> 0]
    if "G" in mat:
        vec["h"] = cp.Parameter(masks["G"].shape[0], name="h")
        cons.append(mat["G"].expr @ zt <= vec["h"])
    if "E" in mat:
        vec["g"] = cp.Parameter(masks["E"].shape[0], name="g")
        cons.append(mat["E"].expr @ zt == vec["g"])
    return _Template(cp.Problem(cp.Minimize(gamma), cons), zt, mat, vec)


def _template(kind: str, size: int, masks: dict, build) -> _Template:
    key = _key(kind, masks)
    tpl = _cache.get(key)
    if tpl is None:
        tpl = build(size, masks)
        _cache.put(key, tpl)
    return tpl


def _solve(
    problem: cp.Problem, var: cp.Variable, options: dict | None, defaults: dict | None = None
) -> BackendResult:
    try:
        with warnings.catch_warnings():
            # cvxpy itself reads sparse parameters through .value and warns about it; an
            # inaccurate solution is reported by the status ("almost_solved") instead
            warnings.filterwarnings("ignore", message=".*sparse CVXPY expression.*")
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            # warm_start=False: cvxpy would otherwise update the Clarabel solver it kept from
            # the last solve of this model, whose equilibration was computed for that data,
            # and the answer would depend on what was solved before
            problem.solve(
                solver=cp.CLARABEL,
                warm_start=False,
                **{**TOLERANCES, **(defaults or {}), **(options or {})},
            )
    except cp.error.SolverError as exc:
        return BackendResult(y=None, status="failed", raw_status=f"SolverError: {exc}")
    except BaseException as exc:
        if not solver_panicked(exc):
            raise
        return BackendResult(y=None, status="failed", raw_status=f"Clarabel panicked ({exc})")
    status = _STATUS.get(problem.status, "failed")
    y = None if var.value is None else np.asarray(var.value, dtype=float)
    return BackendResult(y=y, status=status, raw_status=str(problem.status))


def solve_qp(qp: QPData, *, solver_options: dict | None = None) -> BackendResult:
    """Solve ``qp`` through cvxpy, with a parametrised model kept for its structure."""
    if not np.any(qp.L):  # no cost rows (or only zero ones): a parameter cannot be empty
        return _solve(*qp_model(qp), solver_options)
    blocks = {"L": qp.L, **({"C": qp.C} if qp.d.size else {}), **({"E": qp.E} if qp.g.size else {})}
    tpl = _template("qp", qp.n_y, _masks(**blocks), _qp_template)
    tpl.set(**blocks, m=qp.m, d=qp.d, g=qp.g)
    return _solve(tpl.problem, tpl.var, solver_options)


def solve_sdp(sdp: SDPData, *, solver_options: dict | None = None) -> BackendResult:
    """Solve ``sdp`` through cvxpy, with a parametrised model kept for its structure."""
    if not np.any(sdp.R):
        return _solve(*sdp_model(sdp), solver_options, SDP_OPTIONS)
    blocks = {
        "R": sdp.R,
        **({"G": sdp.G} if sdp.h.size else {}),
        **({"E": sdp.E} if sdp.g.size else {}),
    }
    tpl = _template("sdp", sdp.n_var, _masks(**blocks), _sdp_template)
    tpl.set(**blocks, c=sdp.c, s=sdp.s, h=sdp.h, g=sdp.g)
    return _solve(tpl.problem, tpl.var, solver_options, SDP_OPTIONS)
