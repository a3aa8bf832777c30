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

Speed (what a control loop calling this 100 times a second needs):

* the sparse matrices are built straight from the dense blocks with numpy, no intermediate
  sparse algebra;
* the QP keeps its residuals :math:`r = L y - m` as unknowns and minimises :math:`\|r\|^2`, so
  that the solver's relative tolerance is relative to the level's cost (see :func:`solve_qp`);
* a QP solver is built once per *structure* (sizes and sparsity pattern) and kept: a later QP
  with the same structure, e.g. the same level at the next control step, only updates the
  numbers (``DefaultSolver.update``), which skips Clarabel's setup (symbolic factorisation,
  allocations). Clarabel allows this only with its presolve off, which changes nothing here
  (no constraint row has an infinite bound). An updated solver would keep the equilibration
  it computed for its first data, and its answer would then depend on what it solved before:
  equilibration is off for QPs (:data:`QP_SETTINGS`), and options that turn it on get a new
  solver for every QP;
* inequality rows that are exact copies of one another (the box, joint-limit and velocity
  rows of one joint all read :math:`\pm\ddot q_j`) are merged, keeping the tightest bound,
  once there are many of them;
* for the SDP, the epigraph block :math:`[[\gamma, r^\top], [r, I]]` has an *arrow* sparsity
  pattern: Clarabel's chordal decomposition splits it into the :math:`2\times 2` blocks
  :math:`[[\gamma_i, r_i], [r_i, 1]]`, one per residual, which is what makes the SDP
  tractable. Its default clique *merging* heuristic ("clique_graph") is pathologically slow on
  this pattern (about a second for 200 residuals) and merges nothing useful, so the merge
  method defaults to ``"none"``. The decomposition itself stays on. A solver with a
  decomposed cone cannot be updated, so each SDP is built afresh.
"""

from __future__ import annotations

import clarabel
import numpy as np
import scipy.sparse as sp

from ..errors import MethodError
from ..problems import QPData, SDPData
from . import BackendResult, StructureCache, solver_panicked

__all__ = ["solve_qp", "solve_sdp", "settings", "check_options", "clear_cache", "cache_info"]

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

QP_TOLERANCES = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10, "tol_ktratio": 1e-8}
SDP_TOLERANCES = {
    "tol_gap_abs": 1e-10,
    "tol_gap_rel": 1e-10,
    "tol_feas": 1e-10,
    "tol_ktratio": 1e-8,
}
QP_SETTINGS = {**QP_TOLERANCES, "presolve_enable": False, "equilibrate_enable": False}
"""Defaults for QPs: the tolerances, no presolve (so a kept solver can be updated) and no
equilibration. A solver updated with new numbers keeps the scaling it computed for the data it
was built with, so its iterates, and on levels with free directions or nearly parallel rows
its answer, depended on what it had solved before: after the same structure at 1e3 and 1e-3,
37 of 400 property-search stacks came out elsewhere, by up to 1.7e4. Without equilibration an
updated solver computes what a new one would (0 of 400, and 0 of 1200 cold/warm pairs on
another search); the level problems' rows are already in the units of their tasks, and the
certificate checks every answer. Measured on the benchmark stacks: the same time per step."""
SDP_SETTINGS = {**SDP_TOLERANCES, "chordal_decomposition_merge_method": "none"}
"""Defaults for SDPs: the tolerances, chordal decomposition on, clique merging off."""

MERGE_ROWS_FROM = 48
"""Identical inequality rows are merged when a problem has at least this many of them
(below it, looking for copies costs more than it saves)."""

_cache = StructureCache(64)
clear_cache = _cache.clear
cache_info = _cache.info


def check_options(options: dict | None) -> None:
    """Raise :class:`~lexsdp_teach.MethodError` if ``options`` names a setting Clarabel lacks."""
    if not options:
        return
    known = clarabel.DefaultSettings()
    unknown = sorted(k for k in options if not hasattr(known, k))
    if unknown:
        raise MethodError(
            f"Clarabel has no setting {', '.join(map(repr, unknown))}",
            hint="see clarabel.DefaultSettings() for its settings, e.g. "
            "'max_iter', 'tol_gap_abs', 'tol_feas'",
        )


def settings(defaults: dict, options: dict | None) -> clarabel.DefaultSettings:
    """Return Clarabel settings: quiet, ``defaults``, then the caller's ``options``."""
    check_options(options)
    s = clarabel.DefaultSettings()
    s.verbose = False
    for key, value in {**defaults, **(options or {})}.items():
        try:
            setattr(s, key, value)
        except (TypeError, ValueError) as exc:
            raise MethodError(f"Clarabel's setting {key!r} cannot be {value!r} ({exc})") from exc
    return s


