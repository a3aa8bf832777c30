import numpy as np

from lexsdp_teach import Task
from lexsdp_teach.datafiles import data_path
from lexsdp_teach.exercises import nb10_uam_mission as ex
from lexsdp_teach.exercises.nb10_uam_mission import _reference_dof
from lexsdp_teach.priorities import load_priority_table

TABLE = load_priority_table(data_path("table2_priorities.csv"))


def test_manipulation_table(capsys):
    assert ex.check_manipulation_table(dict(TABLE["manipulation"]))
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_manipulation_table(dict(TABLE["navigation"]))
    assert "navigation row" in capsys.readouterr().out
    wrong = dict(TABLE["manipulation"], arm_cog=5, platform_pose=6)
    assert not ex.check_manipulation_table(wrong)
    assert "arm_cog is not the lowest" in capsys.readouterr().out
    assert not ex.check_manipulation_table({"obstacle": 1})
    assert "missing tasks" in capsys.readouterr().out


def _sigma(robot, q, target):
    T = robot.pose(q)
    return (T[:3, :3].T @ (target - T[:3, 3]))[:2]


def _make_camera(sign=1.0, kp_sign=-1.0, drift=True):
    from lexsdp_teach.rotations import skew

    def jac(robot, q, target):
        T = robot.pose(q)
        J = robot.jacobian(q)
        v = target - T[:3, 3]
        return (T[:3, :3].T @ (skew(v) @ J[3:] - J[:3]))[:2]

    def builder(robot, q, qd, target, poles):
        l1, l2 = poles
        J = jac(robot, q, target)
        h = 1e-6
        jdot_qd = (jac(robot, q + h * qd, target) - jac(robot, q - h * qd, target)) / (2 * h) @ qd
        rhs = -(l1 + l2) * J @ qd + kp_sign * l1 * l2 * _sigma(robot, q, target)
        if drift:
            rhs = rhs - jdot_qd
        return Task.equality("camera", sign * J, rhs)

    return builder


def test_camera_accepts_right_answer(capsys):
    assert ex.check_camera_task(_make_camera())
    assert "Correct" in capsys.readouterr().out


def test_camera_rejects_wrong_answers(capsys):
    assert not ex.check_camera_task(_make_camera(sign=-1.0))
    assert "wrong sign" in capsys.readouterr().out
    assert not ex.check_camera_task(_make_camera(kp_sign=1.0))
    assert "K_P term" in capsys.readouterr().out
    assert not ex.check_camera_task(_make_camera(drift=False))
    assert "drift term" in capsys.readouterr().out
    assert not ex.check_camera_task(lambda *a: None)
    assert "returned None" in capsys.readouterr().out


def test_camera_rejects_world_frame(capsys):
    def world(robot, q, qd, target, poles):
        J = -robot.jacobian(q)[:2]
        return Task.equality("camera", J, np.zeros(2))

    assert not ex.check_camera_task(world)
    assert "ignores the camera's rotation" in capsys.readouterr().out


def test_dof_after_ee(capsys):
    ref = _reference_dof()
    assert ex.check_dof_after_ee(ref)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_dof_after_ee(ref + 3)
    assert "not what the solver reports" in capsys.readouterr().out
    assert not ex.check_dof_after_ee("four")
    assert "whole number" in capsys.readouterr().out
