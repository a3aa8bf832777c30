r"""The null-space projection hierarchy of least squares, thesis (24)-(32).

With :math:`x_0 = 0` and :math:`P_0 = I`, each level :math:`i` (equality rows :math:`J_i x =
b_i`) updates

.. math::

    A_i = J_i P_{i-1}, \qquad
    x_i = x_{i-1} + A_i^{+}\,(b_i - J_i x_{i-1}), \qquad
    P_i = P_{i-1} - A_i^{+} A_i,

which is (32) written recursively. The answer is the minimum-norm point of the lexicographic
optimum set (every increment lies in the row space of :math:`A_i`).

The computation does not subtract projectors: :math:`P_{i-1} - A_i^+ A_i` loses
orthogonality a little at every level, and on nearly parallel rows (condition 1e6) the
accumulated error makes the next :math:`A_i^+` explode. Instead :math:`P_{i-1} = N N^\top`
is carried as an orthonormal basis :math:`N` of the free directions (an SVD complement,
:func:`lexsdp_teach.linalg.complement`); then :math:`A_i = (J_i N) N^\top`,
:math:`A_i^+ = N (J_i N)^+`, and :math:`N` is replaced by :math:`N B` with :math:`B` a basis of
the null space of :math:`J_i N`. The projector :math:`P = N N^\top` is returned in
``Solution.info["projector"]``.

Rank decisions are made relative to each row's norm
(:data:`lexsdp_teach.linalg.RANK_RTOL`), so a row the levels above already fixed is no row,
whatever its units; ``sv_cutoff`` (absolute) additionally drops singular values of
:math:`J_i N` at or below it. Near a singularity the pseudo-inverse explodes as :math:`1/s`;
``damping`` :math:`\lambda > 0` replaces it with :math:`s / (s^2 + \lambda^2)` (damped least
squares), trading accuracy for bounded answers. The basis update always uses the undamped rank.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import MethodError
from ..linalg import RANK_RTOL, SV_CUTOFF, reduce_rows, row_norms, singular_values, svd
from ..solution import Solution, level_results
from ..tasks import Level

__all__ = ["solve_ls"]


def _non_negative(name: str, value) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise MethodError(f"{name} must be a number >= 0, got {value!r}") from exc
    if not np.isfinite(v) or v < 0 or isinstance(value, bool):
        raise MethodError(f"{name} must be a finite number >= 0, got {value!r}")
    return v


def _rank(EN: np.ndarray, norms: np.ndarray, sv_cutoff: float) -> int:
    """Directions used: relative to each row's norm, and above the absolute ``sv_cutoff``."""
    live = norms > 0
    if not live.any():
        return 0
    rel = singular_values(EN[live] / norms[live, None])
    s = singular_values(EN)
    return int(min(np.count_nonzero(rel > RANK_RTOL), np.count_nonzero(s > sv_cutoff)))


def solve_ls(
    levels: list[Level], n: int, bounds=None, *, sv_cutoff: float = SV_CUTOFF, damping: float = 0.0
) -> Solution:
    r"""Solve an equality-only stack by the null-space projection hierarchy (32).

    Parameters
    ----------
    levels
        The grouped stack; every task must be an equality.
    n
        Number of unknowns.
    bounds
        Must be ``None``: least squares cannot respect a hard box.
    sv_cutoff
        Absolute singular-value cutoff for :math:`(J_i P_{i-1})^+`.
    damping
        Damping factor :math:`\lambda \ge 0`.

    Returns
    -------
    Solution
        ``x`` of shape ``(n,)``; ``info["projector"]`` the final :math:`P`, ``(n, n)``.
    """
    if bounds is not None:
        raise MethodError(
            "least squares cannot respect hard bounds",
            hint="use method='lexqp' or 'lexsdp' for bounds, or drop bounds=",
        )
    sv_cutoff = _non_negative("sv_cutoff", sv_cutoff)
    damping = _non_negative("damping", damping)
    for lv in levels:
        for t in lv.tasks:
            if not t.is_equality:
                raise MethodError(
                    "least squares handles equality tasks only; this one is an inequality",
                    task=t.name,
                    level=lv.priority,
                    hint="use method='lexqp' or method='lexsdp', which handle inequalities",
                )
    t_start = time.perf_counter()
    x = np.zeros(n)
    N = np.eye(n)
    info = []
    constant = []
    for lv in levels:
        t0 = time.perf_counter()
        dof_before = N.shape[1]
        norms = row_norms(lv.E)
        EN, fixed = reduce_rows(lv.E, N, norms)
        if N.shape[1] and lv.E.shape[0]:
            r = _rank(EN, norms, sv_cutoff)
            U, s, Vt = svd(EN, full_matrices=True)
            inv = s[:r] / (s[:r] ** 2 + damping**2)
            x = x + N @ (Vt[:r].T @ (inv * (U[:, :r].T @ (lv.g - lv.E @ x))))
            N = N @ Vt[r:].T
        info.append((time.perf_counter() - t0, dof_before, N.shape[1]))
        constant.append(
            {t.name: np.flatnonzero(fixed[lv.eq_owner == i]) for i, t in enumerate(lv.tasks)}
        )
    results = level_results(levels, x, 1.0)
    for res, (dt, before, after), fixed in zip(results, info, constant, strict=True):
        res.status, res.solve_time = "analytic", dt
        res.dof_before, res.dof_after = before, after
        res.constant_rows = fixed
    return Solution(
        x=x,
        levels=results,
        method="ls",
        backend=None,
        solve_time=time.perf_counter() - t_start,
        info={"projector": N @ N.T},
    )
