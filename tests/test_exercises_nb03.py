"""Checkers of notebook 03: right answers pass, typical wrong ones fail with a useful message."""

from __future__ import annotations

import numpy as np
import pytest

from lexsdp_teach import Task
from lexsdp_teach.exercises import nb03_qp_approaches as ex


def test_normalisation_right(capsys):
    assert ex.check_normalisation(lambda J: np.linalg.norm(2 * J.T @ J, 2))
    assert "Correct" in capsys.readouterr().out
    assert ex.check_normalisation(lambda J: np.sqrt(np.linalg.eigvalsh((2 * J.T @ J) @
                                                                       (2 * J.T @ J)).max()))


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda J: np.linalg.norm(J.T @ J, 2), "factor 2"),
        (lambda J: np.linalg.norm(J, 2), "norm of the Jacobian"),
        (lambda J: np.linalg.norm(2 * J.T @ J), "Frobenius"),
        (lambda J: np.linalg.norm(2 * J.T @ J, 2) ** 2, "square root"),
        (lambda J: 2 * J.T @ J, "expected one"),
        (lambda J: None, "None"),
    ],
)
def test_normalisation_wrong(answer, expected, capsys):
    assert not ex.check_normalisation(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_geq_task(capsys):
    assert ex.check_geq_task(Task.inequality("g", [[-1.0, -2.0]], [-1.0]))
    assert ex.check_geq_task(Task.inequality("g", [[-3.0, -6.0]], [-3.0]))
    capsys.readouterr()
    assert not ex.check_geq_task(Task.inequality("g", [[1.0, 2.0]], [1.0]))
    assert "other half-plane" in capsys.readouterr().out
    assert not ex.check_geq_task(Task.inequality("g", [[-1.0, -2.0]], [1.0]))
    assert "right-hand side has the wrong sign" in capsys.readouterr().out
    assert not ex.check_geq_task(Task.equality("g", [[1.0, 2.0]], [1.0]))
    assert "equality" in capsys.readouterr().out
    assert not ex.check_geq_task(None)
    assert "no answer" in capsys.readouterr().out


def right_stack():
    return [Task.equality("line", [[1.0, 1.0]], [1.0], priority=1),
            Task.inequality("a", [[-1.0, 0.0]], [-2.0], priority=2),
            Task.inequality("b", [[0.0, -1.0]], [0.0], priority=2),
            Task.inequality("c", [[1.0, 0.0]], [3.0], priority=2)]


def test_stack_right(capsys):
    assert ex.check_stack(right_stack())
    assert "Correct" in capsys.readouterr().out
    one_task = [right_stack()[0],
                Task.inequality("all", [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0]], [-2.0, 0.0, 3.0],
                                priority=2)]
    assert ex.check_stack(one_task)


def test_stack_wrong(capsys):
    line, a, b, c = right_stack()
    assert not ex.check_stack([line.with_priority(3), a, b, c])
    assert "swapped" in capsys.readouterr().out
    assert not ex.check_stack([line.with_priority(2), a, b, c])
    assert "share a level" in capsys.readouterr().out
    assert not ex.check_stack([line, Task.inequality("a", [[1.0, 0.0]], [2.0], priority=2), b, c])
    assert "x1 >= 2 points the wrong way" in capsys.readouterr().out
    assert not ex.check_stack([line, a, b, c.with_priority(3)])
    assert "different levels" in capsys.readouterr().out
    assert not ex.check_stack([line, Task.equality("a", [[1.0, 0.0]], [2.0], priority=2), b, c])
    assert "equality rows" in capsys.readouterr().out
    assert not ex.check_stack(None)
    assert "no answer" in capsys.readouterr().out