def _result(sol, n_keep: int | None = None) -> BackendResult:
    """Return the backend result of a Clarabel solution.

    ``n_keep``: how many leading unknowns are the answer (the rest are auxiliary).
    """
    raw = str(sol.status)
    status = _STATUS.get(raw, "failed")
    y = np.array(sol.x) if status in ("solved", "almost_solved", "inaccurate") else None
    if y is not None and n_keep is not None:
        y = y[:n_keep]
    return BackendResult(
        y=y,
        status=status,
        raw_status=raw,
        info={"iterations": sol.iterations, "solve_time": sol.solve_time},
    )


def _run(P, q, A, b, cones, opts) -> BackendResult:
    try:
        return _result(clarabel.DefaultSolver(P, q, A, b, cones, opts).solve())
    except BaseException as exc:
        if not solver_panicked(exc):
            raise
        if opts.chordal_decomposition_enable:  # where the panics seen came from: once without
            opts.chordal_decomposition_enable = False
            return _run(P, q, A, b, cones, opts)
        return _panic_result(exc)


def _panic_result(exc: BaseException) -> BackendResult:
    """A failed result for a Clarabel panic, so that the cascade tries its other solvers."""
    return BackendResult(y=None, status="failed", raw_status=f"Clarabel panicked ({exc})")


class _Pattern:
    r"""The CSC layout of the nonzeros of a dense matrix, to gather its values in CSC order.

    For a dense ``M`` of shape ``(m, n)`` with nonzero mask ``mask``: ``indptr`` and
    ``indices`` are the CSC structure, ``take`` the flat (row-major) positions of the
    nonzeros in column-major order, so that ``M.ravel()[take]`` is the CSC data.
    """

    __slots__ = ("shape", "indptr", "indices", "take")

    def __init__(self, mask: np.ndarray) -> None:
        m, n = mask.shape
        cols, rows = np.nonzero(mask.T)
        self.shape = (m, n)
        self.indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.count_nonzero(mask, axis=0), out=self.indptr[1:])
        self.indices = rows.astype(np.int64)
        self.take = rows * n + cols

    def data(self, M: np.ndarray) -> np.ndarray:
        return M.ravel()[self.take]

    def matrix(self, M: np.ndarray) -> sp.csc_matrix:
        return sp.csc_matrix((self.data(M), self.indices, self.indptr), shape=self.shape)


