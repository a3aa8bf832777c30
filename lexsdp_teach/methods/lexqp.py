r"""The lexicographic QP: one QP with slack variables per level, thesis (39)-(47).

At each level the unknown is :math:`y = [z;\, w]` and the QP of thesis (34) reads

.. math::

    \min_{z,\,w}\; \|A z - b\|^2 + \rho\|w\|^2
    \quad\text{s.t.}\quad
    \begin{bmatrix} C & -I \\ C_h & 0 \end{bmatrix}
    \begin{bmatrix} z \\ w \end{bmatrix} \le \begin{bmatrix} d \\ d_h \end{bmatrix},
    \qquad [E_l\;\; 0]\, y = g_l,

i.e. :math:`H = 2\,\mathrm{blkdiag}(A^\top A, \rho I)` and :math:`f = [-2 A^\top b;\; 0]`.
With only equality rows this is (39)/(41); with only inequality rows (44)/(47); with both, the
cost (112) of Appendix A.1. The cascade around it (locking, keeping rows) is
:mod:`lexsdp_teach.methods.cascade`.
"""

from __future__ import annotations

import numpy as np

from ..problems import LevelProblem, QPData

__all__ = ["build_level_qp"]


def build_level_qp(problem: LevelProblem) -> QPData:
    r"""Return the QP data (:math:`L, m, C, d, E, g`; :math:`H = 2L^\top L`) of one level.

    Parameters
    ----------
    problem
        The level, in reduced unknowns :math:`z \in \mathbb{R}^k`, with :math:`r_i` slacks.

    Returns
    -------
    QPData
        Variables :math:`y = [z; w] \in \mathbb{R}^{k + r_i}`.
    """
    k, ri = problem.k, problem.r_i
    re = problem.A.shape[0]
    L = np.zeros((re + ri, k + ri))
    L[:re, :k] = problem.A
    L[re:, k:] = np.sqrt(problem.slack_weight) * np.eye(ri)
    m = np.concatenate([problem.b, np.zeros(ri)])
    s = problem.C_hard.shape[0]
    C = np.zeros((ri + s, k + ri))
    C[:ri, :k] = problem.C
    C[:ri, k:] = -np.eye(ri)
    C[ri:, :k] = problem.C_hard
    d = np.concatenate([problem.d, problem.d_hard])
    E = np.hstack([problem.E_lock, np.zeros((problem.E_lock.shape[0], ri))])
    return QPData(L=L, m=m, C=C, d=d, E=E, g=problem.g_lock.copy(), n_x=k)
