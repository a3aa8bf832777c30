"""The checkers of notebook 06 accept right answers and explain typical wrong ones."""

import numpy as np

from lexsdp_teach.exercises import nb06_lexicographic_sdp as ex

G_REF = np.array([[-1.0, 0.0, 0.0, 0.0, 0.0], [1.0, -1.0, 0.0, 0.0, 0.0]])
H_REF = np.array([0.0, 0.0])


def test_locked_rows_accepts(capsys):
    assert ex.check_locked_rows([1, 0])
    assert "Correct" in capsys.readouterr().out


def test_locked_rows_rejects_kept_rows(capsys):
    assert not ex.check_locked_rows([2, 3])
    assert "kept, not the ones that are locked" in capsys.readouterr().out


def test_locked_rows_rejects_strict_inequality_reading(capsys):
    assert not ex.check_locked_rows([0, 1, 3])
    assert "hold with equality" in capsys.readouterr().out


def test_locked_rows_rejects_missing_row(capsys):
    assert not ex.check_locked_rows([0])
    assert "violated too" in capsys.readouterr().out


def test_locked_rows_rejects_bad_index(capsys):
    assert not ex.check_locked_rows([7])
    assert "from 0 to 3" in capsys.readouterr().out


def test_dof_accepts(capsys):
    assert ex.check_dof([2, 1, 0])
    assert "Correct" in capsys.readouterr().out


def test_dof_rejects_inequalities_never_lock(capsys):
    assert not ex.check_dof([2, 2, 1])
    assert "unchanged" in capsys.readouterr().out


def test_dof_rejects_rank_blind_count(capsys):
    assert not ex.check_dof([2, 0, -1])
    out = capsys.readouterr().out
    assert "negative" in out and "independent" in out


def test_hard_rows_accepts_any_order(capsys):
    assert ex.check_hard_rows(G_REF[::-1], H_REF[::-1])
    assert "Correct" in capsys.readouterr().out


def test_hard_rows_rejects_missing_padding(capsys):
    assert not ex.check_hard_rows(G_REF[:, :3], H_REF)
    assert "pads with zeros" in capsys.readouterr().out


def test_hard_rows_rejects_locked_rows(capsys):
    G = np.vstack([G_REF, [[1.0, 0.0, 0.0, 0.0, 0.0]]])
    assert not ex.check_hard_rows(G, [0.0, 0.0, 0.5])
    assert "violated at level 2" in capsys.readouterr().out


def test_hard_rows_rejects_slack_in_hard_rows(capsys):
    G = G_REF.copy()
    G[:, 3] = -1.0
    assert not ex.check_hard_rows(G, H_REF)
    assert "carry no slack" in capsys.readouterr().out


def test_hard_rows_rejects_missing_row(capsys):
    assert not ex.check_hard_rows(G_REF[:1], H_REF[:1])
    assert "missing" in capsys.readouterr().out


def test_unanswered_exercises_say_so(capsys):
    assert not ex.check_locked_rows(None)
    assert not ex.check_dof(None)
    assert not ex.check_hard_rows(None, None)
    assert capsys.readouterr().out.count("no answer yet") == 3
