"""The checkers of notebook 05 call the student's function on data they draw, accept right
answers, name typical mistakes, refuse the package's own implementation and never print the
expected value."""

import re

import numpy as np
from stored_stubs import assert_stubs_say_only_no_answer_yet

from lexsdp_teach import QPData, qp_to_sdp
from lexsdp_teach.exercises import nb05_qp_to_sdp as ex
from lexsdp_teach.lmi import svec


def epigraph_F(L, m, C, d, sign=1.0, corner=1.0, ineq=1.0):
    p, n = L.shape
    s = C.shape[0]
    size = 1 + p + s
    Fs = []
    for i in range(n + 2):  # constant, x_1..x_n, gamma
        M = np.zeros((1 + p, 1 + p))
        D = np.zeros(s)
        if i == 0:
            M[1:, 1:] = np.eye(p)
            M[0, 1:] = M[1:, 0] = -m
            D = -d
        elif i <= n:
            M[0, 1:] = M[1:, 0] = L[:, i - 1]
            D = C[:, i - 1]
        else:
            M[0, 0] = corner
        F = np.zeros((size, size))
        F[: 1 + p, : 1 + p] = -sign * M
        F[1 + p :, 1 + p :] = ineq * np.diag(D)
        Fs.append(F)
    return Fs


def schur(A, B, C):
    S = C - B @ np.linalg.solve(A, B.T)
    scale = max(np.linalg.norm(C, 2), np.linalg.norm(B, 2) ** 2 / np.linalg.eigvalsh(A)[0])
    return S, bool(np.linalg.eigvalsh(S).min() >= -1e-9 * scale)


def my_svec(X):
    k = X.shape[0]
    return np.array(
        [X[i, j] * (1.0 if i == j else np.sqrt(2.0)) for j in range(k) for i in range(j + 1)]
    )


def _out(capsys):
    return capsys.readouterr().out


def test_right_answers_accepted(capsys):
    assert ex.check_epigraph_F(epigraph_F)
    assert ex.check_epigraph_F(lambda L, m, C, d: epigraph_F(-L, -m, C, d))  # r -> -r
    assert ex.check_schur_complement(schur)
    assert ex.check_svec(my_svec)
    assert _out(capsys).count("Correct") == 4


def test_stubs_say_no_answer_yet(capsys):
    for check in (ex.check_epigraph_F, ex.check_schur_complement, ex.check_svec):
        assert not check(lambda *args: None)
        assert not check(None)
    out = _out(capsys)
    assert out.count("no answer yet") == 6


def test_epigraph_mistakes(capsys):
    assert not ex.check_epigraph_F(lambda L, m, C, d: epigraph_F(L, m, C, d, sign=-1.0))
    assert "+M" in _out(capsys)
    assert not ex.check_epigraph_F(lambda L, m, C, d: epigraph_F(L, m, C, d, ineq=-1.0))
    assert "inequality block has the wrong sign" in _out(capsys)
    assert not ex.check_epigraph_F(lambda L, m, C, d: epigraph_F(L, 0 * m, C, d))
    assert "border" in _out(capsys)
    assert not ex.check_epigraph_F(lambda L, m, C, d: epigraph_F(L, m, C, d, corner=-1.0))
    assert "corner" in _out(capsys)


def test_epigraph_thesis_layouts_named(capsys):
    def form_69(L, m, C, d):
        # (69): the constant dropped, -l^T x = 2 m^T L x in the corner of M
        Fs = epigraph_F(L, m, C, d)
        p = L.shape[0]
        Fs[0][0, 1 : 1 + p] = Fs[0][1 : 1 + p, 0] = 0.0
        for i in range(L.shape[1]):
            Fs[1 + i][0, 0] = -2.0 * L[:, i] @ m
        return Fs

    def layout_119(L, m, C, d):
        p, s = L.shape[0], C.shape[0]
        order = [*range(1, 1 + p), 0, *range(1 + p, 1 + p + s)]
        return [F[np.ix_(order, order)] for F in epigraph_F(L, m, C, d)]

    def gamma_first(L, m, C, d):
        Fs = epigraph_F(L, m, C, d)
        return [Fs[0], Fs[-1], *Fs[1:-1]]

    for answer, message in [
        (form_69, "this is (69)"),
        (layout_119, "ordered as in (119)"),
        (gamma_first, "F_gamma is not last"),
    ]:
        assert not ex.check_epigraph_F(answer)
        assert message in _out(capsys)


