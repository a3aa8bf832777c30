import importlib.util
from pathlib import Path

import numpy as np
import pytest
from reference_problems import random_stack, uam_like_stack

from lexsdp_teach import MethodError, Task, solve
from lexsdp_teach.backends import BACKENDS, available_backends, daqp_
from lexsdp_teach.methods.cascade import run_cascade
from lexsdp_teach.tasks import check_bounds, group_levels

pytestmark = pytest.mark.skipif(not available_backends()["daqp"], reason="daqp not installed")

TOL = 1e-6


def _benchmark_stacks():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "stacks.py"
    spec = importlib.util.spec_from_file_location("benchmark_stacks", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _agree(tasks, bounds=None, **options):
    ref = solve(tasks, method="lexqp", backend="clarabel", bounds=bounds, **options)
    sol = solve(tasks, method="lexqp", backend="daqp", bounds=bounds, **options)
    scale = max(1.0, float(np.max(np.abs(ref.x))))
    np.testing.assert_allclose(sol.x, ref.x, atol=TOL * scale)
    np.testing.assert_allclose(sol.costs, ref.costs, atol=1e-6, rtol=1e-6)
    return sol, ref


def test_registered():
    assert BACKENDS["daqp"][3] == frozenset({"lexqp"})
    with pytest.raises(MethodError, match="does not implement"):
        solve(uam_like_stack(np.random.default_rng(0)), method="lexsdp", backend="daqp")


@pytest.mark.parametrize("seed", range(12))
def test_agrees_with_the_cascade_on_random_stacks(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 9))
    tasks = random_stack(rng, n, int(rng.integers(1, 5)))
    _agree(tasks, bounds=(-2.0, 2.0) if seed % 2 else None)


@pytest.mark.parametrize("seed", range(4))
def test_agrees_on_uam_like_stacks(seed):
    _agree(uam_like_stack(np.random.default_rng(seed)), bounds=(-2.0, 2.0))


@pytest.mark.parametrize("n", [10, 30])
def test_agrees_on_the_benchmark_stacks(n):
    tasks, bounds = _benchmark_stacks().synthetic_stack(n)
    _agree(tasks, bounds)


def test_rows_of_different_norms_count_as_in_the_least_squares_level():
    """x1 = 1 and 10 x1 = 30 at one level: the least-squares answer weights the second row
    100 times, x1 = 301/101; DAQP's own normalisation would give 2 (both rows alike)."""
    tasks = [
        Task.equality("two rows", [[1.0, 0.0], [10.0, 0.0]], [1.0, 30.0], priority=1),
        Task.equality("rest", np.eye(2), [0.0, 5.0], priority=2),
    ]
    sol = solve(tasks, method="lexqp", backend="daqp")
    np.testing.assert_allclose(sol.x, [301 / 101, 5.0], atol=1e-7)


@pytest.mark.parametrize("rho", [0.1, 1.0, 10.0])
def test_slack_weight_is_honoured(rho):
    """x = 1 (equality) against x <= 0 (inequality) at one level: min (x-1)^2 + rho w^2 with
    w = max(x, 0) gives x = 1 / (1 + rho)."""
    tasks = [
        Task.equality("x = 1", [1.0, 0.0], [1.0], priority=1),
        Task.inequality("x <= 0", [1.0, 0.0], [0.0], priority=1),
        Task.equality("rest", np.eye(2), np.zeros(2), priority=2),
    ]
    sol = solve(tasks, method="lexqp", backend="daqp", slack_weight=rho)
    np.testing.assert_allclose(sol.x, [1 / (1 + rho), 0.0], atol=1e-7)
    np.testing.assert_allclose(sol.level(1).slacks["x <= 0"], [1 / (1 + rho)], atol=1e-7)
    assert sol.level(1).locked_rows["x <= 0"].tolist() == [0]


@pytest.mark.parametrize("rho", [0.3, 3.0])
def test_slack_weight_agrees_with_the_cascade(rho):
    _agree(uam_like_stack(np.random.default_rng(3)), bounds=(-1.0, 1.0), slack_weight=rho)


