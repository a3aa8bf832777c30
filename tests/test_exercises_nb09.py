import numpy as np

from lexsdp_teach.exercises import nb09_uam_tasks as ex
from lexsdp_teach.rotations import rpy, so3_log


def _right_rhs(s, sd, jq, l1, l2):
    return -jq - (l1 + l2) * sd - l1 * l2 * s


def test_obstacle_rhs_accepts_right_answer(capsys):
    assert ex.check_obstacle_rhs(_right_rhs)
    assert "Correct" in capsys.readouterr().out


def test_obstacle_rhs_rejects_printed_sign(capsys):
    assert not ex.check_obstacle_rhs(lambda s, sd, jq, l1, l2: -jq - (l1 + l2) * sd + l1 * l2 * s)
    assert "as printed in (89)" in capsys.readouterr().out


def test_obstacle_rhs_rejects_missing_drift(capsys):
    assert not ex.check_obstacle_rhs(lambda s, sd, jq, l1, l2: -(l1 + l2) * sd - l1 * l2 * s)
    assert "J_dot q_dot is missing" in capsys.readouterr().out


def test_obstacle_rhs_rejects_none_and_errors(capsys):
    assert not ex.check_obstacle_rhs(lambda *a: None)
    assert "returned None" in capsys.readouterr().out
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
    assert ex.check_so3_error(lambda R, R_d: so3_log(R_d @ R.T))
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_so3_error(lambda R, R_d: so3_log(R @ R_d.T))
    assert "wrong way" in capsys.readouterr().out
    assert not ex.check_so3_error(lambda R, R_d: so3_log(R.T @ R_d))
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
