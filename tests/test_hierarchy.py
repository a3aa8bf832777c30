"""The one-pass certificate of a whole hierarchy and the point of an active set, against the
level-by-level cascade: the same answers where it accepts, never a point the cascade beats."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from reference_problems import found_by_property_search, random_stack, uam_like_stack
from strategies import degenerate_stacks
from test_methods_certified import EXAMPLES, assert_lexicographic, well_posed_levels

from lexsdp_teach import LexError, Stack, Task, available_backends, solve
from lexsdp_teach.hierarchy import active_set_of, active_set_point, certify_hierarchy
from lexsdp_teach.tasks import check_bounds, group_levels

SETTINGS = settings(
    max_examples=2 * EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def _prepared(tasks, bounds):
    n = tasks[0].n
    return group_levels(tasks), n, check_bounds(bounds, n)


def _cascade(tasks, bounds):
    return solve(tasks, method="lexqp", bounds=bounds, one_pass=False)


def _records(sol):
    return [
        (
            lv.status if lv.status == "determined" else "",
            lv.dof_before,
            lv.dof_after,
            {k: list(v) for k, v in lv.locked_rows.items()},
            {k: list(v) for k, v in lv.kept_rows.items()},
            {k: list(v) for k, v in lv.constant_rows.items()},
        )
        for lv in sol.levels
    ]


def lexicographically_worse(costs, reference, rtol=1e-6) -> bool:
    for c, r in zip(costs, reference, strict=True):
        if c > r + rtol * (1.0 + abs(r)):
            return True
        if c < r - rtol * (1.0 + abs(r)):
            return False
    return False


def _level_costs(levels, x, rho=1.0):
    out = []
    for lv in levels:
        r = lv.E @ x - lv.g
        with np.errstate(invalid="ignore"):
            w = np.maximum(np.where(np.isfinite(lv.d), lv.C @ x - lv.d, 0.0), 0.0)
        out.append(float(r @ r) + rho * float(w @ w))
    return out


@pytest.mark.parametrize("seed", range(12))
def test_the_cascades_point_certifies_with_the_same_records(seed):
    rng = np.random.default_rng(seed)
    tasks = uam_like_stack(rng) if seed % 2 else random_stack(rng, 6, 4)
    bounds = (-3.0, 3.0) if seed % 3 else None
    sol = _cascade(tasks, bounds)
    levels, n, box = _prepared(tasks, bounds)
    cert = certify_hierarchy(levels, n, box, sol.x)
    assert cert.ok, cert.reason
    one = solve(tasks, method="lexqp", bounds=bounds)
    assert _records(type(sol)(sol.x, cert.results, "lexqp", None)) == _records(sol)
    np.testing.assert_allclose(one.x, sol.x, atol=1e-9)


@pytest.mark.parametrize("seed", range(12))
def test_the_point_of_the_cascades_active_set_is_the_cascades_point(seed):
    rng = np.random.default_rng(100 + seed)
    tasks = uam_like_stack(rng)
    bounds = (-1.0, 1.0) if seed % 2 else None
    sol = _cascade(tasks, bounds)
    levels, n, box = _prepared(tasks, bounds)
    x = active_set_point(levels, n, box, active_set_of(levels, box, sol.x))
    np.testing.assert_allclose(x, sol.x, atol=1e-9 * (1 + np.abs(sol.x).max()))
    assert certify_hierarchy(levels, n, box, x, guessed=True).ok


@pytest.mark.parametrize("seed", range(8))
def test_a_point_moved_off_the_optimum_is_refused_at_its_level(seed):
    """Along any direction a level above leaves free, a step changes a lower level's cost."""
    rng = np.random.default_rng(200 + seed)
    tasks = uam_like_stack(rng)
    sol = _cascade(tasks, None)
    levels, n, box = _prepared(tasks, None)
    for size in (1e-3, 1e-6):
        x = sol.x + size * rng.normal(size=n)
        cert = certify_hierarchy(levels, n, box, x)
        assert not cert.ok
        assert cert.reason.startswith("level ")


def test_points_outside_the_box_or_not_finite_are_refused():
    tasks = [Task.equality("target", np.eye(2), [5.0, 0.0], priority=1)]
    levels, n, box = _prepared(tasks, (-1.0, 1.0))
    assert certify_hierarchy(levels, n, box, np.array([1.5, 0.0])).reason == (
        "the point violates the box"
    )
    assert not certify_hierarchy(levels, n, box, np.array([np.nan, 0.0])).ok
    ok = certify_hierarchy(levels, n, box, np.array([1.0, 0.0]))
    assert ok.ok and ok.active.upper.tolist() == [True, False]


