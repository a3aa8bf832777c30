"""The weighted QP (methods/wqp.py)."""

import numpy as np
import pytest
from reference_problems import random_stack

from lexsdp_teach import InfeasibleError, MethodError, Task, build_wqp, group_levels, solve


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_wqp_approaches_lexqp_as_weights_separate(seed):
    """With one task per level. (Within a level, h_i weighs tasks unlike the strict hierarchy,
    which weighs every row alike, so with several tasks per level the limits differ.)"""
    rng = np.random.default_rng(seed)
    tasks = [
        Task.equality(f"t{p}", rng.normal(size=(2, 5)), rng.normal(size=2), priority=p)
        for p in (1, 2, 3)
    ] + [Task.equality("rest", np.eye(5), np.zeros(5), priority=4)]
    ref = solve(tasks, method="lexqp").x
    errors = [
        np.max(np.abs(solve(tasks, method="wqp", weight_ratio=r).x - ref))
        for r in (1.0, 10.0, 100.0, 1e3)
    ]
    assert all(b < a for a, b in zip(errors, errors[1:], strict=False))
    assert errors[-1] < 1e-2 < errors[0]
    # (Past about 1e4, the lowest weight, ratio**-3, sinks below the solver's tolerance and
    # the error grows again: weights cannot stand in for many strict levels.)


def test_several_tasks_per_level_do_not_converge_to_lexqp():
    rng = np.random.default_rng(4)
    tasks = random_stack(rng, 4, 3, inequalities=False)
    ref = solve(tasks, method="lexqp").x
    # four levels at a ratio of 1e5: the lowest weight is 1e-15, and solve() says so
    with pytest.warns(UserWarning, match="below 1e-10 of the largest"):
        gap = np.max(np.abs(solve(tasks, method="wqp", weight_ratio=1e5).x - ref))
    assert gap > 1e-2


def test_normalisation_makes_weights_scale_free():
    """h_i = ||H_i||_2 removes the scale of a task: scaling J_i and b_i changes nothing."""
    J1, J2 = np.array([[1.0, 0.0]]), np.array([[1.0, 1.0]])
    base = [Task.equality("a", J1, [1.0], priority=1), Task.equality("b", J2, [0.0], priority=2)]
    scaled = [
        Task.equality("a", 1e3 * J1, [1e3], priority=1),
        Task.equality("b", J2, [0.0], priority=2),
    ]
    np.testing.assert_allclose(
        solve(base, method="wqp", weight_ratio=10).x,
        solve(scaled, method="wqp", weight_ratio=10).x,
        atol=1e-7,
    )


def test_build_wqp_matrices():
    tasks = [
        Task.equality("a", [[2.0, 0.0]], [2.0], priority=1, weight=4.0),
        Task.inequality("lim", [[0.0, 1.0]], [1.0], priority=1),
        Task.equality("b", [[0.0, 1.0]], [3.0], priority=2),
    ]
    qp, weights = build_wqp(group_levels(tasks), 2, weight_ratio=10.0)
    assert weights == {"a": 4.0, "b": 0.1}
    # H = 2 sum (w_i / h_i) J_i^T J_i with h_i = 2 ||J_i||^2
    H = 2 * (4.0 / 8.0) * np.diag([4.0, 0.0]) + 2 * (0.1 / 2.0) * np.diag([0.0, 1.0])
    np.testing.assert_allclose(qp.H, H)
    np.testing.assert_allclose(qp.C, [[0.0, 1.0]])
    sol = solve(tasks, method="wqp", weight_ratio=10.0)
    np.testing.assert_allclose(sol.x, [1.0, 1.0], atol=1e-7)  # the inequality is hard


def test_weighted_qp_trades_off_where_the_hierarchy_would_not():
    tasks = [
        Task.equality("first", [[1.0, 1.0]], [2.0], priority=1),
        Task.equality("second", [[1.0, -1.0]], [0.0], priority=2),
        Task.equality("conflict", [[1.0, 0.0]], [3.0], priority=3),
    ]
    lex = solve(tasks, method="lexqp")
    w = solve(tasks, method="wqp", weight_ratio=10.0)
    assert lex.level(1).cost == pytest.approx(0.0, abs=1e-10)
    assert w.level(1).cost > 1e-4  # a weighted sum lets the top task give way


def test_bad_weight_ratio():
    with pytest.raises(MethodError):
        solve([Task.equality("a", [1.0], [0.0])], method="wqp", weight_ratio=0.0)


