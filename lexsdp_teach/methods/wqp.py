r"""The weighted QP ("pseudo-hierarchy"), thesis (36)-(38).

All equality tasks go into one cost, each scaled by its weight over a normalisation factor,

.. math::

    \min_x \sum_i \frac{w_i}{h_i} \|J_i x - b_i\|^2
    \quad\text{s.t.}\quad C x \le d \;\;\text{(every inequality task, hard)},\;\; l \le x \le u,

which differs from (38) only by the constant :math:`\sum_i (w_i/h_i) b_i^\top b_i`.
:math:`h_i = \|H_i\|_2 = 2\|J_i\|_2^2` is the spectral norm of the task's Hessian
:math:`H_i = 2 J_i^\top J_i`, so that the weights compare tasks of different scale.

Weights: a task's own ``weight`` if given, otherwise :math:`w = \kappa^{-(\ell - 1)}` for the
task on the :math:`\ell`-th level from the top, with :math:`\kappa` = ``weight_ratio``. As
:math:`\kappa \to \infty` the answer approaches the strict hierarchy on equality stacks, but the
QP's Hessian spans :math:`\kappa^{L-1}` orders and the solver's tolerance soon hides the lower
levels: the weighted QP cannot replace a strict hierarchy with many levels.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..linalg import row_norms
from ..problems import QPData
from ..tasks import Level
from .cascade import bound_rows, far_rows, stack_scale

__all__ = ["build_wqp", "far_hard_rows", "task_weights"]


def task_weights(levels: list[Level], weight_ratio: float) -> dict[str, float]:
    """Return the weight :math:`w_i` of every equality task (own weight, or by level)."""
    out = {}
    for rank, lv in enumerate(levels):
        for t in lv.tasks:
            if t.is_equality:
                out[t.name] = t.weight if t.weight is not None else weight_ratio ** (-rank)
    return out


TINY_WEIGHT = 1e-10
"""A weight this many times smaller than the largest is below what the solver resolves."""


def _warn_tiny(levels: list[Level], weights: dict[str, float]) -> None:
    if not weights:
        return
    top = max(weights.values())
    tiny = [name for name, w in weights.items() if w < TINY_WEIGHT * top]
    if tiny:
        warnings.warn(
            f"weighted QP: the weights of {', '.join(map(repr, tiny))} are below "
            f"{TINY_WEIGHT:g} of the largest: the solver's tolerance hides these tasks (use a "
            "smaller weight_ratio, fewer levels, or method='lexqp')",
            UserWarning,
            stacklevel=4,
        )


def build_wqp(
    levels: list[Level], n: int, bounds=None, *, weight_ratio: float = 100.0
) -> tuple[QPData, dict[str, float]]:
    r"""Return the QP data of (36) and the weights used.

    Returns
    -------
    QPData
        Variables :math:`y = x \in \mathbb{R}^n`; :math:`L` stacks
        :math:`\sqrt{w_i/h_i}\,J_i`, :math:`m` stacks :math:`\sqrt{w_i/h_i}\,b_i`.
    dict
        Task name -> weight :math:`w_i`.
    """
    weights = task_weights(levels, weight_ratio)
    L_rows, m_rows, C_rows, d_rows = [], [], [], []
    for lv in levels:
        for t in lv.tasks:
            if t.is_equality:
                h = 2.0 * np.linalg.norm(t.J, 2) ** 2
                scale = np.sqrt(weights[t.name] / h) if h > 0 else 0.0
                L_rows.append(scale * t.J)
                m_rows.append(scale * t.rhs)
            else:
                live = np.isfinite(t.rhs)  # rhs +inf: no bound
                C_rows.append(t.J[live])
                d_rows.append(t.rhs[live])
    _warn_tiny(levels, weights)
    Cb, db, _ = bound_rows(bounds, n)
    C_rows.append(Cb)
    d_rows.append(db)
    L = np.vstack(L_rows) if L_rows else np.zeros((0, n))
    m = np.concatenate(m_rows) if m_rows else np.zeros(0)
    qp = QPData(
        L=L,
        m=m,
        C=np.vstack(C_rows),
        d=np.concatenate(d_rows),
        E=np.zeros((0, n)),
        g=np.zeros(0),
        n_x=n,
    )
    return qp, weights


def far_hard_rows(levels: list[Level], qp: QPData) -> np.ndarray:
    r"""The hard rows of ``qp`` that stand for "no bound", boolean ``(rows of C,)``.

    A row farther from the origin than :data:`~lexsdp_teach.methods.cascade.FAR_RATIO` times
    :func:`~lexsdp_teach.methods.cascade.stack_scale` (the cascade's rule): a bound written as
    a huge number (1e12, 1e20). It cannot be active near the answer, but its right-hand side
    would dominate the solver's scaling (Clarabel then stops with "InsufficientProgress", or
    even "infeasible"): :func:`lexsdp_teach.solve` leaves it out and checks it at the answer.
    """
    return far_rows(qp.d, row_norms(qp.C), stack_scale(levels))
