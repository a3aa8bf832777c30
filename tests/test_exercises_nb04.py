"""The checkers of notebook 04 accept right answers and explain typical wrong ones."""

import numpy as np
import pytest

from lexsdp_teach.exercises import nb04_slack_example as ex

X_REF = 28 / 9
W_REF = [5 - 28 / 9, 28 / 9 - 1]

H_REF = np.diag([0.5, 2.0, 2.0])
F_REF = np.array([-2.0, 0.0, 0.0])
A_REF = np.array([[1.0, 0.0, 0.0], [-1.0, -1.0, 0.0], [1.0, 0.0, -1.0]])
B_REF = np.array([3.0, -5.0, 0.0])


def test_modified_example_accepts_the_optimum(capsys):
    assert ex.check_modified_example([X_REF, *W_REF])
    assert "Correct" in capsys.readouterr().out


def test_modified_example_accepts_small_round_off(capsys):
    assert ex.check_modified_example([X_REF + 1e-6, W_REF[0] - 1e-6, W_REF[1] + 1e-6])


def test_modified_example_rejects_half_slack_weight(capsys):
    assert not ex.check_modified_example([3.2, 1.8, 2.2])
    out = capsys.readouterr().out
    assert "Not yet" in out and "1/2" in out


def test_modified_example_rejects_forgetting_the_slacks(capsys):
    assert not ex.check_modified_example([4.0, 0.0, 0.0])
    out = capsys.readouterr().out
    assert "equality task alone" in out


def test_modified_example_rejects_negative_slack(capsys):
    assert not ex.check_modified_example([X_REF, -W_REF[0], W_REF[1]])
    assert "negative" in capsys.readouterr().out


def test_modified_example_rejects_inconsistent_slacks(capsys):
    assert not ex.check_modified_example([X_REF, 1.0, 1.0])
    assert "do not match your x" in capsys.readouterr().out


def test_modified_example_rejects_violating_the_hard_row(capsys):
    assert not ex.check_modified_example([4.5, 0.5, 3.5])
    assert "hard constraint" in capsys.readouterr().out


def test_modified_example_rejects_wrong_shape(capsys):
    assert not ex.check_modified_example([X_REF])
    assert "shape" in capsys.readouterr().out


def test_qp_matrices_accepts_the_corrected_data(capsys):
    assert ex.check_qp_matrices(H_REF, F_REF, A_REF, B_REF)
    assert "Correct" in capsys.readouterr().out


def test_qp_matrices_accepts_reordered_and_scaled_rows(capsys):
    order = [2, 0, 1]
    assert ex.check_qp_matrices(H_REF, F_REF, 3 * A_REF[order], 3 * B_REF[order])


def test_qp_matrices_rejects_the_printed_signs(capsys):
    assert not ex.check_qp_matrices(H_REF, -F_REF, A_REF, -B_REF)
    out = capsys.readouterr().out
    assert "f has the wrong sign" in out and "b has the wrong sign" in out


def test_qp_matrices_rejects_the_thesis_slack_weight(capsys):
    assert not ex.check_qp_matrices(np.diag([0.5, 1.0, 1.0]), F_REF, A_REF, B_REF)
    assert "weights the slacks by 1/2" in capsys.readouterr().out


def test_qp_matrices_rejects_missing_factor_two(capsys):
    assert not ex.check_qp_matrices(H_REF / 2, F_REF, A_REF, B_REF)
    assert "half" in capsys.readouterr().out


def test_qp_matrices_rejects_slack_sign(capsys):
    assert not ex.check_qp_matrices(H_REF, F_REF, A_REF * [1.0, -1.0, -1.0], B_REF)
    assert "slack columns" in capsys.readouterr().out


def test_qp_matrices_rejects_slack_on_the_hard_row(capsys):
    A = A_REF.copy()
    A[0, 1] = -1.0
    assert not ex.check_qp_matrices(H_REF, F_REF, A, B_REF)
    assert "hard constraint" in capsys.readouterr().out


@pytest.mark.parametrize("rho", [0.25, 0.25 + 5e-5])
def test_rho_threshold_accepts(rho, capsys):
    assert ex.check_rho_threshold(rho)
    assert "Correct" in capsys.readouterr().out


def test_rho_threshold_rejects_too_large(capsys):
    assert not ex.check_rho_threshold(0.5)
    assert "smaller" in capsys.readouterr().out


def test_rho_threshold_rejects_too_small(capsys):
    assert not ex.check_rho_threshold(0.1)
    assert "larger" in capsys.readouterr().out


def test_rho_threshold_rejects_non_positive(capsys):
    assert not ex.check_rho_threshold(-1.0)
    assert "positive" in capsys.readouterr().out


def test_variant2_tasks_reproduce_the_thesis():
    from lexsdp_teach import solve

    sol = solve(ex.variant2_tasks(), method="lexqp", slack_weight=0.5)
    assert np.allclose(sol.x, [2.8], atol=1e-8)


def test_unanswered_exercises_say_so(capsys):
    assert not ex.check_modified_example(None)
    assert not ex.check_qp_matrices(None, None, None, None)
    assert not ex.check_rho_threshold(None)
    assert capsys.readouterr().out.count("no answer yet") == 3