def test_a_hold_with_the_wrong_sign_is_refused():
    """x held on the bound x <= 1 while the level wants x smaller: the bound must be let go."""
    tasks = [Task.equality("target", [[1.0, 0.0]], [-5.0], priority=1)]
    levels, n, box = _prepared(tasks, (-10.0, 1.0))
    cert = certify_hierarchy(levels, n, box, np.array([1.0, 0.0]))
    assert not cert.ok and "level 1" in cert.reason


def test_a_row_repeated_at_a_lower_priority_is_constant_there():
    tasks = [
        Task.equality("high", [[1.0, 1.0]], [1.0], priority=1),
        Task.equality("low", [[1.0, 1.0]], [-1.0], priority=2),
        Task.equality("rest", np.eye(2), [0.0, 0.0], priority=3),
    ]
    sol = solve(tasks, method="lexqp", backend="daqp") if available_backends()["daqp"] else None
    levels, n, box = _prepared(tasks, None)
    cert = certify_hierarchy(levels, n, box, np.array([0.5, 0.5]))
    assert cert.ok
    assert list(cert.results[1].constant_rows["low"]) == [0]
    if sol is not None:
        np.testing.assert_allclose(sol.x, [0.5, 0.5], atol=1e-12)


@SETTINGS
@given(degenerate_stacks())
def test_one_pass_never_accepts_a_point_the_cascade_beats(case):
    """On the degenerate stacks: the cascade's point, and points near it, certify only if their
    level costs are lexicographically as good."""
    tasks, bounds = case
    try:
        sol = _cascade(tasks, bounds)
    except LexError:
        return
    levels, n, box = _prepared(tasks, bounds)
    reference = _level_costs(levels, sol.x)
    rng = np.random.default_rng(len(tasks))
    scale = 1.0 + np.abs(sol.x).max()
    m = well_posed_levels(tasks)  # below, no point is determined to 1e-6 (see there)
    for x in [sol.x] + [sol.x + s * scale * rng.normal(size=n) for s in (1e-2, 1e-5, 1e-8)]:
        cert = certify_hierarchy(levels, n, box, x)
        if cert.ok:
            assert not lexicographically_worse(_level_costs(levels, x)[:m], reference[:m])


@SETTINGS
@given(degenerate_stacks())
def test_the_kept_stacks_warm_start_gives_the_cold_answer(case):
    """A kept stack solves a stack, then the same stack with nudged right-hand sides: each time
    the answer is the one-shot solve's (same costs; same x where it is unique)."""
    tasks, bounds = case
    stack = Stack(method="lexqp", bounds=bounds)
    rng = np.random.default_rng(7)
    for step in range(3):
        nudged = [
            Task(
                t.name, t.J, t.rhs + 1e-3 * step * rng.normal(size=t.rhs.shape), t.kind, t.priority
            )
            for t in tasks
        ]
        try:
            cold = solve(nudged, method="lexqp", bounds=bounds)
        except LexError:
            return
        m = well_posed_levels(nudged)  # below, no point is determined to 1e-6 (see there)
        try:
            warm = stack.solve(nudged)
        except LexError:
            # where double precision does not determine a level, a solver may certify or not
            # depending on its own history; on a well-posed stack the warm step must succeed
            if m == len(cold.levels):
                raise
            return
        assert_lexicographic(warm.costs[:m], cold.costs[:m])
        assert_lexicographic(cold.costs[:m], warm.costs[:m])
        if warm.levels[-1].dof_after == 0 and m == len(warm.levels):
            np.testing.assert_allclose(warm.x, cold.x, atol=1e-7 * (1 + np.abs(cold.x).max()))


def test_warm_steps_are_certified_without_a_solver_and_deterministic():
    rng = np.random.default_rng(3)
    tasks = uam_like_stack(rng)
    stack = Stack(method="lexqp", bounds=(-3.0, 3.0))
    first = stack.solve(tasks)
    again = stack.solve(tasks)
    assert {lv.status for lv in again.levels} <= {"analytic", "determined"}
    assert "previous step's active set" in again.levels[0].attempts[0]
    assert again.info["warm_start"] and "warm_start" not in first.info
    np.testing.assert_array_equal(again.x, stack.solve(tasks).x)
    np.testing.assert_allclose(again.x, first.x, atol=1e-10)
    cold = Stack(method="lexqp", bounds=(-3.0, 3.0), warm_start=False)
    cold.solve(tasks)
    assert all(
        lv.status != "analytic" or "previous" not in "".join(lv.attempts)
        for lv in cold.solve(tasks).levels
    )