def test_bounds_hold_at_every_level():
    tasks = [
        Task.equality("far", [[1.0, 1.0, 0.0]], [10.0], priority=1),
        Task.equality("rest", np.eye(3), np.zeros(3), priority=2),
    ]
    sol, _ = _agree(tasks, bounds=(-1.0, [2.0, 3.0, 1.0]))
    np.testing.assert_allclose(sol.x, [2.0, 3.0, 0.0], atol=1e-7)


def test_records_match_the_cascade():
    for seed in range(6):
        tasks = uam_like_stack(np.random.default_rng(seed))
        sol, ref = _agree(tasks, bounds=(-1.5, 1.5))
        for a, b in zip(sol.levels, ref.levels, strict=True):
            assert (a.dof_before, a.dof_after) == (b.dof_before, b.dof_after)
            assert a.certificate is None or a.certificate.ok
            assert set(a.residuals) == set(b.residuals)
            for name in b.kept_rows:
                np.testing.assert_array_equal(a.kept_rows[name], b.kept_rows[name])
                np.testing.assert_array_equal(a.locked_rows[name], b.locked_rows[name])
        assert "rows locked" in sol.summary()


def test_lazy_records_can_be_assigned():
    sol = solve(uam_like_stack(np.random.default_rng(0)), method="lexqp", backend="daqp")
    lv = sol.levels[0]
    lv.status = "checked"
    lv.dof_after = 3
    assert (lv.status, lv.dof_after) == ("checked", 3)
    assert sol.levels[1].status in ("solved", "analytic", "determined")


def test_a_row_of_zeros_is_reported_not_solved():
    tasks = [
        Task.equality("constant", [[0.0, 0.0], [1.0, 0.0]], [2.0, 1.0], priority=1),
        Task.equality("rest", np.eye(2), [0.0, 3.0], priority=2),
    ]
    sol = solve(tasks, method="lexqp", backend="daqp")
    np.testing.assert_allclose(sol.x, [1.0, 3.0], atol=1e-7)
    np.testing.assert_allclose(sol.residual("constant"), [-2.0, 0.0], atol=1e-7)
    only_zeros = [Task.equality("nothing", [[0.0, 0.0]], [1.0])]
    np.testing.assert_allclose(solve(only_zeros, method="lexqp", backend="daqp").x, 0.0)


def test_a_kept_workspace_gives_the_new_answer():
    daqp_.clear_cache()
    rng = np.random.default_rng(11)
    first = uam_like_stack(rng)
    solve(first, method="lexqp", backend="daqp", bounds=(-2.0, 2.0))
    assert daqp_.cache_info()["size"] == 1
    for _ in range(3):  # same structure, new numbers
        tasks = uam_like_stack(rng)
        sol, _ = _agree(tasks, bounds=(-2.0, 2.0))
        assert daqp_.cache_info()["size"] == 1
        daqp_.clear_cache()
        fresh = solve(tasks, method="lexqp", backend="daqp", bounds=(-2.0, 2.0))
        np.testing.assert_allclose(sol.x, fresh.x, atol=1e-12)


class _FakeModel:
    """A DAQP model whose exit flags come from a shared list (a model is set up per call)."""

    flags: list = []

    def __init__(self):
        self.settings = {}

    def setup(self, *args, **kwargs):
        return 1, 0.0

    def soft_weights(self, **kwargs):
        pass

    def solve(self):
        flag = _FakeModel.flags.pop(0) if _FakeModel.flags else 1
        return np.full(3, 0.123), 0.0, flag, {"iterations": 1, "solve_time": 0.0}


@pytest.mark.parametrize(
    "flag, status", [(-4, "ITERLIMIT"), (3, "LEVEL_FAILED"), (-1, "INFEASIBLE")]
)
def test_a_failed_hierarchy_falls_back_to_the_cascade_and_says_so(monkeypatch, flag, status):
    """A soft-weighted hierarchy that fails (or claims infeasibility: inequality tasks are soft,
    so it cannot be) is no answer: every level is solved by the cascade instead."""
    daqp_.clear_cache()
    monkeypatch.setattr(_FakeModel, "flags", [flag] * 3)
    monkeypatch.setattr(daqp_.daqp, "Model", _FakeModel)
    tasks = uam_like_stack(np.random.default_rng(0), n=3)
    sol = solve(tasks, method="lexqp", backend="daqp")
    ref = solve(tasks, method="lexqp", backend="clarabel")
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-9)
    assert sol.info["daqp_status"] == status
    assert all(not lv.attempts or "daqp" not in lv.attempts[0] for lv in sol.levels)


