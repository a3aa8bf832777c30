"""Checkers of notebook 03: right answers pass, typical wrong ones fail with a useful message,
the package's own implementation is refused and no message gives the answer away."""

from __future__ import annotations

import numpy as np
import pytest

from lexsdp_teach import Task
from lexsdp_teach.exercises import nb03_qp_approaches as ex
from lexsdp_teach.methods.wqp import build_wqp
from lexsdp_teach.tasks import group_levels


def test_normalisation_right(capsys):
    assert ex.check_normalisation(lambda J: np.linalg.norm(2 * J.T @ J, 2))
    assert "Correct" in capsys.readouterr().out
    assert ex.check_normalisation(
        lambda J: np.sqrt(np.linalg.eigvalsh((2 * J.T @ J) @ (2 * J.T @ J)).max())
    )


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda J: np.linalg.norm(J.T @ J, 2), "factor 2"),
        (lambda J: np.linalg.norm(J, 2), "norm of the Jacobian"),
        (lambda J: np.linalg.norm(2 * J.T @ J), "Frobenius"),
        (lambda J: np.linalg.norm(2 * J.T @ J, 2) ** 2, "square root"),
        (lambda J: 2 * J.T @ J, "expected one"),
        (lambda J: 18.0, "your h is wrong"),  # a copied number
        (lambda J: None, "None"),
    ],
)
def test_normalisation_wrong(answer, expected, capsys):
    assert not ex.check_normalisation(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_normalisation_refuses_the_package_and_hides_the_value(capsys):
    def package(J):
        tasks = [Task.equality("t", J, np.zeros(J.shape[0]))]
        build_wqp(group_levels(tasks), J.shape[1])
        return np.linalg.norm(2 * J.T @ J, 2)

    assert not ex.check_normalisation(package)
    assert "package's" in capsys.readouterr().out
    ex.check_normalisation(lambda J: 1.5 * np.linalg.norm(2 * J.T @ J, 2))
    out = capsys.readouterr().out
    assert "Not yet" in out and "you return" not in out


def band(name, J, lower, upper):
    return Task.inequality(name, np.vstack([J, -J]), np.concatenate([upper, -lower]))


def test_band_right(capsys):
    assert ex.check_band_task(band)
    assert "Correct" in capsys.readouterr().out
    assert ex.check_band_task(
        lambda n, J, lo, up: Task.inequality(
            n, np.vstack([-3 * J, J]), np.concatenate([-3 * lo, up])
        )
    )


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (
            lambda n, J, lo, up: Task.inequality(n, np.vstack([J, J]), np.concatenate([up, lo])),
            "J x <= l",
        ),
        (
            lambda n, J, lo, up: Task.inequality(n, np.vstack([J, -J]), np.concatenate([up, lo])),
            "negates J but not",
        ),
        (
            lambda n, J, lo, up: Task.inequality(n, np.vstack([J, J]), np.concatenate([up, -lo])),
            "negates the bound but not J",
        ),
        (lambda n, J, lo, up: Task.inequality(n, J, up), "only one side"),
        (lambda n, J, lo, up: Task.equality(n, J, up), "equality"),
        (lambda n, J, lo, up: Task.inequality(n, [[-1.0, -2.0]], [-1.0]), "row(s)"),  # copied
        (lambda n, J, lo, up: None, "returned None"),
    ],
)
def test_band_wrong(answer, expected, capsys):
    assert not ex.check_band_task(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def line_stack(line, halfplanes):
    a, b = line
    tasks = [Task.equality("line", [a], [b], priority=1)]
    for k, (c, d, sense) in enumerate(halfplanes):
        row, rhs = (c, d) if sense == "<=" else (-c, -d)
        tasks.append(Task.inequality(f"h{k}", [row], [rhs], priority=2))
    return tasks


def test_line_stack_right(capsys):
    assert ex.check_line_stack(line_stack)
    assert "Correct" in capsys.readouterr().out


def with_change(change):
    def stack(line, halfplanes):
        return change(line_stack(line, halfplanes))

    return stack


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (with_change(lambda ts: [ts[0].with_priority(3)] + ts[1:]), "swapped"),
        (with_change(lambda ts: [ts[0].with_priority(2)] + ts[1:]), "share a level"),
        (with_change(lambda ts: ts[:-1] + [ts[-1].with_priority(3)]), "different levels"),
        (
            lambda line, hp: line_stack(line, [(c, d, "<=") for c, d, _ in hp]),
            "points the wrong way",
        ),
        (lambda line, hp: line_stack(line, hp)[:-1], "inequality rows"),
        (
            lambda line, hp: (
                [Task.equality("line", [[1.0, 1.0]], [1.0])] + line_stack(line, hp)[1:]
            ),
            "not the line",
        ),
        (lambda line, hp: None, "returned None"),
    ],
)
def test_line_stack_wrong(answer, expected, capsys):
    assert not ex.check_line_stack(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_slack_prediction(capsys):
    assert ex.check_slack_prediction("b")
    assert "Correct" in capsys.readouterr().out
    for wrong in ("a", "c", "d"):
        assert not ex.check_slack_prediction(wrong)
        out = capsys.readouterr().out
        assert "Not yet" in out and "'b'" not in out and "(b)" not in out
    assert not ex.check_slack_prediction(None)
    assert "no answer" in capsys.readouterr().out


def test_slack_prediction_matches_the_solver():
    from lexsdp_teach import solve

    line = (np.array([1.0, 1.0]), 1.0)
    halfplanes = [
        (np.array([1.0, 0.0]), 2.0, ">="),
        (np.array([0.0, 1.0]), 0.0, ">="),
        (np.array([1.0, 0.0]), 3.0, "<="),
    ]
    sol = solve(line_stack(line, halfplanes), method="lexqp")
    slacks = np.concatenate([sol.levels[1].slacks[f"h{k}"] for k in range(3)])
    assert np.allclose(slacks, [0.5, 0.5, 0.0], atol=1e-6)  # choice (b)


def test_line_stack_refuses_the_checkers_own_reference(capsys):
    assert not ex.check_line_stack(ex._reference_line_stack)
    assert "_reference_line_stack" in capsys.readouterr().out


def test_line_stack_all_half_planes_in_one_task_is_right(capsys):
    def one_task(line, halfplanes):
        line_task, *rows = line_stack(line, halfplanes)
        return [
            line_task,
            Task.inequality(
                "half-planes",
                np.vstack([t.J for t in rows]),
                np.concatenate([t.rhs for t in rows]),
                priority=2,
            ),
        ]

    for _ in range(3):
        assert ex.check_line_stack(one_task)
    assert "Not yet" not in capsys.readouterr().out


def test_line_stack_names_a_scaled_row(capsys):
    """A normalised row allows the same half-plane but weighs its slack differently."""

    def normalised(line, halfplanes):
        line_task, *rows = line_stack(line, halfplanes)
        return [line_task] + [
            Task.inequality(
                t.name, t.J / np.linalg.norm(t.J), t.rhs / np.linalg.norm(t.J), priority=2
            )
            for t in rows
        ]

    assert not ex.check_line_stack(normalised)
    out = capsys.readouterr().out
    assert "scaled" in out and "its slack is scaled too" in out
