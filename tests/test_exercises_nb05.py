"""The checkers of notebook 05 accept right answers and explain typical wrong ones."""

import numpy as np

from lexsdp_teach.exercises import nb05_qp_to_sdp as ex

F0 = np.array([[0.0, 1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 0.0, -0.25]])
F1 = np.array([[0.0, -2.0, 0.0], [-2.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
F2 = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])


def test_F_matrices_accepts_the_right_answer(capsys):
    assert ex.check_F_matrices([F0, F1, F2])
    assert "Correct" in capsys.readouterr().out


def test_F_matrices_accepts_the_congruent_sign_of_r(capsys):
    T = np.diag([1.0, -1.0, 1.0])
    assert ex.check_F_matrices([T @ F @ T for F in (F0, F1, F2)])
    assert "1 - 2x" in capsys.readouterr().out


def test_F_matrices_rejects_plus_M(capsys):
    S = np.diag([-1.0, -1.0, 1.0])
    assert not ex.check_F_matrices([S @ F for F in (F0, F1, F2)])
    assert "+M" in capsys.readouterr().out


def test_F_matrices_rejects_dropped_constant(capsys):
    G0 = np.diag([0.0, -1.0, -0.25])
    G1 = np.array([[-4.0, -2.0, 0.0], [-2.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert not ex.check_F_matrices([G0, G1, F2])
    assert "drops the constant" in capsys.readouterr().out


def test_F_matrices_rejects_inequality_sign(capsys):
    flip = np.ones((3, 3))
    flip[2, 2] = -1.0
    assert not ex.check_F_matrices([F * flip for F in (F0, F1, F2)])
    assert "inequality block has the wrong sign" in capsys.readouterr().out


def test_F_matrices_rejects_missing_identity(capsys):
    G0 = F0.copy()
    G0[1, 1] = 0.0
    assert not ex.check_F_matrices([G0, F1, F2])
    assert "F_0" in capsys.readouterr().out


def test_F_matrices_rejects_asymmetric(capsys):
    G1 = F1.copy()
    G1[1, 0] = 0.0
    assert not ex.check_F_matrices([F0, G1, F2])
    assert "not symmetric" in capsys.readouterr().out


def test_F_matrices_rejects_wrong_count(capsys):
    assert not ex.check_F_matrices([F0, F1])
    assert "expected 3" in capsys.readouterr().out


def _blocks():
    return ex.exercise_blocks()


def test_schur_accepts(capsys):
    A, B, C = _blocks()
    assert ex.check_schur_complement(C - B @ np.linalg.inv(A) @ B.T, True)
    assert "Correct" in capsys.readouterr().out


def test_schur_rejects_the_printed_formula(capsys):
    A, B, C = _blocks()
    assert not ex.check_schur_complement(C - B.T @ np.linalg.inv(A) @ B)
    assert "(117)" in capsys.readouterr().out


def test_schur_rejects_missing_inverse(capsys):
    A, B, C = _blocks()
    assert not ex.check_schur_complement(C - B @ A @ B.T)
    assert "instead of A^-1" in capsys.readouterr().out


def test_schur_rejects_the_complement_of_C(capsys):
    A, B, C = _blocks()
    assert not ex.check_schur_complement(A - B.T @ np.linalg.inv(C) @ B)
    assert "Schur complement of C" in capsys.readouterr().out


def test_schur_rejects_wrong_psd_verdict(capsys):
    A, B, C = _blocks()
    assert not ex.check_schur_complement(C - B @ np.linalg.inv(A) @ B.T, False)
    assert "singular, not indefinite" in capsys.readouterr().out


def test_svec_accepts(capsys):
    r = np.sqrt(2.0)
    assert ex.check_svec([4.0, r * 1.0, 5.0, r * 2.0, r * 3.0, 6.0])
    assert "Correct" in capsys.readouterr().out


def test_svec_rejects_missing_sqrt2(capsys):
    assert not ex.check_svec([4.0, 1.0, 5.0, 2.0, 3.0, 6.0])
    assert "sqrt(2)" in capsys.readouterr().out


def test_svec_rejects_factor_two(capsys):
    assert not ex.check_svec([4.0, 2.0, 5.0, 4.0, 6.0, 6.0])
    assert "not 2" in capsys.readouterr().out


def test_svec_rejects_row_order(capsys):
    r = np.sqrt(2.0)
    assert not ex.check_svec([4.0, r, 2 * r, 5.0, 3 * r, 6.0])
    assert "row by row" in capsys.readouterr().out


def test_svec_rejects_full_matrix(capsys):
    assert not ex.check_svec(ex.exercise_matrix())
    assert "all 9 entries" in capsys.readouterr().out


def test_unanswered_exercises_say_so(capsys):
    assert not ex.check_F_matrices(None)
    assert not ex.check_schur_complement(None)
    assert not ex.check_svec(None)
    assert capsys.readouterr().out.count("no answer yet") == 3
