"""Checkers of notebook 00: right answers pass, typical wrong ones fail with a useful message."""

from __future__ import annotations

import numpy as np
import pytest

from lexsdp_teach import Task
from lexsdp_teach.exercises import nb00_start_here as ex


def rail_jacobian(q, l1, l2):
    _, q1, q2 = q
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    return np.array([[1.0, -l1 * s1 - l2 * s12, -l2 * s12],
                     [0.0, l1 * c1 + l2 * c12, l2 * c12],
                     [0.0, 1.0, 1.0]])


def right_stack():
    J = rail_jacobian(ex.RAIL_Q, *ex.RAIL_LENGTHS)
    return [Task.equality("tip", J[:2], ex.RAIL_V_DES, priority=1),
            Task.equality("rail", [[1.0, 0.0, 0.0]], [ex.RAIL_SPEED], priority=2),
            Task.equality("elbow", [[0.0, 0.0, 1.0]], [0.0], priority=3)]


def test_rail_jacobian_right(capsys):
    assert ex.check_rail_arm_jacobian(rail_jacobian)
    assert "Correct" in capsys.readouterr().out


def test_rail_jacobian_matches_finite_differences():
    q, l1, l2 = np.array([0.2, 0.7, -1.1]), 0.5, 0.4
    h = 1e-6
    cols = [(ex.rail_arm_tip(q + h * e, l1, l2) - ex.rail_arm_tip(q - h * e, l1, l2)) / (2 * h)
            for e in np.eye(3)]
    assert np.allclose(np.column_stack(cols), rail_jacobian(q, l1, l2), atol=1e-8)


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda q, l1, l2: rail_jacobian(q, l1, l2).T, "transpose"),
        (lambda q, l1, l2: rail_jacobian(q, l1, l2)[:2], "rotation row"),
        (lambda q, l1, l2: rail_jacobian(q, l1, l2) + np.outer([0, 0, 1], [1, 0, 0]),
         "does not turn"),
        (lambda q, l1, l2: rail_jacobian(q, l1, l2) - np.outer([1, 0, 0], [1, 0, 0]), "rail"),
        (lambda q, l1, l2: None, "None"),
        (lambda q, l1, l2: 1 / 0, "ZeroDivisionError"),
        ("not a function", "not a function"),
    ],
)
def test_rail_jacobian_wrong(answer, expected, capsys):
    assert not ex.check_rail_arm_jacobian(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_free_dof(capsys):
    assert ex.check_free_dof([1, 0, 0])
    capsys.readouterr()
    assert not ex.check_free_dof([1, 0, -1])
    assert "negative" in capsys.readouterr().out
    assert not ex.check_free_dof([2, 1, 0])
    assert "after level 1" in capsys.readouterr().out
    assert not ex.check_free_dof([1, 0])
    assert "expected 3" in capsys.readouterr().out
    assert not ex.check_free_dof(None)
    assert "no answer" in capsys.readouterr().out


def test_stack_right(capsys):
    assert ex.check_stack(right_stack())
    assert "Correct" in capsys.readouterr().out


def test_stack_right_with_scaled_rows_and_other_priority_numbers(capsys):
    tip, rail, elbow = right_stack()
    tasks = [tip.with_priority(2),
             Task.equality("rail", [[2.0, 0.0, 0.0]], [2 * ex.RAIL_SPEED], priority=5),
             Task.equality("elbow", [[0.0, 0.0, -1.0]], [0.0], priority=9)]
    assert ex.check_stack(tasks)


def test_stack_swapped(capsys):
    tip, rail, elbow = right_stack()
    assert not ex.check_stack([tip, rail.with_priority(3), elbow.with_priority(2)])
    assert "swapped" in capsys.readouterr().out


def test_stack_one_level(capsys):
    assert not ex.check_stack([t.with_priority(1) for t in right_stack()])
    assert "share a priority" in capsys.readouterr().out


def test_stack_tip_below(capsys):
    tip, rail, elbow = right_stack()
    assert not ex.check_stack([tip.with_priority(3), rail.with_priority(1),
                               elbow.with_priority(2)])
    assert "not on top" in capsys.readouterr().out


def test_stack_wrong_rhs_and_kind(capsys):
    tip, rail, elbow = right_stack()
    assert not ex.check_stack([tip, Task.equality("rail", [[1.0, 0, 0]], [0.0], priority=2),
                               elbow])
    assert "rail task asks" in capsys.readouterr().out
    assert not ex.check_stack([tip, rail, Task.inequality("elbow", [[0, 0, 1.0]], [0.0],
                                                          priority=3)])
    assert "inequality" in capsys.readouterr().out
    transposed = Task.equality("tip", rail_jacobian(ex.RAIL_Q, *ex.RAIL_LENGTHS)[:2, ::-1],
                               ex.RAIL_V_DES, priority=1)
    assert not ex.check_stack([transposed, rail, elbow])
    assert "column order" in capsys.readouterr().out
    assert not ex.check_stack(None)
    assert "no answer" in capsys.readouterr().out
