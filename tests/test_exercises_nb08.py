"""Tests of the notebook 08 checkers: right answers pass, typical mistakes get named, the
package's own functions and copied numbers are refused, and no expected value is printed."""

import re

import numpy as np
import pytest
from stored_stubs import printed_none_of

from lexsdp_teach.exercises import nb08_planar_4link as ex
from lexsdp_teach.robot_tasks.obstacle import segment_distance


@pytest.fixture
def draws(monkeypatch):
    """Make the checkers' draws reproducible, so that the test knows the expected values."""
    monkeypatch.setattr(ex, "_rng", lambda k: np.random.default_rng(200 + k))
    return lambda k: np.random.default_rng(200 + k)


def closest_point(a, b, c):
    u = b - a
    s = float(np.clip((c - a) @ u / (u @ u), 0.0, 1.0))
    return s, float(np.linalg.norm(a + s * u - c))


def link_row(a, b, J_a, J_b, c, d_min):
    s, _ = closest_point(a, b, c)
    e = a + s * (b - a) - c
    return (-2.0 * e @ ((1 - s) * J_a + s * J_b))[None, :], d_min**2 - e @ e


def cos_jdot(q, qd):
    return -np.cos(q.sum()) * qd.sum() * np.ones((1, q.size))


def test_closest_point(capsys, draws):
    assert ex.check_closest_point(closest_point)
    assert "Correct" in capsys.readouterr().out

    def unclipped(a, b, c):
        u = b - a
        s = (c - a) @ u / (u @ u)
        return s, np.linalg.norm(a + s * u - c)

    assert not ex.check_closest_point(unclipped)
    out = capsys.readouterr().out
    assert "not clipped" in out
    expected = [closest_point(a, b, c) for a, b, c in ex._segment_cases(draws(1))]
    printed_none_of(out, expected)
    assert not ex.check_closest_point(lambda a, b, c: closest_point(a, b, c)[::-1])
    assert "swapped" in capsys.readouterr().out
    assert not ex.check_closest_point(
        lambda a, b, c: (closest_point(a, b, c)[0], closest_point(a, b, c)[1] ** 2)
    )
    assert "squared" in capsys.readouterr().out
    assert not ex.check_closest_point(lambda a, b, c: segment_distance(a, b, c)[::-1])
    assert "package's" in capsys.readouterr().out
    assert not ex.check_closest_point(lambda a, b, c: (0.5, 0.7))  # copied numbers
    assert "does not match" in capsys.readouterr().out
    assert not ex.check_closest_point(None)
    assert "no answer yet" in capsys.readouterr().out


def test_link_obstacle_row(capsys, draws):
    assert ex.check_link_obstacle_row(link_row)
    assert "Correct" in capsys.readouterr().out

    def end_a(a, b, J_a, J_b, c, d_min):
        s, _ = closest_point(a, b, c)
        e = a + s * (b - a) - c
        return (-2.0 * e @ J_a)[None, :], d_min**2 - e @ e

    assert not ex.check_link_obstacle_row(end_a)
    out = capsys.readouterr().out
    assert "row of end a" in out
    assert not re.search(r"\d\.\d", out), "the feedback prints no number"
    assert not ex.check_link_obstacle_row(lambda *args: (-link_row(*args)[0], link_row(*args)[1]))
    assert "sign of J_o" in capsys.readouterr().out
    assert not ex.check_link_obstacle_row(lambda *args: (link_row(*args)[0], -link_row(*args)[1]))
    assert "sign of sigma_o" in capsys.readouterr().out
    assert not ex.check_link_obstacle_row(lambda *args: link_row(*args)[0])
    assert "return two things" in capsys.readouterr().out
    assert not ex.check_link_obstacle_row(lambda *args: (np.zeros((1, args[2].shape[1])), 0.0))
    assert "does not match" in capsys.readouterr().out
    assert not ex.check_link_obstacle_row(lambda *args: None)
    assert "no answer yet" in capsys.readouterr().out


def test_link_obstacle_row_refuses_the_package(capsys):
    def package(a, b, J_a, J_b, c, d_min):
        segment_distance(a, b, c)
        return link_row(a, b, J_a, J_b, c, d_min)

    assert not ex.check_link_obstacle_row(package)
    assert "package's segment_distance" in capsys.readouterr().out


def test_cos_jacobian_dot(capsys, draws):
    assert ex.check_cos_jacobian_dot(cos_jdot)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: -cos_jdot(q, qd))
    out = capsys.readouterr().out
    assert "sign" in out
    rng = draws(3)
    printed_none_of(out, cos_jdot(rng.uniform(-1.5, 1.5, 4), rng.uniform(-1, 1, 4)))
    assert not ex.check_cos_jacobian_dot(lambda q, qd: -np.cos(q.sum()) * np.ones((1, q.size)))
    assert "chain rule" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: -np.cos(q.sum()) * qd[None, :])
    assert "own speed" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: np.zeros((1, 4)))  # a copied array
    assert "does not match" in capsys.readouterr().out
    assert not ex.check_cos_jacobian_dot(lambda q, qd: 1 / 0)
    assert "raised" in capsys.readouterr().out


def test_cos_jacobian_dot_refuses_the_package(capsys):
    from lexsdp_teach.robot_tasks import PlanarOrientationTracking
    from lexsdp_teach.robots.planar import PlanarArm
    from lexsdp_teach.state import State

    def package(q, qd):
        task = PlanarOrientationTracking(np.pi / 2, poles=(1.0, 1.0))
        return task.jacobian_dot(State(PlanarArm(np.ones(q.size)), q, qd))

    assert not ex.check_cos_jacobian_dot(package)
    assert "package's" in capsys.readouterr().out


def test_stubs_say_only_no_answer_yet(capsys):
    for check, stub in (
        (ex.check_closest_point, lambda a, b, c: None),
        (ex.check_link_obstacle_row, lambda *args: None),
        (ex.check_cos_jacobian_dot, lambda q, qd: None),
    ):
        assert not check(stub)
        out = capsys.readouterr().out
        assert "no answer yet" in out and "Correct" not in out
