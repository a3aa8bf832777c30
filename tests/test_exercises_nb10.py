"""Notebook 10's checkers: right answers pass, each typical mistake is named, copied numbers and
the package's own solver are refused, and no expected value is ever printed."""

import re

import numpy as np
import pytest

from lexsdp_teach import Task, solve
from lexsdp_teach.exercises import nb10_uam_mission as ex
from lexsdp_teach.rotations import skew, so3_exp


# ---------------------------------------------------------------- exercise 1: tilt shift
def _shift(lever, accel, g, *, sign=1.0, vertical=True, degrees=False, linear=False, rotated=False):
    horizontal = np.array([accel[0], accel[1], 0.0])
    size = np.linalg.norm(horizontal)
    if size == 0.0:
        return np.zeros(3) if not rotated else lever
    angle = np.arctan2(size, g + (accel[2] if vertical else 0.0))
    angle = np.degrees(angle) if degrees else angle
    axis = np.cross([0, 0, 1.0], horizontal / size)
    if linear:
        return np.cross(sign * angle * axis, lever)
    R = so3_exp(sign * angle * axis)
    return R @ lever if rotated else R @ lever - lever


def _numbers(text):
    return [float(x) for x in re.findall(r"-?\d+\.\d+(?:e-?\d+)?", text)]


def test_tilt_accepts_the_exact_rotation(capsys):
    assert ex.check_tilt_shift(_shift)
    assert "Correct" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("mistake", "message"),
    [
        ({"sign": -1.0}, "tilts the wrong way"),
        ({"vertical": False}, "ignores the vertical acceleration"),
        ({"degrees": True}, "in degrees"),
        ({"rotated": True}, "rotated lever, not its shift"),
        ({"linear": True}, "small-angle"),
    ],
)
def test_tilt_names_each_mistake(capsys, mistake, message):
    assert not ex.check_tilt_shift(lambda r, a, g: _shift(r, a, g, **mistake))
    out = capsys.readouterr().out
    assert message in out
    assert _numbers(out) == []  # neither the expected shift nor the student's


def test_tilt_refuses_a_copied_number_and_a_stub(capsys):
    copied = _shift(np.array([0.04, -0.09, -0.27]), np.array([1.58, 0.30, 0.14]), 9.81)
    assert not ex.check_tilt_shift(lambda r, a, g: copied)
    assert "not (R - I) r" in capsys.readouterr().out
    assert not ex.check_tilt_shift(lambda r, a, g: None)
    assert "no answer yet" in capsys.readouterr().out
    assert not ex.check_tilt_shift(lambda r, a, g: np.linalg.norm(r) * 0.1)
    assert "shape" in capsys.readouterr().out


def test_tilt_handles_hover_without_dividing_by_zero(capsys):
    def unguarded(r, a, g):
        horizontal = np.array([a[0], a[1], 0.0])
        axis = np.cross([0, 0, 1.0], horizontal / np.linalg.norm(horizontal))
        return so3_exp(np.arctan2(np.linalg.norm(horizontal), g + a[2]) * axis) @ r - r

    with np.errstate(invalid="ignore"):
        assert not ex.check_tilt_shift(unguarded)  # NaN at a_h = 0
    assert "NaN" in capsys.readouterr().out


# ---------------------------------------------------------------- exercise 2: camera task
def _sigma(robot, q, target):
    T = robot.pose(q)
    return (T[:3, :3].T @ (target - T[:3, 3]))[:2]


def _make_camera(sign=1.0, kp_sign=-1.0, drift=True):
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
    assert "no answer yet" in capsys.readouterr().out


def test_camera_rejects_world_frame_and_copied_task(capsys):
    def world(robot, q, qd, target, poles):
        return Task.equality("camera", -robot.jacobian(q)[:2], np.zeros(2))

    assert not ex.check_camera_task(world)
    assert "ignores the camera's rotation" in capsys.readouterr().out
    frozen = Task.equality("camera", np.ones((2, 10)), np.zeros(2))
    assert not ex.check_camera_task(lambda *a: frozen)
    out = capsys.readouterr().out
    assert "Not yet" in out and _numbers(out) == []


# ---------------------------------------------------------------- exercise 3: DoF per level
def _dof(jacobians, n):
    return [
        n
        - (
            np.linalg.matrix_rank(np.vstack(jacobians[: i + 1]))
            if any(J.shape[0] for J in jacobians[: i + 1])
            else 0
        )
        for i in range(len(jacobians))
    ]


def test_dof_accepts_the_stacked_rank(capsys):
    assert ex.check_dof_after_levels(_dof)
    assert "Correct" in capsys.readouterr().out


def test_dof_names_each_mistake(capsys):
    rows = lambda Js, n: list(np.maximum(n - np.cumsum([J.shape[0] for J in Js]), 0))  # noqa: E731
    alone = lambda Js, n: [n - (np.linalg.matrix_rank(J) if J.shape[0] else 0) for J in Js]  # noqa: E731
    entering = lambda Js, n: [n, *_dof(Js, n)[:-1]]  # noqa: E731
    for func, message in (
        (rows, "counted rows"),
        (alone, "counted alone"),
        (entering, "entering each level"),
    ):
        assert not ex.check_dof_after_levels(func)
        out = capsys.readouterr().out
        assert message in out
        assert not re.search(r"\d", out.split("Not yet.")[1].replace("1..i", ""))


def test_dof_refuses_the_package_solver_a_copied_list_and_a_stub(capsys):
    def with_solver(jacobians, n):
        tasks = [
            Task.equality(f"t{i}", J, np.zeros(J.shape[0]), priority=i + 1)
            for i, J in enumerate(jacobians)
            if J.shape[0]
        ]
        solution = solve(tasks, method="lexqp")
        return [level.dof_after for level in solution.levels]

    assert not ex.check_dof_after_levels(with_solver)
    assert "calls the package's" in capsys.readouterr().out
    assert not ex.check_dof_after_levels(lambda Js, n: [4, 4, 4, 2, 0])
    assert "Not yet" in capsys.readouterr().out
    assert not ex.check_dof_after_levels(lambda Js, n: None)
    assert "no answer yet" in capsys.readouterr().out
