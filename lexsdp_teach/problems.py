r"""The data handed to a solver: one level's problem, as a QP and as an SDP.

Every strict-hierarchy method solves, level after level, the same mathematical problem
(thesis (44), (47), (112)): with the levels above already fixed,

.. math::

    \min_{z,\,w}\; \|A z - b\|^2 + \rho\,\|w\|^2
    \quad\text{s.t.}\quad C z - w \le d,\quad C_h z \le d_h,\quad E_l z = g_l,

where :math:`x = x_0 + N z` parametrises what the levels above left free, :math:`A z = b` are
the level's equality rows, :math:`C z \le d` its inequality rows (with slacks :math:`w`),
:math:`C_h z \le d_h` the hard rows (bounds and inequality rows kept from above), and
:math:`E_l z = g_l` locked equalities when they are not eliminated. A :class:`LevelProblem`
holds exactly these matrices. :func:`lexsdp_teach.build_level_qp` turns it into the QP data
(:math:`H, f, C, d, E, g`) of thesis (34); :func:`lexsdp_teach.build_level_sdp` into the LMI
data of thesis (67), (82)-(86).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["LevelProblem", "QPData", "SDPData"]


def _fmt(name: str, a: np.ndarray) -> str:
    return f"{name}: {a.shape}"


@dataclass
class LevelProblem:
    r"""One level of the lexicographic cascade, in the reduced unknowns :math:`z`.

    Attributes
    ----------
    priority, task_names
        Which level this is.
    A, b
        Equality rows, shapes ``(r_e, k)``, ``(r_e,)``.
    C, d
        The level's inequality rows (each gets a slack), ``(r_i, k)``, ``(r_i,)``.
    C_hard, d_hard
        Hard inequality rows, ``(s, k)``, ``(s,)``.
    E_lock, g_lock
        Locked equalities kept as constraints, ``(t, k)``, ``(t,)`` (empty when eliminated).
    x0, N
        :math:`x = x_0 + N z`; shapes ``(n,)``, ``(n, k)``.
    slack_weight
        :math:`\rho > 0`.
    hard_labels
        For each hard row, a text naming where it comes from (for error messages).
    """

    priority: int
    task_names: tuple[str, ...]
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    d: np.ndarray
    C_hard: np.ndarray
    d_hard: np.ndarray
    E_lock: np.ndarray
    g_lock: np.ndarray
    x0: np.ndarray
    N: np.ndarray
    slack_weight: float = 1.0
    hard_labels: list[str] = field(default_factory=list)

    @property
    def k(self) -> int:
        """Number of reduced unknowns :math:`z`."""
        return self.N.shape[1]

    @property
    def r_i(self) -> int:
        """Number of slack variables (the level's inequality rows)."""
        return self.C.shape[0]

    def cost(self, z: np.ndarray) -> float:
        r"""Return :math:`\|A z - b\|^2 + \rho\|\max(C z - d, 0)\|^2` (slacks at their optimum)."""
        e = self.A @ z - self.b
        w = np.maximum(self.C @ z - self.d, 0.0)
        return float(e @ e + self.slack_weight * (w @ w))

    def x_of(self, z: np.ndarray) -> np.ndarray:
        """Return :math:`x = x_0 + N z`."""
        return self.x0 + self.N @ z

    def __repr__(self) -> str:
        parts = ", ".join(_fmt(n, getattr(self, n)) for n in ("A", "C", "C_hard", "E_lock", "N"))
        return f"LevelProblem(priority={self.priority}, tasks={self.task_names}, {parts})"


@dataclass
class QPData:
    r"""A QP in least-squares form (thesis (34)-(35)).

    .. math::

        \min_y\; \|L y - m\|^2 = \tfrac12 y^\top H y + f^\top y + m^\top m
        \quad\text{s.t.}\quad C y \le d,\quad E y = g,

    with :math:`H = 2 L^\top L` and :math:`f = -2 L^\top m`.

    Attributes
    ----------
    L, m
        Cost factors, ``(p, n_y)``, ``(p,)``.
    C, d
        Inequalities, ``(q, n_y)``, ``(q,)``.
    E, g
        Equalities, ``(t, n_y)``, ``(t,)``.
    n_x
        The first ``n_x`` entries of :math:`y` are the unknowns; the rest are slacks.
    """

    L: np.ndarray
    m: np.ndarray
    C: np.ndarray
    d: np.ndarray
    E: np.ndarray
    g: np.ndarray
    n_x: int

    @property
    def n_y(self) -> int:
        """Number of QP variables."""
        return self.L.shape[1]

    @property
    def H(self) -> np.ndarray:
        r"""Hessian :math:`H = 2 L^\top L`, ``(n_y, n_y)``."""
        return 2.0 * self.L.T @ self.L

    @property
    def f(self) -> np.ndarray:
        r"""Linear term :math:`f = -2 L^\top m`, ``(n_y,)``."""
        return -2.0 * self.L.T @ self.m

    def objective(self, y: np.ndarray) -> float:
        r"""Return :math:`\|L y - m\|^2`."""
        r = self.L @ y - self.m
        return float(r @ r)

    def __repr__(self) -> str:
        return (
            f"QPData(n_y={self.n_y}, {_fmt('H', self.H)}, {_fmt('C', self.C)}, {_fmt('E', self.E)})"
        )


@dataclass
class SDPData:
    r"""An SDP in the form of thesis (67), built from a level (thesis (81)-(86)).

    Unknown :math:`\tilde z = [z;\, w;\, \gamma]`; minimise :math:`c^\top \tilde z = \gamma`
    subject to

    * the epigraph LMI (68)-(69), (83)-(84), in the form (119) that keeps the constant term:

      .. math:: M(\tilde z) = \begin{bmatrix} \gamma & r^\top \\ r & I_p \end{bmatrix}
                \succeq 0, \qquad r = R \tilde z - s,

      which by the Schur complement is :math:`\gamma \ge \|r\|^2`;
    * the diagonal LMI (73)-(75), (85)-(86): :math:`\operatorname{diag}(G \tilde z - h)
      \preceq 0`;
    * the equalities :math:`E \tilde z = g`.

    Attributes
    ----------
    c
        Cost vector, ``(n_var,)``: zeros and a one for :math:`\gamma`.
    R, s
        Epigraph residual map, ``(p, n_var)``, ``(p,)``.
    G, h
        Diagonal-LMI rows, ``(q, n_var)``, ``(q,)``; the first ``n_slack_rows`` carry slacks
        (85), the rest are hard rows (86).
    E, g
        Equalities, ``(t, n_var)``, ``(t,)``.
    n_x, n_w
        Sizes of :math:`z` and :math:`w` inside :math:`\tilde z`.
    """

    c: np.ndarray
    R: np.ndarray
    s: np.ndarray
    G: np.ndarray
    h: np.ndarray
    E: np.ndarray
    g: np.ndarray
    n_x: int
    n_w: int
    n_slack_rows: int

    @property
    def n_var(self) -> int:
        """Number of SDP unknowns, :math:`k + r_i + 1`."""
        return self.c.size

    @property
    def block_sizes(self) -> tuple[int, ...]:
        """Sizes of the diagonal blocks of :math:`F`: the epigraph block, then 1x1 blocks."""
        return (self.R.shape[0] + 1,) + (1,) * self.G.shape[0]

    @property
    def size(self) -> int:
        r"""Order of the full matrix :math:`F(\tilde z)`."""
        return sum(self.block_sizes)

    def F_matrices(self) -> list[np.ndarray]:
        r"""Return the LMI matrices :math:`[F_0, F_1, \dots, F_{n_{var}}]` of thesis (67).

        :math:`F(\tilde z) = F_0 + \sum_i F_i \tilde z_i \preceq 0`; each dense,
        ``(size, size)``, with
        :math:`F = \operatorname{diag}(-M, \operatorname{diag}(G\tilde z - h))` as in (75).
        Meant for printing small examples; the solvers use the structured data.
        """
        p, q = self.R.shape[0], self.G.shape[0]
        size = p + 1 + q
        Fs = []
        for i in range(-1, self.n_var):
            F = np.zeros((size, size))
            if i < 0:  # F_0 = -M(0), M(0) = [[0, -s^T], [-s, I]]
                F[0, 1 : p + 1] = self.s
                F[1 : p + 1, 0] = self.s
                F[1 : p + 1, 1 : p + 1] = -np.eye(p)
                F[p + 1 :, p + 1 :] = -np.diag(self.h)
            else:
                F[0, 0] = -self.c[i]
                F[0, 1 : p + 1] = -self.R[:, i]
                F[1 : p + 1, 0] = -self.R[:, i]
                F[p + 1 :, p + 1 :] = np.diag(self.G[:, i])
            Fs.append(F)
        return Fs

    def F_of(self, zt: np.ndarray) -> np.ndarray:
        r"""Evaluate :math:`F(\tilde z)`, dense ``(size, size)``."""
        Fs = self.F_matrices()
        return Fs[0] + sum(Fi * v for Fi, v in zip(Fs[1:], zt, strict=True))

    def __repr__(self) -> str:
        return (
            f"SDPData(n_var={self.n_var}, blocks={self.block_sizes[0]}+{len(self.h)}x1, "
            f"equalities={self.g.size})"
        )
