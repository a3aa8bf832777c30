r"""Checkers for the exercises of notebook 05, from QP to SDP (thesis 3.1, A.2, A.3).

Three exercises:

* :func:`check_F_matrices` — the matrices :math:`F_0, F_1, F_2` of (67) for the one-unknown
  problem :math:`\min \|2x - 1\|^2` s.t. :math:`x \le 0.25`, in the package's layout;
* :func:`check_schur_complement` — the Schur complement of the block :math:`A` of a given
  :math:`X`, and whether :math:`X \succeq 0`;
* :func:`check_svec` — Clarabel's vectorisation of a given symmetric :math:`3 \times 3` matrix.

The data are available as :func:`exercise_qp`, :func:`exercise_blocks` and
:func:`exercise_matrix`.
"""

from __future__ import annotations

import numpy as np

from ..lmi import qp_to_sdp, svec
from ..problems import QPData
from ._feedback import Feedback, Verdict, as_array, close, compare, missing

__all__ = [
    "exercise_qp",
    "exercise_blocks",
    "exercise_matrix",
    "check_F_matrices",
    "check_schur_complement",
    "check_svec",
]


def exercise_qp() -> QPData:
    r"""Return the QP of exercise 1: :math:`\min_x \|2x - 1\|^2` s.t. :math:`x \le 0.25`."""
    return QPData(L=np.array([[2.0]]), m=np.array([1.0]), C=np.array([[1.0]]),
                  d=np.array([0.25]), E=np.zeros((0, 1)), g=np.zeros(0), n_x=1)


