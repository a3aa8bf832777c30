"""Certified strict priority: every method and backend against independent references on the
degenerate stacks real robots produce (repeated rows, zero and low-rank rows, contradictions,
huge or infinite right-hand sides, nearly parallel rows, mixed scales), or the package's error;
never a wrong "solved"."""

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from reference_problems import (
    ReferenceFailed,
    cvxpy_cascade_costs,
    exact_equality_costs,
    found_by_property_search,
    uam_like_stack,
)
from strategies import degenerate_stacks, equality_stacks

from lexsdp_teach import LexError, SolverError, StackError, Task, available_backends, solve
from lexsdp_teach.backends import clarabel_, cvxpy_, daqp_

CONFIGS = [("lexqp", "clarabel"), ("lexqp", "cvxpy"), ("lexsdp", "clarabel"), ("lexqp", "daqp")]
SLOW = [("lexsdp", "sdpa"), ("lexsdp", "cvxpy")]
# LEXSDP_EXAMPLES=1000 searches deeper than a test run can afford
EXAMPLES = int(os.environ.get("LEXSDP_EXAMPLES", "20"))
BOUNDED = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


def assert_lexicographic(costs, reference, rtol=1e-6):
    """Level costs equal, higher levels first (relative ``rtol``).

    A level the package solves clearly better than the reference (by three orders of
    magnitude: the reference's interior-point solve missed a row of 1e-6 next to one of 1e6)
    ends the comparison: below it the two answer different questions.
    """
    for k, (c, r) in enumerate(zip(costs, reference, strict=True)):
        assert c <= r + rtol * (1.0 + abs(r)), f"level {k + 1}: cost {c} > reference {r}"
        if c < r - rtol * (1.0 + abs(r)) or (r > 1e-14 and c < 1e-3 * r):
            return
        assert abs(c - r) <= rtol * (1.0 + abs(r)), f"level {k + 1}: cost {c} != reference {r}"


def well_posed_levels(tasks) -> int:
    r"""How many levels from the top have costs that double precision determines to 1e-6.

    A level's rows of condition :math:`\kappa` (over their nonzero singular values) fix its
    own cost to about :math:`\kappa\,\epsilon`, but the point it hands down only to about
    :math:`\kappa^2 \epsilon` along its weak directions: with nearly parallel rows
    (:math:`\kappa \approx 10^6`) the levels below are not determined to 1e-6 by any solver,
    this package's or the reference's. The comparison includes a level of condition up to
    1e10 and stops below the first one above 1e5.
    """

    def condition(rows):
        s = np.linalg.svd(rows, compute_uv=False) if rows.size else np.zeros(0)
        s = s[s > 1e-14 * s.max()] if s.size and s.max() > 0 else s[:0]
        return s.max() / s.min() if s.size else 1.0

    count = 0
    for p in sorted({t.priority for t in tasks}):
        level = [t.J[np.isfinite(t.rhs)] for t in tasks if t.priority == p]
        # the level's rows, and each task's alone (nearly parallel rows inside one task stay
        # ill-conditioned when another task's row fills the weak direction)
        kappa = max([condition(np.vstack(level))] + [condition(rows) for rows in level])
        if kappa > 1e10:
            break
        count += 1
        if kappa > 1e5:
            break
    return count


def reference_costs(tasks, bounds):
    try:
        return cvxpy_cascade_costs(tasks, bounds)
    except ReferenceFailed:
        assume(False)