def test_schur_mistakes(capsys):
    def printed(A, B, C):
        return C - B.T @ np.linalg.solve(A, B), True

    def times_a(A, B, C):
        return C - B @ A @ B.T, True

    def exact_zero(A, B, C):
        S = C - B @ np.linalg.inv(A) @ B.T
        return S, bool(np.linalg.eigvalsh(S).min() >= 0)

    assert not ex.check_schur_complement(printed)
    assert "printed in (117)" in _out(capsys)
    assert not ex.check_schur_complement(times_a)
    assert "instead of A^-1" in _out(capsys)
    assert not ex.check_schur_complement(exact_zero)
    assert "tolerance relative" in _out(capsys)
    assert not ex.check_schur_complement(lambda A, B, C: (schur(A, B, C)[0], True))
    assert "called PSD" in _out(capsys)


def test_schur_exact_zero_rejected_whatever_the_formula(capsys):
    # the singular cases are chosen so that a comparison with an exact 0 fails for each of the
    # usual ways of computing S (or of testing X itself), with eigvalsh or eigvals
    ways = [
        lambda A, B, C: C - B @ np.linalg.inv(A) @ B.T,
        lambda A, B, C: C - B @ np.linalg.solve(A, B.T),
        lambda A, B, C: C - B @ np.linalg.pinv(A) @ B.T,
        lambda A, B, C: C - np.linalg.solve(A, B.T).T @ B.T,
    ]
    for way in ways:

        def by_eigvalsh(A, B, C, way=way):
            return way(A, B, C), bool(np.linalg.eigvalsh(way(A, B, C)).min() >= 0)

        def by_eigvals(A, B, C, way=way):
            return way(A, B, C), bool(np.all(np.linalg.eigvals(way(A, B, C)).real >= 0))

        def by_x(A, B, C, way=way):
            X = np.block([[A, B.T], [B, C]])
            return way(A, B, C), bool(np.linalg.eigvalsh(X).min() >= 0)

        def with_tolerance(A, B, C, way=way):
            return way(A, B, C), bool(np.linalg.eigvalsh(way(A, B, C)).min() >= -1e-9)

        for wrong in (by_eigvalsh, by_eigvals, by_x):
            assert not ex.check_schur_complement(wrong)
            assert "tolerance relative" in _out(capsys)
        assert ex.check_schur_complement(with_tolerance)
        assert "Correct" in _out(capsys)


def test_svec_mistakes(capsys):
    def unscaled(X):
        return np.array([X[i, j] for j in range(len(X)) for i in range(j + 1)])

    def row_order(X):
        iu, ju = np.triu_indices(len(X))
        return X[iu, ju] * np.where(iu == ju, 1.0, np.sqrt(2.0))

    assert not ex.check_svec(unscaled)
    assert "not scaled" in _out(capsys)
    assert not ex.check_svec(row_order)
    assert "row by row" in _out(capsys)
    assert not ex.check_svec(lambda X: X.ravel())
    assert "all k^2 entries" in _out(capsys)


def test_copied_numbers_rejected(capsys):
    # the notebook's 3x3 example matrix, vectorised right, is not the answer for other matrices
    fixed = my_svec(np.array([[4.0, 1.0, 2.0], [1.0, 5.0, 3.0], [2.0, 3.0, 6.0]]))
    assert not ex.check_svec(lambda X: fixed)
    assert "Not yet" in _out(capsys)


def test_package_calls_rejected(capsys):
    def via_package(L, m, C, d):
        n = L.shape[1]
        return qp_to_sdp(
            QPData(L=L, m=m, C=C, d=d, E=np.zeros((0, n)), g=np.zeros(0), n_x=n)
        ).F_matrices()

    assert not ex.check_epigraph_F(via_package)
    assert not ex.check_svec(svec)
    assert _out(capsys).count("the exercise asks for your own") == 2


def test_feedback_never_prints_the_expected_value(capsys):
    ex.check_epigraph_F(lambda L, m, C, d: [2 * F for F in epigraph_F(L, m, C, d)])
    ex.check_schur_complement(lambda A, B, C: (schur(A, B, C)[0] + 0.1, True))
    ex.check_svec(lambda X: my_svec(X) + 0.1)
    assert not re.search(r"\d\.\d", _out(capsys))


def test_stored_stubs_say_only_no_answer_yet(capsys):
    checks = [ex.check_epigraph_F, ex.check_schur_complement, ex.check_svec]
    assert_stubs_say_only_no_answer_yet("05_qp_to_sdp.ipynb", checks, capsys)