def exercise_blocks() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Return the blocks ``A, B, C`` of :math:`X = [[A, B^\top], [B, C]]` for exercise 2."""
    A = np.array([[2.0, 1.0], [1.0, 2.0]])
    B = np.array([[1.0, 0.0], [2.0, 1.0]])
    C = np.array([[3.0, 1.0], [1.0, 2.0]])
    return A, B, C


def exercise_matrix() -> np.ndarray:
    """Return the symmetric 3x3 matrix of exercise 3."""
    return np.array([[4.0, 1.0, 2.0], [1.0, 5.0, 3.0], [2.0, 3.0, 6.0]])


def _dropped_u_F() -> list[np.ndarray]:
    r"""Return the F matrices of the same problem in the form (68)-(69), which drops u.

    :math:`M = [[\gamma - l x, (Lx)^\top], [L x, I]]` with :math:`l = -2 L^\top m`, then the
    same diagonal block.
    """
    qp = exercise_qp()
    L, m = qp.L[0, 0], qp.m[0]
    ell = -2.0 * L * m
    F0 = np.zeros((3, 3))
    F0[1, 1] = -1.0
    F0[2, 2] = -qp.d[0]
    Fx = np.zeros((3, 3))
    Fx[0, 0] = ell
    Fx[0, 1] = Fx[1, 0] = -L
    Fx[2, 2] = qp.C[0, 0]
    Fg = np.zeros((3, 3))
    Fg[0, 0] = -1.0
    return [F0, Fx, Fg]


def check_F_matrices(Fs) -> Verdict:
    r"""Check ``[F_0, F_1, F_2]`` of the SDP (67) equivalent to :func:`exercise_qp`.

    Unknown :math:`\tilde z = [x, \gamma]`; :math:`F(\tilde z) = F_0 + F_1 x + F_2 \gamma =
    \operatorname{diag}(-M, \; c x - d) \preceq 0` with the epigraph block
    :math:`M = [[\gamma, r], [r, 1]]`, :math:`r = 2x - 1` (the constant kept inside, form
    (119)), then the :math:`1\times 1` block of the inequality (73).

    Parameters
    ----------
    Fs
        A list of three ``(3, 3)`` arrays.

        Whether the matrices are right.
    """
    fb = Feedback("nb05, exercise 1: the F_i of a one-unknown SDP")
    if missing(fb, Fs):
        return fb.done()
    try:
        Fs = list(Fs)
    except TypeError:
        fb.fail("give a list [F0, F1, F2]")
        return fb.done()
    if len(Fs) != 3:
        fb.fail(f"got {len(Fs)} matrices, expected 3",
                "F_0 (the constant part), then one matrix per unknown of z~ = [x, gamma]")
        return fb.done()
    arrs = [as_array(fb, F, (3, 3), f"F_{i}") for i, F in enumerate(Fs)]
    if any(a is None for a in arrs):
        return fb.done()
    ref = qp_to_sdp(exercise_qp()).F_matrices()
    for i, F in enumerate(arrs):
        if not close(F, F.T, 1e-9):
            fb.fail(f"F_{i} is not symmetric", "each F_i is a symmetric matrix; copy every "
                    "off-diagonal entry to its mirror position")
    if not fb.ok:
        return fb.done()
    # The same LMI with r replaced by -r (a congruence by diag(1, -1, 1)) is equally right.
    T = np.diag([1.0, -1.0, 1.0])
    if all(close(F, R) for F, R in zip(arrs, ref, strict=True)):
        return fb.done("Correct: F(z~) = diag(-[[gamma, 2x - 1], [2x - 1, 1]], x - 0.25).")
    if all(close(F, T @ R @ T) for F, R in zip(arrs, ref, strict=True)):
        fb.note("you wrote r = 1 - 2x; that is the same LMI (multiply rows and columns of the "
                "epigraph block by diag(1, -1))")
        return fb.done()
    if all(close(F, D) for F, D in zip(arrs, _dropped_u_F(), strict=True)):
        fb.fail("this is the form (68)-(69), which drops the constant u = 1 from the epigraph",
                "it has the same minimiser, but here gamma is asked to be the cost itself: "
                "keep r = 2x - 1 inside the block, as in (119)")
        return fb.done()
    epi = (slice(0, 2), slice(0, 2))
    if all(close(F[epi], -R[epi]) for F, R in zip(arrs, ref, strict=True)):
        fb.fail("the epigraph block has the wrong sign: you wrote +M",
                "(67) asks F(z~) <= 0 (negative semidefinite), and M >= 0; so F holds -M")
    else:
        for i, (F, R) in enumerate(zip(arrs, ref, strict=True)):
            if not close(F[epi], R[epi]):
                fb.fail(f"the epigraph block (top-left 2x2) of F_{i} is wrong",
                        ["F_0 holds the constant part of -M: -[[0, -1], [-1, 1]]",
                         "F_1 holds the x part of -M: the coefficient of x in r = 2x - 1",
                         "F_2 holds the gamma part of -M: gamma sits at the top-left"][i])
    last = [F[2, 2] for F in arrs]
    last_ref = [R[2, 2] for R in ref]
    if not close(last, last_ref):
        if close(last, [-v for v in last_ref]):
            fb.fail("the inequality block has the wrong sign",
                    "(73): the row x <= 0.25 enters as diag(x - 0.25) <= 0")
        else:
            fb.fail("the 1x1 inequality block (entry [2, 2]) is wrong",
                    "it is x - 0.25: -0.25 in F_0, 1 in F_1, 0 in F_2")
    if any(not close(F[:2, 2], 0) for F in arrs):
        fb.fail("the inequality block is coupled to the epigraph block",
                "F is block diagonal: entries [0, 2] and [1, 2] are zero")
    if fb.ok:
        fb.fail("the matrices differ from the expected ones",
                "F(z~) = diag(-[[gamma, r], [r, 1]], x - 0.25) with r = 2x - 1; read off the "
                "constant part and the coefficients of x and gamma")
    return fb.done()


def check_schur_complement(S, is_psd=None) -> Verdict:
    r"""Check the Schur complement of :math:`A` in :math:`X = [[A, B^\top], [B, C]]`.

    The blocks are those of :func:`exercise_blocks`; optionally also the verdict whether
    :math:`X \succeq 0`.

    Parameters
    ----------
    S
        The Schur complement, shape ``(2, 2)``.
    is_psd
        ``True`` or ``False``: is :math:`X` positive semidefinite? (Optional.)

        Whether the answer is right.
    """
    fb = Feedback("nb05, exercise 2: a Schur complement")
    if missing(fb, S):
        return fb.done()
    S = as_array(fb, S, (2, 2), "S")
    if S is None:
        return fb.done()
    A, B, C = exercise_blocks()
    Ainv = np.linalg.inv(A)
    ref = C - B @ Ainv @ B.T
    compare(fb, S, ref, "S", [
        (C - B.T @ Ainv @ B, "this is C - B^T A^-1 B, the formula as printed in (117)",
         "in X = [[A, B^T], [B, C]] the lower-left block is B, so eliminating A gives "
         "C - B A^-1 B^T (the printed one does not even have matching shapes when B is not "
         "square)"),
        (C - B @ A @ B.T, "you multiplied by A instead of A^-1", "S = C - B A^-1 B^T"),
        (A - B.T @ np.linalg.inv(C) @ B,
         "this is the Schur complement of C (eliminating C), not of A",
         "it is also a valid test, because C > 0 here, but the exercise asks for "
         "C - B A^-1 B^T"),
        (C + B @ Ainv @ B.T, "sign error: the Schur complement subtracts B A^-1 B^T from C",
         None)],
        (f"S = {np.round(S, 4).tolist()} is not C - B A^-1 B^T",
         "compute B @ np.linalg.inv(A) @ B.T and subtract it from C"), atol=1e-6, rtol=0)
    if is_psd is not None:
        X = np.block([[A, B.T], [B, C]])
        truth = bool(np.min(np.linalg.eigvalsh(ref)) >= -1e-9)
        if bool(is_psd) != truth:
            if truth:
                fb.fail("X is positive semidefinite: S has eigenvalues "
                        f"{np.round(np.linalg.eigvalsh(ref), 4)} (one is zero)",
                        "A > 0, so X >= 0 exactly when S >= 0; a zero eigenvalue makes X "
                        "singular, not indefinite")
            else:
                fb.fail("X is not positive semidefinite", "look at the eigenvalues of S")
        else:
            fb.note(f"eigenvalues of X: {np.round(np.linalg.eigvalsh(X), 4)}")
    return fb.done("Correct: S = C - B A^-1 B^T.")


def check_svec(v) -> Verdict:
    r"""Check Clarabel's scaled upper-triangle vector of :func:`exercise_matrix`.

    Parameters
    ----------
    v
        Six numbers: the upper triangle read column by column, off-diagonal entries times
        :math:`\sqrt 2`.

        Whether ``v`` is right.
    """
    fb = Feedback("nb05, exercise 3: Clarabel's PSD layout")
    if missing(fb, v):
        return fb.done()
    X = exercise_matrix()
    arr = as_array(fb, v, None, "your vector")
    if arr is None:
        return fb.done()
    arr = arr.reshape(-1)
    if arr.size == 9:
        fb.fail("you gave all 9 entries",
                "a symmetric 3x3 matrix is stored by its upper triangle: 6 numbers")
        return fb.done()
    if arr.size != 6:
        fb.fail(f"got {arr.size} numbers, expected 6 (the upper triangle of a 3x3 matrix)")
        return fb.done()
    iu, ju = np.triu_indices(3)  # row by row
    col_order = np.lexsort((iu, ju))
    plain_col = X[iu[col_order], ju[col_order]]
    if compare(fb, arr, svec(X), "your vector", [
            (plain_col, "the order is right but the off-diagonal entries are not scaled",
             "multiply each off-diagonal entry by sqrt(2), so that svec(X) . svec(Y) = "
             "trace(X Y)"),
            (plain_col * np.where(iu[col_order] == ju[col_order], 1.0, 2.0),
             "the off-diagonal entries are doubled; the factor is sqrt(2), not 2",
             "each off-diagonal entry appears twice in trace(X Y), and the two vectors each "
             "carry one sqrt(2)"),
            (X[iu, ju] * np.where(iu == ju, 1.0, np.sqrt(2.0)),
             "the scaling is right but the order is row by row",
             "Clarabel reads the upper triangle column by column: X00, X01, X11, X02, X12, X22"),
            (X[iu, ju], "row-by-row order and no sqrt(2) scaling",
             "read the upper triangle column by column and scale off-diagonals by sqrt(2)")],
            ("the vector does not match", "column by column: X00, X01, X11, X02, X12, X22; "
             "off-diagonal entries times sqrt(2)"), atol=1e-6, rtol=0):
        return fb.done("Correct: [X00, √2 X01, X11, √2 X02, √2 X12, X22].")
    return fb.done()