@pytest.mark.parametrize("name", list(found_by_property_search()))
def test_stacks_once_answered_wrongly(name):
    tasks, bounds = found_by_property_search()[name]
    if name == "two holds together":  # its optimum lies 1e9 away: an honest error, naming it
        for method, backend in CONFIGS + SLOW:
            with pytest.raises(SolverError, match="priority level 1"):
                solve(tasks, method=method, backend=backend, bounds=bounds)
        return
    reference = cvxpy_cascade_costs(tasks, bounds)
    answered = 0
    for method, backend in CONFIGS + SLOW:
        for shortcut in (True, False):
            try:
                sol = solve(tasks, method=method, backend=backend, bounds=bounds, shortcut=shortcut)
            except SolverError:
                continue
            answered += 1
            assert_lexicographic(sol.costs, reference)
            assert all(lv.certificate is None or lv.certificate.ok for lv in sol.levels)
    assert answered >= len(CONFIGS)  # the default path among them
    assert_lexicographic(solve(tasks, bounds=bounds).costs, reference)


def test_repeated_row_minimal_case():
    """The same row at two priorities: the second can only keep the first's value."""
    for make in (Task.equality, Task.inequality):
        tasks = [
            Task.equality("high", [[1, 1]], [1], priority=1),
            make("low", [[1, 1]], [-1], priority=2),
        ]
        for method, backend in CONFIGS + [("lexsdp", "sdpa")]:
            for shortcut in (True, False):
                sol = solve(tasks, method=method, backend=backend, shortcut=shortcut)
                # any x with x1 + x2 = 1 is optimal; nothing may blow up
                assert abs(sol.x.sum() - 1.0) < 1e-9 and np.max(np.abs(sol.x)) < 10
                np.testing.assert_allclose(sol.costs, [0.0, 4.0], atol=1e-9)
                assert sol.level(2).constant_rows["low"].tolist() == [0]
    ls = solve(
        [
            Task.equality("high", [[1, 1]], [1], priority=1),
            Task.equality("low", [[1, 1]], [-1], priority=2),
        ],
        method="ls",
    )
    np.testing.assert_allclose(ls.x, [0.5, 0.5], atol=1e-12)
    assert ls.level(2).dof_after == 1


@BOUNDED
@given(tasks=equality_stacks())
def test_equality_stacks_match_exact_rational_arithmetic(tasks):
    exact = [float(c) for c in exact_equality_costs(tasks)]
    for method, backend in [("ls", None)] + CONFIGS:
        sol = solve(tasks, method=method, backend=backend)
        assert_lexicographic(sol.costs, exact)
        assert all(lv.dof_after is None or lv.dof_after >= 0 for lv in sol.levels)


@BOUNDED
@given(case=degenerate_stacks())
def test_degenerate_stacks_match_the_cvxpy_cascade_or_raise(case):
    tasks, bounds = case
    reference = reference_costs(tasks, bounds)
    top = well_posed_levels(tasks)
    for method, backend in CONFIGS:
        try:
            sol = solve(tasks, method=method, backend=backend, bounds=bounds)
        except SolverError:
            continue  # an honest failure, never a wrong answer
        assert_lexicographic(sol.costs[:top], reference[:top])
        assert all(
            lv.status in ("solved", "certified", "analytic", "determined") for lv in sol.levels
        )
        assert all(lv.certificate is None or lv.certificate.ok for lv in sol.levels)