def _stack_against_a_wall():
    return [
        Task.inequality("wall", [[1.0, 0.0]], [0.5], priority=1),
        Task.equality("target", np.eye(2), [2.0, 1.0], priority=2),
    ]


def test_a_solver_point_through_a_hard_row_is_mended_not_returned(monkeypatch):
    from lexsdp_teach.backends import clarabel_

    honest = clarabel_.solve_qp

    def through_the_wall(qp, **kw):
        res = honest(qp, **kw)
        res.y = res.y + np.array([0.3, 0.0])  # "solved", 0.3 beyond the wall
        return res

    monkeypatch.setattr(clarabel_, "solve_qp", through_the_wall)
    sol = solve(_stack_against_a_wall(), method="wqp", backend="clarabel")
    assert sol.x[0] <= 0.5 + 1e-9
    assert np.allclose(sol.x, [0.5, 1.0], atol=1e-8)
    assert sol.levels[0].certificate.feasibility <= 1e-9


def test_a_solver_point_that_cannot_be_mended_raises(monkeypatch):
    from lexsdp_teach import SolverError
    from lexsdp_teach.backends import clarabel_
    from lexsdp_teach.methods import cascade

    honest = clarabel_.solve_qp

    def through_the_wall(qp, **kw):
        res = honest(qp, **kw)
        res.y = res.y + np.array([0.3, 0.0])
        return res

    monkeypatch.setattr(clarabel_, "solve_qp", through_the_wall)
    monkeypatch.setattr(
        "lexsdp_teach.api.polish_level",
        lambda problem, z: cascade.Polished(z, cascade.certify_level(problem, z)),
    )
    with pytest.raises(SolverError, match="breaks a hard row"):
        solve(_stack_against_a_wall(), method="wqp", backend="clarabel")


@pytest.mark.parametrize("no_bound", [1e12, 1e20])
def test_no_bound_written_as_a_huge_number_is_no_bound(no_bound):
    # Clarabel stopped with InsufficientProgress or "infeasible" on a hard row of rhs 1e12-1e20:
    # such a row is left out and checked at the answer, as +inf is dropped
    rng = np.random.default_rng(3)
    J = rng.normal(size=(1, 4))
    track = Task.equality("track", rng.normal(size=(2, 4)), [0.5, -0.2], priority=2)
    rest = Task.equality("rest", np.eye(4), np.zeros(4), priority=3)
    box = (-np.full(4, 2.0), np.array([2.0, no_bound, 2.0, no_bound]))
    huge = solve(
        [Task.inequality("far", J, [no_bound], priority=1), track, rest], "wqp", bounds=box
    )
    box_inf = (box[0], np.where(box[1] > 2.0, np.inf, box[1]))
    none = solve(
        [Task.inequality("far", J, [np.inf], priority=1), track, rest], "wqp", bounds=box_inf
    )
    np.testing.assert_allclose(huge.x, none.x, atol=1e-8)


def test_contradictory_hard_rows_are_infeasible_whatever_huge_rows_stand_beside():
    # the least violation (2) was measured against a scale that included a row of rhs 1e12,
    # so the stack was reported a solver failure instead of infeasible
    a = np.array([[1.0, -0.3, 1.1, -0.1]])
    tasks = [
        Task.inequality("pair", np.vstack([a, -a]), [-1.0, -1.0], priority=1),
        Task.inequality("far", [[0.25, 1.7, 0.7, 1.3]], [1e12], priority=2),
        Task.equality("track", [[0.8, -0.2, -0.5, 0.0]], [0.9], priority=3),
    ]
    with pytest.raises(InfeasibleError, match="pair rows"):
        solve(tasks, method="wqp", bounds=(-2.0, 2.0))


@pytest.mark.parametrize("target", [1e9, 1e30, 1e70])
def test_a_target_far_beyond_the_box(target):
    """Clarabel calls the weighted QP infeasible (its residual variables are of the size of the
    target); the linearised QP and its polish give the optimum, held only where the target
    presses: x_1, which only the second task uses, is its own target, not the bound."""
    tasks = [
        Task.equality("far", [[1.0, 0.0]], [target], priority=1),
        Task.equality("near", [[0.0, 1.0]], [0.5], priority=2),
    ]
    sol = solve(tasks, method="wqp", bounds=(-1.0, 1.0))
    np.testing.assert_allclose(sol.x, [1.0, 0.5], atol=1e-12)
    assert sol.levels[0].status == "analytic" and sol.levels[0].certificate.ok