def test_a_wrong_hierarchy_point_is_not_accepted(monkeypatch):
    """DAQP claims success with a wrong point: the certificate rejects it level by level."""
    monkeypatch.setattr(_FakeModel, "flags", [1])
    monkeypatch.setattr(daqp_.daqp, "Model", _FakeModel)
    tasks = uam_like_stack(np.random.default_rng(0), n=3)
    sol = solve(tasks, method="lexqp", backend="daqp", shortcut=False)
    ref = solve(tasks, method="lexqp", backend="clarabel")
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-8)
    assert sol.info["fallback_levels"]
    assert any("not certified" in a for lv in sol.levels for a in lv.attempts)


def test_where_daqp_gives_no_answer_the_exact_try_comes_before_the_interior_point_solvers():
    """A residual of 1e30 no point in the box can reduce: DAQP's hierarchy fails, Clarabel and
    cvxpy call the level infeasible; the active set of its unconstrained optimum (the shortcut)
    solves it exactly. With DAQP that try comes after DAQP's point, before the others."""
    tasks = [
        Task.equality("far", [1.0, 0.0, 0.0], [1e30], priority=1),
        Task.equality("b", [0.0, 1.0, 0.0], [0.5], priority=2),
        Task.equality("c", [0.0, 0.0, 1.0], [-0.25], priority=3),
    ]
    sol = solve(tasks, method="lexqp", backend="daqp", bounds=(-1.0, 1.0))
    assert sol.info["daqp_status"] == "LEVEL_FAILED"
    np.testing.assert_allclose(sol.x, [1.0, 0.5, -0.25], atol=1e-12)
    assert [lv.status for lv in sol.levels] == ["analytic"] * 3
    # without the exact try: Clarabel and cvxpy fail, the linearised level and its polish not
    slow = solve(tasks, method="lexqp", bounds=(-1.0, 1.0), shortcut=False).level(1)
    assert "PrimalInfeasible" in slow.attempts[0] and "linearised" in slow.attempts[-1]
    # a first point that fails (DAQP's, say), then the exact try, before any other solver
    levels = group_levels(tasks)

    def unusable(problem):
        return np.full(problem.k, np.nan), "solved"

    def never(problem):
        raise AssertionError("the shortcut comes first")

    solvers = [("first", unusable), ("next", never)]
    box = check_bounds((-1.0, 1.0), 3)
    fallback = run_cascade(
        levels, 3, box, solvers, method="lexqp", backend="first", shortcut="fallback"
    )
    np.testing.assert_allclose(fallback.x, sol.x, atol=1e-12)
    first = fallback.level(1)
    assert first.status == "analytic" and first.attempts[0] == "first: solved, no usable point"
    assert "unconstrained optimum" in first.attempts[1]


def test_a_failed_solve_is_retried_with_a_larger_weight(monkeypatch):
    daqp_.clear_cache()
    monkeypatch.setattr(_FakeModel, "flags", [3, 2])
    monkeypatch.setattr(daqp_.daqp, "Model", _FakeModel)
    sol = solve(uam_like_stack(np.random.default_rng(0), n=3), method="lexqp", backend="daqp")
    assert sol.info["rho"] == daqp_.FALLBACK_RHO[0]
    daqp_.clear_cache()


def test_solver_options():
    tasks = uam_like_stack(np.random.default_rng(1))
    sol = solve(tasks, method="lexqp", backend="daqp", solver_options={"iter_limit": 500})
    assert sol.info["exitflag"] in (1, 2)
    with pytest.raises(MethodError, match="no setting"):
        solve(tasks, method="lexqp", backend="daqp", solver_options={"bogus": 1})


def test_backend_call_on_grouped_levels():
    tasks = uam_like_stack(np.random.default_rng(2))
    levels = group_levels(tasks)
    res = daqp_.solve_hierarchy(levels, 10, check_bounds((-2.0, 2.0), 10))
    ref = solve(tasks, method="lexqp", backend="clarabel", bounds=(-2.0, 2.0))
    np.testing.assert_allclose(res.x, ref.x, atol=TOL)
    assert res.ok and res.raw_status in ("OPTIMAL", "SOFT_OPTIMAL")


