r"""The null-space projection hierarchy of least squares, thesis (24)-(32).

With :math:`x_0 = 0` and :math:`P_0 = I`, each level :math:`i` (equality rows :math:`J_i x =
b_i`) updates

.. math::

    A_i = J_i P_{i-1}, \qquad
    x_i = x_{i-1} + A_i^{+}\,(b_i - J_i x_{i-1}), \qquad
    P_i = P_{i-1} - A_i^{+} A_i,

which is (32) written recursively: :math:`P_{i-1} (J_i P_{i-1})^+ = (J_i P_{i-1})^+` because
:math:`P_{i-1}` is a symmetric projector, and :math:`P_i = P_{i-1}(I - A_i^+ A_i)` is the
:math:`P_{i-1} P_i'` of (30). The answer is the minimum-norm point of the lexicographic
optimum set (every increment lies in the row space of :math:`A_i`).

Rank deficiency: singular values of :math:`A_i` at or below ``sv_cutoff`` (absolute) count as
zero. Near a singularity the pseudo-inverse explodes as :math:`1/s`; ``damping`` :math:`\lambda
> 0` replaces it with :math:`s / (s^2 + \lambda^2)` (damped least squares), trading accuracy for
bounded answers. The projector always uses the undamped, cut-off :math:`A_i^+`.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import MethodError
from ..linalg import SV_CUTOFF, pinv
from ..solution import LevelResult, Solution
from ..tasks import Level
from .cascade import level_results

__all__ = ["solve_ls"]


def solve_ls(levels: list[Level], n: int, bounds=None, *, sv_cutoff: float = SV_CUTOFF,
             damping: float = 0.0) -> Solution:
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
    """
    if bounds is not None:
        raise MethodError(
            "least squares cannot respect hard bounds",
            hint="use method='lexqp' or 'lexsdp' for bounds, or drop bounds=",
        )
    if sv_cutoff < 0 or damping < 0:
        raise MethodError("sv_cutoff and damping must be >= 0")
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
    P = np.eye(n)
    info = []
    for lv in levels:
        t0 = time.perf_counter()
        A = lv.E @ P
        A_pinv = pinv(A, sv_cutoff)
        step_inv = A_pinv if damping == 0 else pinv(A, sv_cutoff, damping)
        dof_before = int(round(np.trace(P)))
        x = x + step_inv @ (lv.g - lv.E @ x)
        P = P - A_pinv @ A
        info.append((time.perf_counter() - t0, dof_before, int(round(np.trace(P)))))
    results: list[LevelResult] = level_results(levels, x, 1.0)
    for res, (dt, before, after) in zip(results, info, strict=True):
        res.status, res.solve_time = "analytic", dt
        res.dof_before, res.dof_after = before, after
    return Solution(x=x, levels=results, method="ls", backend=None,
                    solve_time=time.perf_counter() - t_start,
                    info={"projector": P})