def _merge_copies(C: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""Merge identical rows of :math:`C y \le d`, keeping the smallest right-hand side."""
    if C.shape[0] < MERGE_ROWS_FROM:
        return C, d
    rows = np.ascontiguousarray(C + 0.0)  # + 0.0 turns -0.0 into 0.0: equal rows, equal bytes
    as_bytes = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
    _, first, inverse = np.unique(as_bytes, return_index=True, return_inverse=True)
    if first.size == C.shape[0]:
        return C, d
    d_min = np.full(first.size, np.inf)
    np.minimum.at(d_min, inverse.reshape(-1), d)
    return C[first], d_min


def _key(options: dict | None) -> tuple:
    return tuple(sorted((options or {}).items()))


def solve_qp(qp: QPData, *, solver_options: dict | None = None) -> BackendResult:
    r"""Solve the QP ``qp`` with its residuals as unknowns.

    Clarabel gets the unknowns :math:`[y;\, r]`, the cost :math:`\|r\|^2`
    (:math:`P = \mathrm{blkdiag}(0, 2I)`, :math:`q = 0`) and the constraints
    :math:`L y - r = m`, :math:`E y = g` (zero cone), :math:`C y \le d` (non-negative orthant);
    it returns :math:`y`. This is the least-squares QP (34) itself, with the cost written as
    what it is.

    Why not :math:`P = H`, :math:`q = f` of (34): that form drops the constant :math:`m^\top m`,
    so the solver's objective is the level cost *minus* :math:`m^\top m`, a small difference of
    large numbers when the right-hand sides are large, and Clarabel's relative gap tolerance
    then bounds the error by a fraction of :math:`m^\top m` instead of the cost (a level cost of
    66 came out 6e-4 too high, "solved", with :math:`m^\top m = 5\cdot 10^8`). Shifting
    :math:`y` to the unconstrained least-squares point does not help either: the objective
    becomes a cost *excess* near zero, and on levels with free directions the iterates then
    drift without converging.

    A solver built for an earlier QP with the same sizes and sparsity pattern is updated with
    the new numbers instead of being built again. Only without equilibration (the default,
    :data:`QP_SETTINGS`): an updated solver keeps the scaling it computed for its first data,
    so with ``solver_options={"equilibrate_enable": True}`` every QP gets a new solver, and the
    answer never depends on what was solved before.
    """
    ny, p = qp.n_y, qp.L.shape[0]
    C, d = _merge_copies(qp.C, qp.d)
    t, m = qp.g.size, d.size
    A = np.zeros((p + t + m, ny + p))
    A[:p, :ny] = qp.L
    A[:p, ny:] = -np.eye(p)
    A[p : p + t, :ny] = qp.E
    A[p + t :, :ny] = C
    b = np.concatenate([qp.m, qp.g, d])
    if A.shape[0] == 0:  # nothing at all: one empty constraint block
        A, b, t = np.zeros((1, ny)), np.zeros(1), 1
    A_mask = A != 0.0
    key = (ny, p, t, m, np.packbits(A_mask).tobytes(), _key(solver_options))
    q = np.zeros(ny + p)
    keep = not {**QP_SETTINGS, **(solver_options or {})}.get("equilibrate_enable", True)
    entry = _cache.get(key) if keep else None
    if entry is not None:
        solver, A_pat = entry
        try:
            solver.update(q=q, A=A_pat.data(A), b=b)
            return _result(solver.solve(), ny)
        except BaseException as exc:
            if not solver_panicked(exc):
                raise
            _cache.drop(key)
            return _panic_result(exc)
    A_pat = _Pattern(A_mask)
    diag = np.arange(ny, ny + p)
    P = sp.csc_matrix((np.full(p, 2.0), (diag, diag)), shape=(ny + p, ny + p))
    cones = []
    if p + t:
        cones.append(clarabel.ZeroConeT(p + t))
    if m:
        cones.append(clarabel.NonnegativeConeT(m))
    try:
        solver = clarabel.DefaultSolver(
            P, q, A_pat.matrix(A), b, cones, settings(QP_SETTINGS, solver_options)
        )
        res = _result(solver.solve(), ny)
    except BaseException as exc:
        if not solver_panicked(exc):
            raise
        return _panic_result(exc)
    if keep and res.ok and solver.is_data_update_allowed():
        _cache.put(key, (solver, A_pat))
    return res


def _triplets(M: np.ndarray, row0: int, sign: float = 1.0):
    """Row indices (offset by ``row0``), column indices and values of the nonzeros of ``M``."""
    r, c = np.nonzero(M)
    return r + row0, c, sign * M[r, c]


def _epigraph_triplets(sdp: SDPData, row0: int, order: int):
    r"""Rows of :math:`A\tilde z` and :math:`b` for the epigraph block in a PSD cone.

    Clarabel's cone rows are :math:`b - A\tilde z = \mathrm{svec}(S)` with :math:`S` the
    matrix the cone constrains (of the given ``order``, the epigraph block :math:`M` in its
    top-left corner). :math:`M_{00} = \gamma = c^\top\tilde z`, :math:`M_{0,i+1} = r_i =
    R_i\tilde z - s_i`, :math:`M_{i+1,i+1} = 1`; the svec position of entry :math:`(i, j)`,
    :math:`i \le j`, is :math:`j(j+1)/2 + i`, and off-diagonal entries carry :math:`\sqrt 2`.
    """
    p = sdp.R.shape[0]
    k = np.arange(1, p + 1)
    pos_gamma, pos_r, pos_one = 0, k * (k + 1) // 2, k * (k + 1) // 2 + k
    b = np.zeros(order * (order + 1) // 2)
    b[pos_r] = -np.sqrt(2.0) * sdp.s
    b[pos_one] = 1.0
    rg, cg, vg = _triplets(sdp.c[None, :], row0 + pos_gamma, -1.0)
    rr, cr, vr = _triplets(sdp.R, 0, -np.sqrt(2.0))
    rr = row0 + pos_r[rr]
    return (np.concatenate([rg, rr]), np.concatenate([cg, cr]), np.concatenate([vg, vr]), b)


def solve_sdp(
    sdp: SDPData, *, single_cone: bool = False, solver_options: dict | None = None
) -> BackendResult:
    r"""Solve the SDP ``sdp`` of (67).

    Minimise :math:`\gamma` subject to :math:`F(\tilde z) \preceq 0` and
    :math:`E\tilde z = g`. With ``single_cone=True`` the whole :math:`-F` is one PSD cone.
    """
    nv, p = sdp.n_var, sdp.R.shape[0]
    G, h = _merge_copies(sdp.G, sdp.h)
    q, t = G.shape[0], sdp.g.size
    blocks, rhs, cones = [], [], []  # blocks: (rows, cols, values) of A
    row = 0
    if t:
        blocks.append(_triplets(sdp.E, row))
        rhs.append(sdp.g)
        cones.append(clarabel.ZeroConeT(t))
        row += t
    if single_cone:
        order = p + 1 + q
        *block, b = _epigraph_triplets(sdp, row, order)
        j = np.arange(p + 1, order)  # -F = diag(M, diag(h - G z)): the diagonal entries
        pos = j * (j + 1) // 2 + j
        b[pos] = h
        rg, cg, vg = _triplets(G, 0)
        blocks += [tuple(block), (row + pos[rg], cg, vg)]
        rhs.append(b)
        cones.append(clarabel.PSDTriangleConeT(order))
    else:
        if q:
            blocks.append(_triplets(G, row))
            rhs.append(h)
            cones.append(clarabel.NonnegativeConeT(q))
            row += q
        *block, b = _epigraph_triplets(sdp, row, p + 1)
        blocks.append(tuple(block))
        rhs.append(b)
        cones.append(clarabel.PSDTriangleConeT(p + 1))
    b = np.concatenate(rhs)
    rows, cols, vals = (np.concatenate(parts) for parts in zip(*blocks, strict=True))
    return _run(
        _empty(nv),
        sdp.c,
        _csc(rows, cols, vals, (b.size, nv)),
        b,
        cones,
        settings(SDP_SETTINGS, solver_options),
    )


def _csc(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, shape) -> sp.csc_matrix:
    """A CSC matrix from distinct (row, column, value) triplets, sorted with numpy."""
    order = np.lexsort((rows, cols))
    indptr = np.zeros(shape[1] + 1, dtype=np.int64)
    np.cumsum(np.bincount(cols, minlength=shape[1]), out=indptr[1:])
    return sp.csc_matrix((vals[order], rows[order].astype(np.int64), indptr), shape=shape)


_EMPTY: dict[int, sp.csc_matrix] = {}


def _empty(n: int) -> sp.csc_matrix:
    """The zero ``(n, n)`` matrix (the SDP has no quadratic cost); read only, kept by size."""
    if n not in _EMPTY:
        _EMPTY[n] = sp.csc_matrix((n, n))
    return _EMPTY[n]
