"""Checkers of notebook 00: right answers pass, typical wrong ones fail with a useful message,
the package's own implementation is refused and no message gives the answer away."""

from __future__ import annotations

import re

import numpy as np
import pytest
from stored_stubs import shown

from lexsdp_teach import Task, solve
from lexsdp_teach.exercises import nb00_start_here as ex
from lexsdp_teach.robots.base import ChainLink, Robot


def rail_jacobian(q, l1, l2):
    _, q1, q2 = q
    s1, c1, s12, c12 = np.sin(q1), np.cos(q1), np.sin(q1 + q2), np.cos(q1 + q2)
    return np.array(
        [
            [1.0, -l1 * s1 - l2 * s12, -l2 * s12],
            [0.0, l1 * c1 + l2 * c12, l2 * c12],
            [0.0, 1.0, 1.0],
        ]
    )


def numbers_in(text):
    return [float(x) for x in re.findall(r"-?\d+\.\d+", text)]


def test_rail_jacobian_right(capsys):
    assert ex.check_rail_arm_jacobian(rail_jacobian)
    assert "Correct" in capsys.readouterr().out


def test_rail_jacobian_matches_finite_differences():
    q, l1, l2 = np.array([0.2, 0.7, -1.1]), 0.5, 0.4
    h = 1e-6
    cols = [
        (ex.rail_arm_tip(q + h * e, l1, l2) - ex.rail_arm_tip(q - h * e, l1, l2)) / (2 * h)
        for e in np.eye(3)
    ]
    assert np.allclose(np.column_stack(cols), rail_jacobian(q, l1, l2), atol=1e-8)


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda q, l1, l2: rail_jacobian(q, l1, l2).T, "transpose"),
        (lambda q, l1, l2: rail_jacobian(q, l1, l2)[:2], "rotation row"),
        (
            lambda q, l1, l2: rail_jacobian(q, l1, l2) + np.outer([0, 0, 1], [1, 0, 0]),
            "does not turn",
        ),
        (lambda q, l1, l2: rail_jacobian(q, l1, l2) - np.outer([1, 0, 0], [1, 0, 0]), "rail"),
        (lambda q, l1, l2: rail_jacobian(q, l1, l2) * np.array([1, 1, 0.5]), "column(s) of q2"),
        (lambda q, l1, l2: rail_jacobian([0.3, 0.4, 1.1], l1, l2), "position rows"),
        (lambda q, l1, l2: None, "None"),
        (lambda q, l1, l2: 1 / 0, "ZeroDivisionError"),
        ("not a function", "not a function"),
    ],
)
def test_rail_jacobian_wrong(answer, expected, capsys):
    assert not ex.check_rail_arm_jacobian(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_rail_jacobian_refuses_the_package_robot(capsys):
    def with_package(q, l1, l2):
        Robot("rail", [ChainLink("prismatic")]).jacobian(np.zeros(1))
        return rail_jacobian(q, l1, l2)

    assert not ex.check_rail_arm_jacobian(with_package)
    assert "package's" in capsys.readouterr().out


def test_rail_jacobian_feedback_never_shows_the_expected_matrix(capsys):
    ex.check_rail_arm_jacobian(lambda q, l1, l2: rail_jacobian(q, l1, l2) * 1.1)
    out = capsys.readouterr().out
    assert "Not yet" in out and "[1, 0, 0]" not in out and "[[" not in out


def free_dof(jacobians):
    n = jacobians[0].shape[1]
    return [n - np.linalg.matrix_rank(np.vstack(jacobians[: k + 1])) for k in range(len(jacobians))]


def test_free_dof_right(capsys):
    assert ex.check_free_dof(free_dof)
    assert "Correct" in capsys.readouterr().out


def test_free_dof_wrong(capsys):
    def by_rows(jacobians):
        n = jacobians[0].shape[1]
        return list(np.maximum(n - np.cumsum([J.shape[0] for J in jacobians]), 0))

    def by_ranks(jacobians):
        n = jacobians[0].shape[1]
        return list(np.maximum(n - np.cumsum([np.linalg.matrix_rank(J) for J in jacobians]), 0))

    assert not ex.check_free_dof(by_rows)
    assert "number of rows" in capsys.readouterr().out
    assert not ex.check_free_dof(by_ranks)
    assert "one by one" in capsys.readouterr().out
    assert not ex.check_free_dof(lambda js: free_dof(js)[:-1])
    assert "one count per level" in capsys.readouterr().out
    assert not ex.check_free_dof(lambda js: [1, 0, 0])  # the rail arm's, copied
    assert "Not yet" in capsys.readouterr().out
    assert not ex.check_free_dof(None)
    assert "no answer yet" in capsys.readouterr().out


def test_free_dof_refuses_the_package_solver(capsys):
    def with_solver(jacobians):
        tasks = [
            Task.equality(f"t{i}", J, np.zeros(J.shape[0]), priority=i + 1)
            for i, J in enumerate(jacobians)
        ]
        return [lv.dof_after for lv in solve(tasks, method="ls").levels]

    assert not ex.check_free_dof(with_solver)
    assert "package's" in capsys.readouterr().out


def right_stack(q, lengths, v_des, rail_speed):
    J = rail_jacobian(q, *lengths)
    return [
        Task.equality("tip", J[:2], v_des, priority=1),
        Task.equality("rail", [[1.0, 0.0, 0.0]], [rail_speed], priority=2),
        Task.equality("elbow", [[0.0, 0.0, 1.0]], [0.0], priority=3),
    ]


def test_stack_right(capsys):
    assert ex.check_rail_stack(right_stack)
    assert "Correct" in capsys.readouterr().out


def test_stack_right_with_scaled_rows_and_other_priority_numbers():
    def scaled(q, lengths, v_des, rail_speed):
        tip, _, _ = right_stack(q, lengths, v_des, rail_speed)
        return [
            tip.with_priority(2),
            Task.equality("rail", [[2.0, 0.0, 0.0]], [2 * rail_speed], priority=5),
            Task.equality("elbow", [[0.0, 0.0, -1.0]], [0.0], priority=9),
        ]

    assert ex.check_rail_stack(scaled)


def reorder(p_tip, p_rail, p_elbow):
    def stack(*args):
        tip, rail, elbow = right_stack(*args)
        return [tip.with_priority(p_tip), rail.with_priority(p_rail), elbow.with_priority(p_elbow)]

    return stack


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (reorder(1, 3, 2), "swapped"),
        (reorder(1, 1, 1), "share a priority"),
        (reorder(3, 1, 2), "not on top"),
        (lambda q, L, v, s: right_stack(q, L, v, 0.0), "d_dot = rail_speed"),
        (lambda q, L, v, s: right_stack(q, L, -v, s), "desired tip velocity"),
        (lambda q, L, v, s: right_stack([0.3, 0.4, 1.1], L, v, s), "position Jacobian"),
        (lambda q, L, v, s: right_stack(q, L, v, s)[:2], "expected 3"),
        (lambda q, L, v, s: None, "returned None"),
    ],
)
def test_stack_wrong(answer, expected, capsys):
    assert not ex.check_rail_stack(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_stack_feedback_never_shows_the_expected_tasks(capsys):
    ex.check_rail_stack(lambda q, L, v, s: right_stack(q, L, v, 2 * s + 0.1))
    out = capsys.readouterr().out
    assert "Not yet" in out and "[[" not in out and "q_dot =" not in out


def test_no_reference_number_in_any_feedback(monkeypatch, capsys):
    """Record every reference Jacobian the checkers compute; none of its entries is printed
    (unless it happens to equal an input the message names)."""
    seen, inputs = [], set()
    original = ex._jacobian

    def recording(q, l1, l2):
        J = original(q, l1, l2)
        seen.append(J)
        inputs.update(f"{abs(v):.3f}" for v in [*np.ravel(q), l1, l2])
        return J

    monkeypatch.setattr(ex, "_jacobian", recording)
    ex.check_rail_arm_jacobian(lambda q, l1, l2: rail_jacobian(q, l1, l2) * 1.01)
    ex.check_rail_stack(lambda q, L, v, s: right_stack(q, L, v, 2 * s + 0.1))
    out = capsys.readouterr().out
    assert seen and out.count("Not yet") == 2
    for v in np.concatenate([J.ravel() for J in seen]):
        if abs(v - round(v)) > 1e-3 and f"{abs(v):.3f}" not in inputs:
            assert not shown(f"{v:.3f}", out) and not shown(f"{v:.4f}", out)


def test_the_checkers_own_references_are_refused(capsys):
    """The module's private reference functions compute every answer: handing one of them in
    (or calling it) is refused like the package's implementation."""
    assert not ex.check_rail_arm_jacobian(ex._jacobian)
    assert "_jacobian" in capsys.readouterr().out
    assert not ex.check_free_dof(ex._free_dof)
    assert "_free_dof" in capsys.readouterr().out
    assert not ex.check_rail_stack(ex._reference_stack)
    assert "_reference_stack" in capsys.readouterr().out
    assert not ex.check_rail_stack(
        lambda q, L, v, s: [
            Task.equality("tip", ex._jacobian(q, *L)[:2], v, priority=1),
            *right_stack(q, L, v, s)[1:],
        ]
    )
    assert "_jacobian" in capsys.readouterr().out


def projected_free_dof(jacobians, tol=None):
    """Count level by level on the projected Jacobians J_k P_(k-1)."""
    n = jacobians[0].shape[1]
    P, free, counts = np.eye(n), n, []
    for J in jacobians:
        A = J @ P
        r = np.linalg.matrix_rank(A, tol=tol)
        free -= r
        counts.append(free)
        V = np.linalg.svd(A)[2][:r].T
        P = P - V @ V.T
    return counts


def test_free_dof_by_projection(capsys):
    """The projector way is right with an absolute tolerance; with matrix_rank's relative
    default, a level that only repeats directions counts its round-off as rank, and the
    message says so."""
    for _ in range(5):
        assert ex.check_free_dof(lambda js: projected_free_dof(js, tol=1e-9))
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_free_dof(projected_free_dof)
    out = capsys.readouterr().out
    assert "relative to that projected matrix" in out and "absolute tolerance" in out


def test_rail_jacobian_by_finite_differences_is_refused(capsys):
    """The exercise asks for the derivatives; central differences of ex.rail_arm_tip are the
    check, and agree only to about 1e-10."""

    def by_differences(q, l1, l2, h=1e-6):
        return np.column_stack(
            [
                (ex.rail_arm_tip(q + h * e, l1, l2) - ex.rail_arm_tip(q - h * e, l1, l2)) / (2 * h)
                for e in np.eye(3)
            ]
        )

    assert not ex.check_rail_arm_jacobian(by_differences)
    assert "finite differences" in capsys.readouterr().out
