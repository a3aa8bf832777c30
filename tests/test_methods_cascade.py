"""Algorithm 1's loop (methods/cascade.py): keeping and locking rows, eliminating locked
equalities, polishing and its certificate, the lexicographic property."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_problems import random_stack, uam_like_stack

from lexsdp_teach import Task, solve
from lexsdp_teach.backends import clarabel_


def test_levels_keep_satisfied_rows_and_lock_violated_rows():
    tasks = [
        Task.inequality("box", np.vstack([np.eye(2), -np.eye(2)]), [1, 1, 1, 1], priority=1),
        Task.inequality("far", [[1.0, 0.0], [0.0, 1.0]], [-2.0, 0.5], priority=2),
        Task.equality("rest", np.eye(2), np.zeros(2), priority=3),
    ]
    sol = solve(tasks, method="lexqp")
    lv = sol.level(2)
    assert lv.locked_rows["far"].tolist() == [0]  # x0 <= -2 cannot hold inside the box
    assert lv.kept_rows["far"].tolist() == [1]
    np.testing.assert_allclose(sol.x, [-1.0, 0.0], atol=1e-8)
    assert lv.slacks["far"] == pytest.approx([1.0, 0.0], abs=1e-8)


def test_bounds_hold_at_every_level():
    tasks = [
        Task.equality("far", np.eye(3), [5.0, -5.0, 0.5], priority=1),
        Task.equality("rest", np.eye(3), np.zeros(3), priority=2),
    ]
    for method in ("lexqp", "lexsdp"):
        sol = solve(tasks, method=method, bounds=(-1.0, 1.0))
        np.testing.assert_allclose(sol.x, [1.0, -1.0, 0.5], atol=1e-7)


def test_literal_algorithm_equals_nullspace_elimination():
    rng = np.random.default_rng(3)
    for _ in range(5):
        tasks = uam_like_stack(rng)
        a = solve(tasks, method="lexqp", bounds=(-2.0, 2.0))
        b = solve(tasks, method="lexqp", bounds=(-2.0, 2.0), eliminate=False)
        np.testing.assert_allclose(a.x, b.x, atol=1e-6)
        np.testing.assert_allclose(a.costs, b.costs, atol=1e-6)


def test_dof_accounting():
    rng = np.random.default_rng(0)
    tasks = [
        Task.equality("a", rng.normal(size=(2, 5)), rng.normal(size=2), priority=1),
        Task.equality("b", rng.normal(size=(1, 5)), rng.normal(size=1), priority=2),
        Task.equality("c", np.eye(5), np.zeros(5), priority=3),
        Task.equality("d", rng.normal(size=(1, 5)), [1.0], priority=4),
    ]
    sol = solve(tasks, method="lexqp")
    assert [(lv.dof_before, lv.dof_after) for lv in sol.levels] == [(5, 3), (3, 2), (2, 0), (0, 0)]
    assert sol.level(4).status == "determined"


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), n=st.integers(2, 7), levels=st.integers(1, 4))
def test_lexicographic_property(seed, n, levels):
    """The cost each level reaches does not change when lower levels are added."""
    rng = np.random.default_rng(seed)
    tasks = random_stack(rng, n, levels, regularise=False)
    full = solve(tasks, method="lexqp", bounds=(-3.0, 3.0))
    for k in range(1, levels + 1):
        upper = [t for t in tasks if t.priority <= k]
        part = solve(upper, method="lexqp", bounds=(-3.0, 3.0))
        np.testing.assert_allclose(part.costs, full.costs[:k], atol=1e-6, rtol=1e-6)


@pytest.mark.parametrize("method", ["lexqp", "lexsdp"])
def test_level_whose_feasible_set_is_a_point(method):
    """Two kept rows pin x0 = 1 from both sides: no interior is left for the levels below.
    The binding row (positive multiplier) is locked as an equality, so they still solve."""
    tasks = [
        Task.inequality("x0 <= 1", [1.0, 0.0, 0.0], [1.0], priority=1),
        Task.inequality("x0 >= 1", [-1.0, 0.0, 0.0], [-1.0], priority=1),
        Task.equality("x0 = 5, x1 = 2", [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], [5.0, 2.0], priority=2),
        Task.equality("rest", np.eye(3), np.zeros(3), priority=3),
    ]
    sol = solve(tasks, method=method, bounds=(-4.0, 4.0))
    np.testing.assert_allclose(sol.x, [1.0, 2.0, 0.0], atol=1e-8)
    assert sol.level(2).dof_after == 1  # x1 locked by the task, x0 by the binding hard row


def test_an_early_stopped_solver_is_accepted_only_when_certified(monkeypatch):
    from lexsdp_teach import SolverError
    from lexsdp_teach.backends import BackendResult

    tasks = uam_like_stack(np.random.default_rng(7))
    good = solve(tasks, method="lexqp", bounds=(-2.0, 2.0))
    real = clarabel_.solve_qp

    def stopped(qp, **kw):
        res = real(qp, **kw)
        return BackendResult(y=res.y, status="inaccurate", raw_status="MaxIterations")

    monkeypatch.setattr(clarabel_, "solve_qp", stopped)
    sol = solve(tasks, method="lexqp", bounds=(-2.0, 2.0), shortcut=False)
    np.testing.assert_allclose(sol.x, good.x, atol=1e-8)
    assert {lv.status for lv in sol.levels} <= {"certified", "determined"}

    def garbage(qp, **kw):
        return BackendResult(
            y=np.full(qp.n_y, 0.123), status="inaccurate", raw_status="MaxIterations"
        )

    from lexsdp_teach.backends import cvxpy_

    monkeypatch.setattr(clarabel_, "solve_qp", garbage)
    monkeypatch.setattr(cvxpy_, "solve_qp", garbage)
    # (polishing may still certify a level from a poor start: a KKT point is optimal wherever
    # it came from; sooner or later a level cannot be certified)
    with pytest.raises(SolverError, match="could be certified") as err:
        solve(tasks, method="lexqp", bounds=(-2.0, 2.0), shortcut=False)
    assert err.value.level in {lv.priority for lv in good.levels}
    assert err.value.problem is not None


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), n=st.integers(2, 8), levels=st.integers(1, 5))
def test_shortcut_gives_the_same_answer(seed, n, levels):
    rng = np.random.default_rng(seed)
    tasks = random_stack(rng, n, levels)
    for method in ("lexqp", "lexsdp"):
        full = solve(tasks, method=method, bounds=(-3.0, 3.0))
        fast = solve(tasks, method=method, bounds=(-3.0, 3.0), shortcut=True)
        np.testing.assert_allclose(fast.x, full.x, atol=1e-7)
        np.testing.assert_allclose(fast.costs, full.costs, atol=1e-7, rtol=1e-7)


def test_shortcut_skips_levels_whose_free_optimum_is_feasible():
    tasks = [
        Task.inequality("far away", [1.0, 0.0], [5.0], priority=1),
        Task.equality("reach", [[1.0, 1.0]], [1.0], priority=2),
        Task.inequality("wall", [1.0, 0.0], [0.2], priority=3),
        Task.equality("rest", np.eye(2), np.zeros(2), priority=4),
    ]
    sol = solve(tasks, method="lexqp")
    # the wall is violated where level 2 left x: the active set read off that point (the
    # wall on its boundary) solves level 3, and the wall binds the last level the same way
    assert [lv.status for lv in sol.levels] == ["analytic"] * 4
    assert [lv.attempts[0].split(",")[0] for lv in sol.levels] == ["unconstrained optimum"] * 2 + [
        "active set of the unconstrained optimum"
    ] * 2
    np.testing.assert_allclose(sol.x, [0.2, 0.8], atol=1e-8)
    without = solve(tasks, method="lexqp", shortcut=False)
    assert [lv.status for lv in without.levels] == ["solved"] * 4
    np.testing.assert_allclose(sol.x, without.x, atol=1e-8)


@pytest.mark.parametrize("seed", range(4))
def test_shortcut_guess_that_fails_goes_to_the_solver(seed):
    # a level whose active set is not the one read off its unconstrained optimum (the pose
    # levels of a stack of the UAM's shape) is solved by the solver, and the answer is the
    # one without any shortcut
    tasks = uam_like_stack(np.random.default_rng(seed))
    bounds = (-np.ones(tasks[0].n), np.ones(tasks[0].n))
    sol = solve(tasks, method="lexqp", bounds=bounds)
    ref = solve(tasks, method="lexqp", bounds=bounds, shortcut=False)
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-8)
    np.testing.assert_allclose(sol.costs, ref.costs, rtol=1e-9, atol=1e-12)
    assert "solved" in [lv.status for lv in sol.levels]  # the guess did not do every level
    assert all(lv.certificate.ok for lv in sol.levels if lv.certificate is not None)
