r"""Checkers for the exercises of notebook 05, from QP to SDP (thesis 3.1, A.2, A.3).

Each exercise asks for a function; the checker calls it on data it draws at random and compares
with a reference it computes itself:

* :func:`check_epigraph_F` — the matrices :math:`F_0, F_1, \dots` of (67) for
  :math:`\min \|Lx - m\|^2` s.t. :math:`Cx \le d`, in the notebook's layout
  :math:`F = \operatorname{diag}(-M,\ \operatorname{diag}(Cx - d))`;
* :func:`check_schur_complement` — the Schur complement of :math:`A` in
  :math:`X = [[A, B^\top], [B, C]]` and whether :math:`X \succeq 0`;
* :func:`check_svec` — Clarabel's vectorisation of a symmetric matrix.

The feedback names the kind of mistake and never prints the expected value.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..lmi import SDPData, build_level_sdp, qp_to_sdp, smat, svec
from ..problems import QPData
from ._feedback import Feedback, Verdict, as_array, call, call_own

__all__ = ["check_epigraph_F", "check_schur_complement", "check_svec"]


def _same(a: np.ndarray, b: np.ndarray, atol: float = 1e-8) -> bool:
    return a.shape == b.shape and bool(np.allclose(a, b, atol=atol))


def check_epigraph_F(func: Callable) -> Verdict:
    r"""Check ``func(L, m, C, d) -> [F_0, F_1, ..., F_{n+1}]``, the LMI of (67).

    Unknown :math:`\tilde z = [x, \gamma]`, :math:`x \in \mathbb{R}^n`;
    :math:`F(\tilde z) = F_0 + \sum_i F_i \tilde z_i = \operatorname{diag}(-M,\
    \operatorname{diag}(Cx - d)) \preceq 0` with :math:`M = [[\gamma, r^\top], [r, I]]`,
    :math:`r = Lx - m` (the constant kept inside, form (119)). The sign of :math:`r` may be
    flipped (the same LMI after a congruence).

    Parameters
    ----------
    func : callable
        ``func(L, m, C, d)`` with ``L`` of shape ``(p, n)``, ``m`` ``(p,)``, ``C`` ``(s, n)``,
        ``d`` ``(s,)`` (``s`` may be 0); returns ``n + 2`` symmetric matrices of order
        ``1 + p + s``.

    Returns
    -------
    Verdict
        True when every generated problem is answered right.
    """
    fb = Feedback("nb05, exercise 1: the F_i of the SDP (67)")
    rng = np.random.default_rng(51)
    forbidden = [qp_to_sdp, build_level_sdp, SDPData.F_matrices, SDPData.F_of]
    for p, n, s in [(1, 1, 1), (2, 2, 1), (3, 2, 2), (2, 3, 0)]:
        L, m = rng.normal(size=(p, n)), rng.normal(size=p)
        C, d = rng.normal(size=(s, n)), rng.normal(size=s)
        out = call_own(
            fb,
            func,
            L.copy(),
            m.copy(),
            C.copy(),
            d.copy(),
            forbidden=forbidden,
            returns="a list of n + 2 matrices (F_0, one per x_i, F_gamma)",
        )
        if out is None:
            return fb.done()
        try:
            Fs = list(out)
        except TypeError:
            fb.fail("the function does not return a list of matrices")
            return fb.done()
        if len(Fs) != n + 2:
            fb.fail(
                f"for n = {n} unknowns you returned {len(Fs)} matrices",
                "F_0 (the constant part), one per unknown x_i, one for gamma",
            )
            return fb.done()
        size = 1 + p + s
        arrays = [as_array(fb, F, (size, size), f"F_{i}") for i, F in enumerate(Fs)]
        if any(a is None for a in arrays):
            return fb.done()
        ref = qp_to_sdp(
            QPData(L=L, m=m, C=C, d=d, E=np.zeros((0, n)), g=np.zeros(0), n_x=n)
        ).F_matrices()
        flip = np.diag(np.concatenate([[1.0], -np.ones(p), np.ones(s)]))
        if all(_same(F, R) or _same(F, flip @ R @ flip) for F, R in zip(arrays, ref, strict=True)):
            continue
        epi = slice(0, 1 + p)

        def matches(
            variant: list[np.ndarray], arrays: list[np.ndarray] = arrays, flip: np.ndarray = flip
        ) -> bool:
            return all(
                _same(F, R) or _same(F, flip @ R @ flip)
                for F, R in zip(arrays, variant, strict=True)
            )

        # (119)'s order [[I, r], [r^T, gamma]]: gamma's row and column moved to the end of M
        order_119 = [*range(1, 1 + p), 0, *range(1 + p, size)]
        # (69): the constant m^T m dropped, -l^T x = 2 m^T L x moved into the corner
        dropped = [R.copy() for R in ref]
        dropped[0][0, 1 : 1 + p] = dropped[0][1 : 1 + p, 0] = 0.0
        for i in range(n):
            dropped[1 + i][0, 0] = -2.0 * float(L[:, i] @ m)
        if any(not np.allclose(F, F.T, atol=1e-12) for F in arrays):
            fb.fail("some F_i is not symmetric", "copy every off-diagonal entry to its mirror")
        elif matches([ref[0], ref[-1], *ref[1:-1]]):
            fb.fail(
                "F_gamma is not last",
                "the unknown is z~ = [x, gamma]: F_0, then one matrix per x_i, then F_gamma",
            )
        elif matches([R[np.ix_(order_119, order_119)] for R in ref]):
            fb.fail(
                "your epigraph block is ordered as in (119), [[I, r], [r^T, gamma]]",
                "the same LMI, but the exercise asks for the layout of (69): gamma in the "
                "top-left corner, M = [[gamma, r^T], [r, I]]",
            )
        elif matches(dropped):
            fb.fail(
                "this is (69): the constant m^T m is dropped and -l^T x sits in the corner",
                "a valid LMI whose gamma is the cost minus m^T m; the exercise keeps the "
                "whole residual r = L x - m in the border, so gamma is the level cost",
            )
        elif all(_same(F[epi, epi], -R[epi, epi]) for F, R in zip(arrays, ref, strict=True)):
            fb.fail(
                "the epigraph block has the wrong sign: it holds +M",
                "(67) asks F <= 0 while M >= 0, so F holds -M",
            )
        elif not all(
            np.isclose(F[0, 0], R[0, 0]) and _same(F[1 : 1 + p, 1 : 1 + p], R[1 : 1 + p, 1 : 1 + p])
            for F, R in zip(arrays, ref, strict=True)
        ):
            fb.fail(
                "the corner or the identity of the epigraph block is wrong",
                "-M has -gamma in the corner (only in F_gamma) and -I below it (only in F_0)",
            )
        elif not all(
            _same(F[epi, epi], R[epi, epi]) or _same(F[epi, epi], (flip @ R @ flip)[epi, epi])
            for F, R in zip(arrays, ref, strict=True)
        ):
            fb.fail(
                "the border of the epigraph block is not r = L x - m",
                "F_0's border holds +m (from -r), F_i's border holds minus column i of L; "
                "the constant u = m^T m is not dropped here",
            )
        # from here on the epigraph block is right (the branch above tested it)
        elif s and all(
            _same(F[1 + p :, 1 + p :], -R[1 + p :, 1 + p :])
            for F, R in zip(arrays, ref, strict=True)
        ):
            fb.fail(
                "the inequality block has the wrong sign",
                "(73): the rows C x <= d enter as diag(C x - d) <= 0",
            )
        else:
            fb.fail(
                "the inequality block diag(C x - d) or the coupling is wrong",
                "F is block diagonal; F_0 holds -d on the diagonal of the second block, "
                "F_i holds column i of C there",
            )
        return fb.done()
    return fb.done("Correct: F = diag(-[[gamma, r^T], [r, I]], diag(C x - d)), r = L x - m.")


def _psd_tests(A: np.ndarray, B: np.ndarray, C: np.ndarray) -> list[np.ndarray]:
    """The matrices a student may test for PSD: S computed the usual ways, and X itself."""
    Ainv = np.linalg.inv(A)
    return [
        C - B @ Ainv @ B.T,
        C - B @ (Ainv @ B.T),
        C - B @ np.linalg.solve(A, B.T),
        C - B @ np.linalg.lstsq(A, B.T, rcond=None)[0],
        C - B @ np.linalg.pinv(A) @ B.T,
        C - np.linalg.solve(A, B.T).T @ B.T,
        C - (B @ Ainv) @ B.T,
        np.block([[A, B.T], [B, C]]),
    ]


def _singular_cases(
    A: np.ndarray, B: np.ndarray, rng: np.random.Generator
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    r"""Return cases with a singular, PSD Schur complement :math:`S = v v^\top`.

    They are chosen so that, whichever of the usual formulas computes S (or tests X itself),
    with ``eigvalsh`` or ``eigvals``, some case's smallest eigenvalue comes out as a negative
    round-off: a test against an exact 0 then calls a PSD matrix not PSD.

    Parameters
    ----------
    A : numpy.ndarray
        Positive definite, shape ``(a, a)``.
    B : numpy.ndarray
        Shape ``(c, a)``.
    rng : numpy.random.Generator
        Draws the vectors ``v``, shape ``(c,)``.

    Returns
    -------
    list of tuple
        ``(A, B, C)`` with ``C = B A^-1 B^T + v v^T``.
    """
    chosen: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    caught: set[tuple[int, str]] = set()
    for _ in range(300):
        v = rng.normal(size=B.shape[0])
        C = B @ np.linalg.inv(A) @ B.T + np.outer(v, v)
        tests = _psd_tests(A, B, C)
        negative = {
            (k, how)
            for k, M in enumerate(tests)
            for how, low in [
                ("eigvalsh", np.linalg.eigvalsh(M).min()),
                ("eigvals", np.linalg.eigvals(M).real.min()),
            ]
            if low < 0
        }
        if negative - caught:
            chosen.append((A, B, C))
            caught |= negative
        if len(caught) == 2 * len(tests):
            break
    return chosen


def check_schur_complement(func: Callable) -> Verdict:
    r"""Check ``func(A, B, C) -> (S, psd)``: the Schur complement of :math:`A` and the verdict.

    :math:`X = [[A, B^\top], [B, C]]` with :math:`A \succ 0`;
    :math:`S = C - B A^{-1} B^\top` (117) and ``psd`` whether :math:`X \succeq 0`, which holds
    exactly when :math:`S \succeq 0`. Some cases have a singular :math:`S` (``psd`` true, decided
    with a tolerance relative to the data), chosen so that an exact comparison with 0 fails
    whichever usual formula computes :math:`S`.

    Parameters
    ----------
    func : callable
        ``func(A, B, C)`` with ``A`` of shape ``(a, a)``, ``B`` ``(c, a)``, ``C`` ``(c, c)``;
        returns an array ``(c, c)`` and a bool.

    Returns
    -------
    Verdict
        True when every generated case is answered right.
    """
    fb = Feedback("nb05, exercise 2: a Schur complement")
    rng = np.random.default_rng(52)
    cases = []
    for na, nc, shift in [(2, 2, 0.3), (3, 2, 0.0), (2, 3, -0.3), (3, 3, 1.0)]:
        G = rng.normal(size=(na, na))
        A = G @ G.T + 0.5 * np.eye(na)
        B = rng.normal(size=(nc, na))
        S0 = rng.normal(size=(nc, nc))
        C = B @ np.linalg.solve(A, B.T) + S0 @ S0.T / nc - shift * np.eye(nc)
        cases.append((A, B, C))
    A, B = cases[1][0], cases[1][1]
    for singular in _singular_cases(A, B, rng):
        cases.insert(1, singular)
    for A, B, C in cases:
        out = call(fb, func, A.copy(), B.copy(), C.copy(), returns="S and True/False")
        if out is None:
            return fb.done()
        try:
            S, psd = out
        except (TypeError, ValueError):
            fb.fail("the function does not return two values", "return S, psd")
            return fb.done()
        S = as_array(fb, S, (C.shape[0], C.shape[0]), "S")
        if S is None:
            return fb.done()
        Ainv = np.linalg.inv(A)
        ref = C - B @ Ainv @ B.T
        scale = max(np.linalg.norm(C, 2), np.linalg.norm(B, 2) ** 2 / np.linalg.eigvalsh(A)[0])
        truth = bool(np.linalg.eigvalsh(ref).min() >= -1e-10 * scale)
        if not np.allclose(S, ref, atol=1e-8 * scale):
            square = B.shape[0] == B.shape[1]
            if square and np.allclose(S, C - B.T @ Ainv @ B, atol=1e-8 * scale):
                fb.fail(
                    "this is C - B^T A^-1 B, the formula as printed in (117)",
                    "the lower-left block is B, so eliminating A gives C - B A^-1 B^T",
                )
            elif np.allclose(S, C - B @ A @ B.T, atol=1e-8 * scale):
                fb.fail("you multiplied by A instead of A^-1", "S = C - B A^-1 B^T")
            elif np.allclose(S, C + B @ Ainv @ B.T, atol=1e-8 * scale):
                fb.fail("sign error: the Schur complement subtracts B A^-1 B^T from C")
            elif S.shape == A.shape and np.allclose(
                S, A - B.T @ np.linalg.pinv(C) @ B, atol=1e-8 * scale
            ):
                fb.fail("this is the Schur complement of C, not of A")
            else:
                fb.fail("S is not C - B A^-1 B^T", "eliminate the first block row of X")
            return fb.done()
        if not isinstance(psd, bool | np.bool_):
            fb.fail("the verdict is not True or False")
            return fb.done()
        if bool(psd) != truth:
            if truth:
                fb.fail(
                    "a case with X positive semidefinite was called not PSD",
                    "S may be singular: its smallest eigenvalue is 0 up to round-off, so "
                    "compare it with a tolerance relative to the size of the data, not "
                    "with exactly 0",
                )
            else:
                fb.fail(
                    "a case with X not positive semidefinite was called PSD",
                    "A > 0, so X >= 0 exactly when S has no negative eigenvalue",
                )
            return fb.done()
    return fb.done("Correct: S = C - B A^-1 B^T, and X >= 0 exactly when S >= 0.")


def check_svec(func: Callable) -> Verdict:
    r"""Check ``func(X) -> v``: Clarabel's scaled upper triangle, read column by column.

    Parameters
    ----------
    func : callable
        ``func(X)`` with a symmetric ``X`` of order ``k``; returns ``k (k + 1) / 2`` numbers:
        :math:`X_{00}, \sqrt2 X_{01}, X_{11}, \sqrt2 X_{02}, \dots`.

    Returns
    -------
    Verdict
        True when every generated matrix is answered right.
    """
    fb = Feedback("nb05, exercise 3: Clarabel's PSD layout")
    rng = np.random.default_rng(53)
    for k in (3, 2, 4, 1):
        G = rng.normal(size=(k, k))
        X = G + G.T
        out = call_own(fb, func, X.copy(), forbidden=[svec, smat], returns="a vector")
        if out is None:
            return fb.done()
        v = as_array(fb, out, None, "your vector")
        if v is None:
            return fb.done()
        v = v.reshape(-1)
        ref = svec(X)
        if _same(v, ref, 1e-10):
            continue
        iu, ju = np.triu_indices(k)  # row by row
        by_column = np.lexsort((iu, ju))
        plain = X[iu[by_column], ju[by_column]]
        off = iu[by_column] != ju[by_column]
        if v.size == k * k:
            fb.fail(
                "you gave all k^2 entries",
                "a symmetric matrix is stored by its upper triangle: k (k + 1) / 2 numbers",
            )
        elif v.size != ref.size:
            fb.fail(f"for a {k}x{k} matrix you gave {v.size} numbers, expected k (k + 1) / 2")
        elif _same(v, plain):
            fb.fail(
                "the order is right but the off-diagonal entries are not scaled",
                "multiply each off-diagonal entry by sqrt(2), so that svec(X) . svec(Y) = "
                "trace(X Y)",
            )
        elif _same(v, np.where(off, 2.0, 1.0) * plain):
            fb.fail("the off-diagonal entries are doubled; the factor is sqrt(2)")
        elif _same(v, X[iu, ju] * np.where(iu == ju, 1.0, np.sqrt(2.0))):
            fb.fail(
                "the scaling is right but the order is row by row",
                "Clarabel reads the upper triangle column by column",
            )
        else:
            fb.fail(
                "the vector does not match",
                "column by column: X00, X01, X11, X02, X12, X22, ...; off-diagonal entries "
                "times sqrt(2)",
            )
        return fb.done()
    return fb.done("Correct: the upper triangle column by column, off-diagonals times sqrt(2).")