def test_uam_mission_damped_last_level_is_certified_not_daqps_raw_point():
    # At t = 2 s of the mission with the damped last task (qdd = -Kv qd), DAQP's own point
    # leaves the last level's cost at 0.0447 where its optimum is 0.0437: the certificate
    # rejects that point and the polish returns the optimum Clarabel certifies.
    from lexsdp_teach.scenarios import uam_mission
    from lexsdp_teach.state import State

    scenario = uam_mission()
    run = scenario.run(duration=2.05, backend="daqp", progress=False)
    k = int(np.argmin(np.abs(run.t_steps - 2.0)))
    table = {task.name: run.priorities[task.name][k] for task in scenario.tasks}
    scenario.manager.mode = (
        "manipulation" if table["ee_pose"] < table["platform_pose"] else "navigation"
    )
    for name, columns in scenario.manager.columns().items():
        scenario.task(name).columns = columns
    state = State(scenario.robot, run.q[k], run.qd[k])
    tasks = [
        task.build(state, run.t[k], priority=int(table[task.name]), dt=scenario.dt)
        for task in scenario.tasks
        if table[task.name] is not None and np.isfinite(table[task.name])
    ]
    n = tasks[0].n
    raw = daqp_.solve_hierarchy(group_levels(tasks), n, check_bounds(scenario.bounds, n))
    last = [t for t in tasks if t.priority == max(t.priority for t in tasks)]
    raw_cost = sum(float(np.sum((t.J @ raw.x - t.rhs) ** 2)) for t in last)

    sol, ref = _agree(tasks, bounds=scenario.bounds)
    assert ref.costs[-1] == pytest.approx(0.0437, abs=5e-5)
    assert sol.costs[-1] == pytest.approx(ref.costs[-1], rel=1e-9)
    assert raw_cost > ref.costs[-1] * (1 + 1e-3)  # what was reported: 0.0446 against 0.0437
    assert sol.levels[-1].certificate.ok
    assert "polished" in sol.levels[-1].attempts[-1]
    # the run itself: the same trajectory as the default backend's
    default = uam_mission().run(duration=2.05, progress=False)
    np.testing.assert_allclose(run.q, default.q, atol=1e-9)


_HEAVY_AND_LIGHT_ROWS = """
import lexsdp_teach as lt
from lexsdp_teach import Task

inf = float("inf")
tasks = [
    Task.inequality("in1.0", [[1.9450864610016536, -0.07870451699539018]], [-2.2407905097321286],
                    priority=1),
    Task.equality("eq1.1", [[0.0, 0.0]], [0.744237992298394], priority=1),
    Task.inequality("in2.0", [[0.24033062066661165, -1.8005156015803307]], [inf], priority=2),
    Task.inequality("in3.0", [[0.0, 0.0], [-0.28993665739885766, 1.4348195109903747]],
                    [-0.13171739898708368, -0.2039773304320785], priority=3),
    Task.equality("eq4.0", [[-907335.7403495872, 91034.90779173897],
                            [1.2374240901726984e-07, -7.734762791759234e-07]],
                  [-526549.3050978703, 8.318961927538838e-08], priority=4),
    Task.inequality("in4.1", [[-0.6133599354565042, -0.5036799061366605],
                              [0.6133599354565042, 0.5036799061366605]], [-1.0, -1.0],
                    priority=4),
]
for _ in range(50):
    try:
        lt.solve(tasks, method="lexqp", backend="daqp", bounds=(-2.0, 2.0))
    except lt.LexError:
        pass  # level 4 is not determined to 1e-6 in double precision: an error is allowed
print("done")
"""


def test_rows_of_norm_1e6_do_not_crash_the_process():
    # A row's reciprocal soft weight is rho_0 / |c|^2, here 1e-19, on which DAQP 0.11 writes
    # outside its arrays and the process aborts within a few solves; the backend keeps the
    # weights above SOFT_WEIGHT_FLOOR. In a subprocess, so that a crash fails this test only.
    import subprocess
    import sys

    run = subprocess.run(
        [sys.executable, "-c", _HEAVY_AND_LIGHT_ROWS], capture_output=True, text=True, timeout=120
    )
    assert run.returncode == 0 and "done" in run.stdout, run.stderr[-2000:]
