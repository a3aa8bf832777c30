"""Tests of the notebook 08 checkers: right answers pass, typical mistakes get feedback."""

import numpy as np

from lexsdp_teach.exercises import nb08_planar_4link as ex


def test_reach(capsys):
    distance = float(np.hypot(1.2, 0.58))
    assert ex.check_reach((distance, 1.283))
    assert "out of reach" in capsys.readouterr().out
    assert not ex.check_reach((1.283, distance))
    assert "swapped" in capsys.readouterr().out
    assert not ex.check_reach((float(np.hypot(1.2, 0.8)), 1.283))
    assert "tip" in capsys.readouterr().out
    assert not ex.check_reach((distance, 1.503))
    assert "link 4" in capsys.readouterr().out


def test_priority_table(capsys):
    assert ex.check_priority_table({"obstacle": 1, "joint_limits": 1, "position": 3,
                                    "orientation": 2})
    assert "Simulation 2" in capsys.readouterr().out
    assert not ex.check_priority_table({"obstacle": 1, "joint_limits": 1, "position": 2,
                                        "orientation": 3})
    assert "Simulation 1" in capsys.readouterr().out
    assert not ex.check_priority_table({"obstacle": 2, "joint_limits": 2, "position": 3,
                                        "orientation": 1})
    assert "safety" in capsys.readouterr().out
    assert not ex.check_priority_table({"obstacle": 1, "position": 3, "orientation": 2})
    assert "missing" in capsys.readouterr().out


def test_cos_jacobian_dot(capsys):
    def right(q, qd):
        return (-np.cos(q.sum()) * qd.sum() * np.ones(4))[None, :]

    assert ex.check_cos_jacobian_dot(right)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: -right(q, qd))
    assert "sign" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: (-np.cos(q.sum()) * np.ones(4))[None, :])
    assert "phi_dot" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: 1 / 0)
    assert "raised" in capsys.readouterr().out