@settings(
    max_examples=max(6, EXAMPLES // 3), deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
@given(case=degenerate_stacks(max_n=4, max_levels=3))
def test_slow_backends_on_degenerate_stacks(case):
    tasks, bounds = case
    reference = reference_costs(tasks, bounds)
    top = well_posed_levels(tasks)
    for method, backend in SLOW:
        if not available_backends()[backend]:
            continue
        try:
            sol = solve(tasks, method=method, backend=backend, bounds=bounds)
        except SolverError:
            continue
        assert_lexicographic(sol.costs[:top], reference[:top])


def test_huge_and_infinite_rhs_do_not_distort_lower_levels():
    base = [
        Task.equality("reach", [[1.0, 1.0, 0.0]], [1.0], priority=2),
        Task.equality("rest", np.eye(3), [0.0, 3.0, 1.0], priority=3),
    ]
    ref = solve(base, method="lexqp")
    for big in (1e9, 1e12, 1e20, np.inf):
        tasks = [Task.inequality("never active", [[1.0, -2.0, 0.5]], [big], priority=1)] + base
        for method, backend in CONFIGS:
            sol = solve(tasks, method=method, backend=backend, bounds=(-1e30, 1e30))
            np.testing.assert_allclose(sol.x, ref.x, atol=1e-9)
            assert sol.level(1).kept_rows["never active"].tolist() == [0]
    sol = solve([Task.inequality("inf", [[1.0, 0.0, 0.0]], [np.inf], priority=1)] + base)
    assert sol.level(1).inactive_rows["inf"].tolist() == [0]


@pytest.mark.parametrize(("method", "backend"), CONFIGS + [("wqp", "clarabel"), ("ls", None)])
def test_a_solution_beyond_the_magnitude_limit_is_an_error(method, backend):
    """Where x^2 overflows every tolerance built from x is infinite, and a certificate would pass
    any point: a rhs of 1e200 was "solved" breaking level 1 by 1e200. Now: an error, by name."""
    if backend is not None and backend not in available_backends():
        pytest.skip(f"{backend} is not installed")
    limit = [Task.inequality("limit", [[1.0, 1.0]], [1.0], priority=1)] if method != "ls" else []
    far = Task.equality("far", [[1e-5, 0.0]], [1e75], priority=2)  # asks for x_0 = 1e80
    try:
        sol = solve(limit + [far], method=method, backend=backend)
    except (StackError, SolverError) as error:  # the point beyond the limit, or none certified
        assert error.level == 2 and "far" in str(error)
    else:  # the weighted QP reports its optimality but does not enforce it
        assert method == "wqp" and not sol.levels[0].certificate.ok
    # large but within the limit: the answer, with level 1 kept
    near = Task.equality("near", [[1.0, 0.0]], [1e70], priority=2)
    sol = solve(limit + [near], method=method, backend=backend)
    assert sol.x[0] == pytest.approx(1e70, rel=1e-9)
    if limit:
        assert sol.x[0] + sol.x[1] <= 1.0 + 1e-9 * 1e70


def _far_target_stack(rng):
    """Random levels, some with a target 1e3-1e40 times beyond a box of 1, inequality rows."""
    n, levels = int(rng.integers(3, 8)), int(rng.integers(2, 5))
    tasks = []
    for p in range(1, levels + 1):
        r = int(rng.integers(1, 3))
        rhs = rng.normal(size=r) * (10.0 ** rng.uniform(3, 40) if rng.random() < 0.4 else 1.0)
        tasks.append(Task.equality(f"e{p}", rng.normal(size=(r, n)), rhs, priority=p))
        if rng.random() < 0.6:
            rows, bound = rng.normal(size=(2, n)), rng.normal(size=2)
            tasks.append(Task.inequality(f"i{p}", rows, bound, priority=p))
    return tasks + [Task.equality("rest", np.eye(n), np.zeros(n), priority=levels + 1)]


@pytest.mark.parametrize("seed", range(4))
def test_targets_far_beyond_the_box_are_solved_alike(seed):
    """A level whose residual no point in the box reduces is its linear part to every digit:
    Clarabel and cvxpy call it infeasible (39 of 120 such stacks failed every configuration).
    The linearised level (a vertex, then the polish) solves them; the methods agree."""
    rng = np.random.default_rng(seed)
    linearised = 0
    for _ in range(10):
        tasks = _far_target_stack(rng)
        sols = [solve(tasks, method=m, backend=b, bounds=(-1.0, 1.0)) for m, b in CONFIGS]
        for sol in sols[1:]:
            assert_lexicographic(sol.costs, sols[0].costs)
            assert_lexicographic(sols[0].costs, sol.costs)
        linearised += any("linearised" in a for lv in sols[0].levels for a in lv.attempts)
    assert linearised  # the fallback was needed, not only present


def test_rows_of_round_off_in_a_task_do_not_split_the_methods():
    """One row of a task scaled to round-off (1e-18 to 1e-15 of the others, as at a singular
    configuration): taken as a row it asks for accelerations of 1e15, and lexqp, lexsdp and
    DAQP disagreed on whether to chase them (73 of 300 solves of such stacks). The levels read
    it as zero (tasks.ROW_ROUNDOFF), and the methods agree."""
    rng = np.random.default_rng(7)
    for _ in range(12):
        n, tasks = int(rng.integers(3, 7)), []
        for p in range(1, 4):
            J, rhs = rng.normal(size=(2, n)), rng.normal(size=2)
            J[int(rng.integers(2))] *= 10.0 ** rng.uniform(-18, -15)
            make = Task.inequality if rng.random() < 0.4 else Task.equality
            tasks.append(make(f"t{p}", J, rhs, priority=p))
        tasks.append(Task.equality("rest", np.eye(n), np.zeros(n), priority=4))
        sols = [solve(tasks, method=m, backend=b, bounds=(-1.0, 1.0)) for m, b in CONFIGS]
        for sol in sols[1:]:
            assert_lexicographic(sol.costs, sols[0].costs)
            assert_lexicographic(sols[0].costs, sol.costs)


def test_no_false_infeasibility_with_soft_levels_only():
    """Contradicting inequality tasks are soft: never InfeasibleError, at any priority."""
    tasks = [
        Task.inequality("x <= -1", [1.0, 0.0], [-1.0], priority=1),
        Task.inequality("x >= 1", [-1.0, 0.0], [-1.0], priority=1),
        Task.inequality("x >= 2", [-1.0, 0.0], [-2.0], priority=2),
        Task.equality("rest", np.eye(2), np.zeros(2), priority=3),
    ]
    for method, backend in CONFIGS + [("lexsdp", "sdpa")]:
        sol = solve(tasks, method=method, backend=backend, bounds=(-5.0, 5.0))
        np.testing.assert_allclose(sol.x, [0.0, 0.0], atol=1e-8)
        np.testing.assert_allclose(sol.costs, [2.0, 4.0, 0.0], atol=1e-8)


def test_near_parallel_rows_in_ls_keep_a_valid_hierarchy():
    rng = np.random.default_rng(0)
    row = rng.normal(size=6)
    tasks = [
        Task.equality(
            "a", np.vstack([row, row + 1e-6 * rng.normal(size=6)]), [1.0, 1.0 + 1e-6], priority=1
        ),
        Task.equality("b", rng.normal(size=(3, 6)), rng.normal(size=3), priority=2),
        Task.equality("c", rng.normal(size=(1, 6)), [2.0], priority=3),
    ]
    ls = solve(tasks, method="ls")
    qp = solve(tasks, method="lexqp")
    np.testing.assert_allclose(ls.x, qp.x, rtol=1e-6, atol=1e-6)
    assert [lv.dof_after for lv in ls.levels] == [4, 1, 0]
    assert_lexicographic(ls.costs, qp.costs)


def test_mixed_scales_in_one_task():
    rng = np.random.default_rng(1)
    J = np.vstack([1e6 * rng.normal(size=4), 1e-6 * rng.normal(size=4)])
    tasks = [
        Task.equality("mixed", J, [1e6, 1e-6], priority=1),
        Task.inequality("wall", rng.normal(size=(2, 4)), [0.1, 0.1], priority=2),
        Task.equality("rest", np.eye(4), np.zeros(4), priority=3),
    ]
    ref = cvxpy_cascade_costs(tasks, (-5.0, 5.0))
    for method, backend in CONFIGS:
        sol = solve(tasks, method=method, backend=backend, bounds=(-5.0, 5.0))
        assert_lexicographic(sol.costs, ref)
        if backend != "daqp":  # the cascade meets the small row exactly, not only in cost
            assert abs(J[1] @ sol.x - 1e-6) < 1e-12
        # DAQP weights each row by its norm squared, as the level cost does: its point meets
        # the 1e-6 row to within the cost's relative precision (1e-12 of 1e12), no better


@pytest.mark.parametrize("method, backend", CONFIGS)
def test_same_answer_cold_or_warm(method, backend):
    rng = np.random.default_rng(5)
    tasks = uam_like_stack(rng, regularise=False)  # x not unique at the end
    others = [uam_like_stack(rng, regularise=False) for _ in range(3)]
    for module in (clarabel_, cvxpy_, daqp_):
        module.clear_cache()
    cold = solve(tasks, method=method, backend=backend, bounds=(-2.0, 2.0))
    for other in others:
        solve(other, method=method, backend=backend, bounds=(-2.0, 2.0))
    warm = solve(tasks, method=method, backend=backend, bounds=(-2.0, 2.0))
    np.testing.assert_allclose(warm.x, cold.x, atol=1e-9)
    assert [lv.status for lv in warm.levels] == [lv.status for lv in cold.levels]


@pytest.mark.parametrize("backend", ["clarabel", "cvxpy"])
def test_same_point_after_solving_the_same_structure_at_other_scales(backend):
    # Nearly parallel inequality pairs and dependent rows (found by the property search). A
    # kept Clarabel solver updated with new numbers used to keep the equilibration of the data
    # it was built for: after the same structure at 1e3 and 1e-3 the point moved by 5.3 (on
    # other stacks by up to 1.7e4). With equilibration off an updated solver computes what a
    # new one would; cvxpy, which kept and updated its own Clarabel solver, now builds one.
    tasks = [
        Task.inequality(
            "in1.0",
            [
                [-1.075042205415167, -1.4728145651737814, -0.7690597827521297],
                [-1.0750427726968799, -1.4728149880370112, -0.7690590502665761],
            ],
            [1.8789608817517771, 1.1757926910929324],
            priority=1,
        ),
        Task.inequality(
            "in2.0",
            [
                [-1.0903606165121424, 1.0882443202738858, -1.3374164433141573],
                [-3.2710818495364276, 3.2647329608216573, -4.012249329942472],
            ],
            [-0.29074930483410677, -1.6437290794791588],
            priority=2,
        ),
        Task.equality(
            "eq3.0",
            [
                [0.29532772869626595, -0.2816524255401106, -0.7688914393001406],
                [0.8859831860887979, -0.8449572766203318, -2.3066743179004217],
            ],
            [1.0380520407584406, 0.793601531828683],
            priority=3,
        ),
    ]

    def scaled(factor):
        return [
            (Task.equality if t.is_equality else Task.inequality)(
                t.name, factor * t.J, factor * t.rhs, priority=t.priority
            )
            for t in tasks
        ]

    for module in (clarabel_, cvxpy_):
        module.clear_cache()
    cold = solve(tasks, method="lexqp", backend=backend)
    for factor in (1e3, 1e-3):
        solve(scaled(factor), method="lexqp", backend=backend)
    warm = solve(tasks, method="lexqp", backend=backend)
    np.testing.assert_array_equal(warm.x, cold.x)


def test_certificate_is_shown_on_the_result():
    sol = solve(
        uam_like_stack(np.random.default_rng(2)),
        method="lexsdp",
        bounds=(-2.0, 2.0),
        shortcut=False,
    )
    for lv in sol.levels:
        if lv.status == "determined":
            continue
        assert lv.certificate.ok and lv.certificate.stationarity <= 1e-7
        assert "certified" in lv.certificate.describe() and lv.attempts


def test_an_uncertified_point_is_reported_with_polish_off():
    tasks = uam_like_stack(np.random.default_rng(2))
    sol = solve(
        tasks,
        method="lexsdp",
        polish=False,
        shortcut=False,
        solver_options={"tol_gap_abs": 1e-3, "tol_gap_rel": 1e-3, "tol_feas": 1e-3},
    )
    assert "uncertified" in {lv.status for lv in sol.levels}


def test_errors_are_the_packages_own():
    assert issubclass(SolverError, LexError)
