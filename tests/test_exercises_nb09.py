"""Tests of the notebook 09 checkers: right answers pass, typical mistakes get named, the
package's own functions and copied numbers are refused, and no expected value is printed."""

import numpy as np
import pytest
from stored_stubs import printed_none_of

from lexsdp_teach.exercises import nb09_uam_tasks as ex
from lexsdp_teach.robot_tasks import PointObstacleAvoidance
from lexsdp_teach.rotations import rpy, so3_log
from lexsdp_teach.state import State


@pytest.fixture
def draws(monkeypatch):
    """Make the checkers' draws reproducible, so that the test knows the expected values."""
    monkeypatch.setattr(ex, "_rng", lambda k: np.random.default_rng(300 + k))
    return lambda k: np.random.default_rng(300 + k)


def _own_log(R, R_d):
    M = R_d @ R.T
    angle = np.arccos(np.clip((np.trace(M) - 1) / 2, -1, 1))
    vee = 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    return vee if angle < 1e-12 else angle / np.sin(angle) * vee


def _right_rhs(s, sd, jq, l1, l2):
    return -jq - (l1 + l2) * sd - l1 * l2 * s


def test_obstacle_rhs_accepts_right_answer(capsys):
    assert ex.check_obstacle_rhs(_right_rhs)
    assert "Correct" in capsys.readouterr().out


def test_obstacle_rhs_rejects_printed_sign(capsys, draws):
    assert not ex.check_obstacle_rhs(lambda s, sd, jq, l1, l2: -jq - (l1 + l2) * sd + l1 * l2 * s)
    out = capsys.readouterr().out
    assert "as printed in (89)" in out
    printed_none_of(out, [_right_rhs(*case) for case in ex._obstacle_cases(draws(1))])


def test_obstacle_rhs_rejects_copied_number_and_package(capsys, draws):
    first = ex._obstacle_cases(draws(1))[0]
    assert not ex.check_obstacle_rhs(lambda *a: _right_rhs(*first))  # one case's answer, copied
    out = capsys.readouterr().out
    assert "your rhs is" in out
    printed_none_of(out, [_right_rhs(*case) for case in ex._obstacle_cases(draws(1))[1:]])

    def package(s, sd, jq, l1, l2):
        task = PointObstacleAvoidance([1.0, 0.0], 0.5, poles=(l1, l2), frame="platform")
        from lexsdp_teach.robots.kinton import Kinton

        robot = Kinton.from_data()
        task.build(State(robot, np.r_[0, 0, 1.0, np.zeros(7)], np.zeros(10)))
        return _right_rhs(s, sd, jq, l1, l2)

    assert not ex.check_obstacle_rhs(package)
    assert "package's" in capsys.readouterr().out


def test_obstacle_rhs_rejects_missing_drift(capsys):
    assert not ex.check_obstacle_rhs(lambda s, sd, jq, l1, l2: -(l1 + l2) * sd - l1 * l2 * s)
    assert "J_dot q_dot is missing" in capsys.readouterr().out


def test_obstacle_rhs_rejects_none_and_errors(capsys):
    assert not ex.check_obstacle_rhs(lambda *a: None)
    assert "no answer yet" in capsys.readouterr().out
    assert not ex.check_obstacle_rhs(lambda *a: 1 / 0)
    assert "ZeroDivisionError" in capsys.readouterr().out


def test_floor_jacobian(capsys):
    assert ex.check_floor_jacobian(lambda robot, q: -robot.jacobian(q)[2:3])
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_floor_jacobian(lambda robot, q: robot.jacobian(q)[2:3])
    assert "wrong sign" in capsys.readouterr().out
    assert not ex.check_floor_jacobian(lambda robot, q: -robot.jacobian(q, "platform")[2:3])
    assert "platform's height" in capsys.readouterr().out
    assert not ex.check_floor_jacobian(lambda robot, q: -robot.jacobian(q)[:3])
    assert "shape" in capsys.readouterr().out


def test_so3_error(capsys):
    assert ex.check_so3_error(_own_log)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_so3_error(lambda R, R_d: so3_log(R_d @ R.T))
    assert "package's so3_log" in capsys.readouterr().out
    assert not ex.check_so3_error(lambda R, R_d: _own_log(R_d, R))
    assert "wrong way" in capsys.readouterr().out
    assert not ex.check_so3_error(lambda R, R_d: _own_log(np.eye(3), R.T @ R_d))
    assert "own frame" in capsys.readouterr().out
    assert not ex.check_so3_error(lambda R, R_d: rpy(R_d) - rpy(R))
    out = capsys.readouterr().out
    assert "RPY" in out or "not the rotation vector" in out


def test_so3_error_rejects_small_angle_vee(capsys):
    def vee(R, R_d):
        M = R_d @ R.T
        return 0.5 * np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])

    assert not ex.check_so3_error(vee)
    assert "small angles" in capsys.readouterr().out


def test_so3_error_prints_no_expected_value(capsys, draws):
    assert not ex.check_so3_error(lambda R, R_d: np.zeros(3))  # a copied zero vector
    out = capsys.readouterr().out
    assert "not the rotation vector" in out
    assert "[" not in out.split("]", 1)[1], "the feedback prints no vector"


def test_stubs_say_only_no_answer_yet(capsys):
    for check, stub in (
        (ex.check_obstacle_rhs, lambda *a: None),
        (ex.check_floor_jacobian, lambda robot, q: None),
        (ex.check_so3_error, lambda R, R_d: None),
        (ex.check_so3_error, None),
    ):
        assert not check(stub)
        out = capsys.readouterr().out
        assert "no answer yet" in out and "Correct" not in out