@pytest.mark.skipif(not available_backends()["daqp"], reason="needs the daqp extra")
@pytest.mark.parametrize("name", sorted(found_by_property_search()))
def test_daqp_one_pass_matches_the_cascade_on_the_stacks_once_answered_wrongly(name):
    tasks, bounds = found_by_property_search()[name]
    try:
        full = solve(tasks, method="lexqp", backend="daqp", bounds=bounds, one_pass=False)
    except LexError:
        with pytest.raises(LexError):
            solve(tasks, method="lexqp", backend="daqp", bounds=bounds)
        return
    fast = solve(tasks, method="lexqp", backend="daqp", bounds=bounds)
    np.testing.assert_allclose(fast.costs, full.costs, rtol=1e-6, atol=1e-9)


def test_a_warm_step_after_new_bounds_or_updated_numbers_is_the_cold_answer():
    rng = np.random.default_rng(8)
    tasks = uam_like_stack(rng)
    stack = Stack(method="lexqp", bounds=(-3.0, 3.0))
    stack.solve(tasks)
    for bounds in ((-0.2, 0.2), (-3.0, 3.0), (-0.05, 0.5)):
        warm = stack.solve(bounds=bounds)
        cold = solve(tasks, method="lexqp", bounds=bounds)
        np.testing.assert_allclose(warm.x, cold.x, atol=1e-9)
    stack.update("EE pose", rhs=tasks[5].rhs + 0.1)
    moved = [
        t if t.name != "EE pose" else Task.equality(t.name, t.J, t.rhs + 0.1, priority=6)
        for t in tasks
    ]
    np.testing.assert_allclose(
        stack.solve().x, solve(moved, method="lexqp", bounds=(-0.05, 0.5)).x, atol=1e-9
    )


def test_a_level_of_rows_of_very_different_norms_is_left_to_the_cascade():
    # Rows of norm 1.9e6 and 7e-7 in one task (found by the property search): the warm start
    # from the previous step's active set violated the small row by a distance of 1.4 at a cost
    # of 1e-12, below the large row's round-off floor, and then reached level 2 at 0 where the
    # cascade's point, which meets both rows, costs 31.5. Both pass a check in units of the
    # cost; the kept stack must give the one-shot point.
    tasks = [
        Task.inequality(
            "in1.0",
            [[1329897.272, 1359262.5592], [-6.2423744255e-07, -4.0127411543e-07]],
            [330150.546, -1.05654764e-06],
            priority=1,
        ),
        Task.equality("eq2.0", [[-1.2062988209, 0.0496370515]], [0.43134321], priority=2),
    ]
    one_shot = solve(tasks)
    stack = Stack()
    stack.solve(tasks)
    again = stack.solve(tasks)
    assert not again.info.get("warm_start")
    np.testing.assert_allclose(again.x, one_shot.x, rtol=1e-12, atol=1e-12)
    levels = group_levels(tasks)
    assert not certify_hierarchy(levels, 2, None, again.x).ok


def test_a_large_cost_above_does_not_hide_the_cost_of_a_level_below():
    """Each level's cost is summed on its own rows: as a difference of running sums over the
    stack, level 2's 0.25 after level 1's 1e40 came out 0, and any point passed below."""
    tasks = [
        Task.equality("far", [1.0, 0.0, 0.0], [1e20], priority=1),  # out of the box: 1e40
        Task.equality("b", [0.0, 1.0, 0.0], [0.5], priority=2),
        Task.equality("c", [0.0, 0.0, 1.0], [-0.25], priority=3),
    ]
    levels, n, box = _prepared(tasks, (-1.0, 1.0))
    assert certify_hierarchy(levels, n, box, np.array([1.0, 0.5, -0.25])).ok
    for wrong in ([1.0, 0.0, 0.0], [1.0, 0.5, 0.0]):
        cert = certify_hierarchy(levels, n, box, np.array(wrong))
        assert not cert.ok and "KKT residual" in cert.reason
