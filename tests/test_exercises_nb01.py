"""Checkers of notebook 01: right answers pass, typical wrong ones fail with a useful message."""

from __future__ import annotations

import numpy as np
import pytest

from lexsdp_teach.exercises import nb01_task_jacobian as ex


def jacobian3(q, lengths):
    """The 3-link planar Jacobian written out, independent of the package's robot model."""
    q = np.asarray(q, dtype=float)
    angles = np.cumsum(q)
    J = np.zeros((3, 3))
    for k in range(3):
        J[0, k] = -sum(lengths[i] * np.sin(angles[i]) for i in range(k, 3))
        J[1, k] = sum(lengths[i] * np.cos(angles[i]) for i in range(k, 3))
        J[2, k] = 1.0
    return J


def test_dimensions(capsys):
    assert ex.check_dimensions((6, 7, 3))
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_dimensions((3, 7, 3))
    assert "planar case" in capsys.readouterr().out
    assert not ex.check_dimensions((6, 7, 6))
    assert "orientation" in capsys.readouterr().out
    assert not ex.check_dimensions((6, 6, 3))
    assert "number of joints" in capsys.readouterr().out
    assert not ex.check_dimensions(None)
    assert "no answer" in capsys.readouterr().out


def test_jacobian3_right(capsys):
    assert ex.check_jacobian3(jacobian3)
    assert "Correct" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda q, lengths: jacobian3(q, lengths).T, "transpose"),
        (lambda q, lengths: jacobian3(q, lengths)[:2], "rotation row"),
        (lambda q, lengths: -jacobian3(q, lengths) + np.outer([0, 0, 2], [1, 1, 1]), "wrong sign"),
        (lambda q, lengths: jacobian3(q, lengths) - np.outer([0, 0, 1], [0, 0, 1]), "[1, 1, 1]"),
        (lambda q, lengths: jacobian3(q, lengths)[:, [0, 1, 1]], "joint(s) 3"),
        (lambda q, lengths: np.zeros((2, 2)), "expected (3, 3)"),
        (lambda q, lengths: None, "None"),
    ],
)
def test_jacobian3_wrong(answer, expected, capsys):
    assert not ex.check_jacobian3(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_manipulability(capsys):
    def right(q, lengths):
        Jv = jacobian3(q, lengths)[:2]
        return np.sqrt(np.linalg.det(Jv @ Jv.T))

    assert ex.check_manipulability(right)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: right(q, lengths) ** 2)
    assert "without the square root" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: abs(np.linalg.det(jacobian3(q, lengths))))
    assert "full 3 x 3 Jacobian" in capsys.readouterr().out

    def wrong_product(q, lengths):
        Jv = jacobian3(q, lengths)[:2]
        return np.sqrt(abs(np.linalg.det(Jv.T @ Jv)))

    assert not ex.check_manipulability(wrong_product)
    assert "J_v J_v^T (2 x 2)" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: [1.0, 2.0])
    assert "one scalar" in capsys.readouterr().out


def test_singular_configs(capsys):
    right = [bool(np.linalg.svd(jacobian3(q, ex.SINGULAR_LENGTHS)[:2], compute_uv=False)[-1]
                  < 1e-9) for q in ex.SINGULAR_CANDIDATES]
    assert right == [True, True, False, False, True, False]
    assert ex.check_singular_configs(right)
    assert "Correct" in capsys.readouterr().out
    two_aligned = list(right)
    two_aligned[3] = True                      # "links 1 and 2 aligned" is not enough
    assert not ex.check_singular_configs(two_aligned)
    out = capsys.readouterr().out
    assert "candidate 3" in out and "is regular" in out
    assert not ex.check_singular_configs([True] * 3)
    assert "expected 6" in capsys.readouterr().out
    assert not ex.check_singular_configs(None)
    assert "no answer" in capsys.readouterr().out
