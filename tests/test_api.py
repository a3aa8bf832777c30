import numpy as np
import pytest

import lexsdp_teach.backends as backends
from lexsdp_teach import (
    BackendNotAvailableError,
    InfeasibleError,
    MethodError,
    SolverError,
    StackError,
    Task,
    TaskError,
    available_backends,
    solve,
)
from lexsdp_teach.backends import BackendResult

STACK = [
    Task.inequality("limit", [1.0, 0.0], [1.0], priority=1),
    Task.equality("track", [1.0, 1.0], [3.0], priority=2),
    Task.equality("rest", np.eye(2), np.zeros(2), priority=3),
]


def test_unknown_method_and_backend():
    with pytest.raises(MethodError, match="unknown method 'qp'.*choose one of"):
        solve(STACK, method="qp")
    with pytest.raises(MethodError, match="unknown backend 'gurobi'"):
        solve(STACK, method="lexqp", backend="gurobi")
    with pytest.raises(MethodError, match="does not implement method 'lexqp'.*clarabel"):
        solve(STACK, method="lexqp", backend="sdpa")
    with pytest.raises(MethodError, match="takes no backend"):
        solve(STACK[1:], method="ls", backend="clarabel")


def test_unknown_option_lists_the_valid_ones():
    with pytest.raises(MethodError, match="takes no option 'weight_ratio'.*slack_weight"):
        solve(STACK, method="lexqp", weight_ratio=10)
    with pytest.raises(MethodError, match="single_cone"):
        solve(STACK, method="lexqp", single_cone=True)


@pytest.mark.parametrize("option", [{"slack_weight": 0.0}, {"slack_weight": np.nan}, {"tol": -1.0}])
def test_bad_option_values(option):
    with pytest.raises(MethodError):
        solve(STACK, method="lexqp", **option)


def test_ls_rejects_inequalities_naming_task_and_level():
    with pytest.raises(MethodError, match="lexqp") as err:
        solve(STACK, method="ls")
    assert err.value.task == "limit" and err.value.level == 1


def test_ls_rejects_bounds():
    with pytest.raises(MethodError, match="bounds"):
        solve(STACK[1:], method="ls", bounds=(-1, 1))


def test_bad_input_reaches_the_user_as_clear_errors():
    with pytest.raises(StackError, match="empty"):
        solve([], method="lexqp")
    with pytest.raises(TaskError, match="NaN"):
        solve([Task.equality("bad", [np.nan, 1.0], [0.0])])
    with pytest.raises(StackError, match="columns"):
        solve([STACK[0], Task.equality("3 columns", np.ones((1, 3)), [0.0], priority=2)])
    with pytest.raises(StackError, match="two tasks are named"):
        solve([STACK[1], STACK[1].with_priority(3)])


@pytest.mark.parametrize("method", ["wqp", "lexqp", "lexsdp"])
def test_infeasible_bounds(method):
    with pytest.raises(InfeasibleError, match="lower\\[0\\]"):
        solve(STACK, method=method, bounds=([2.0, 0.0], [1.0, 1.0]))


@pytest.mark.parametrize("backend", ["clarabel", "cvxpy"])
def test_wqp_with_conflicting_hard_inequalities_is_infeasible(backend):
    tasks = [
        Task.inequality("x <= -1", [1.0], [-1.0], priority=1),
        Task.inequality("x >= 1", [-1.0], [-1.0], priority=2),
        Task.equality("x = 0", [1.0], [0.0], priority=3),
    ]
    with pytest.raises(InfeasibleError, match="weighted QP is infeasible"):
        solve(tasks, method="wqp", backend=backend)
    # the strict hierarchy resolves the same conflict with slacks
    sol = solve(tasks, method="lexqp", backend=backend)
    assert sol.x[0] == pytest.approx(-1.0, abs=1e-8)
    assert sol.level(2).slacks["x >= 1"][0] == pytest.approx(2.0, abs=1e-8)


def test_solver_failure_names_the_level_and_status(monkeypatch):
    from lexsdp_teach.backends import clarabel_, cvxpy_

    def broken(qp, **kw):
        return BackendResult(y=None, status="failed", raw_status="MaxIterations")

    monkeypatch.setattr(clarabel_, "solve_qp", broken)
    monkeypatch.setattr(cvxpy_, "solve_qp", broken)  # the fallback fails too
    with pytest.raises(SolverError, match="MaxIterations") as err:
        solve(STACK, method="lexqp", backend="clarabel", shortcut=False)
    assert err.value.level == 1 and "MaxIterations" in err.value.status
    assert "limit" in str(err.value)  # the level's task
    assert err.value.problem is not None and "another backend" in str(err.value)


def test_solver_returning_nan_is_an_error(monkeypatch):
    from lexsdp_teach.backends import clarabel_, cvxpy_

    def nan(qp, **kw):
        return BackendResult(y=np.full(qp.n_y, np.nan), status="solved", raw_status="Solved")

    monkeypatch.setattr(clarabel_, "solve_qp", nan)
    monkeypatch.setattr(cvxpy_, "solve_qp", nan)
    with pytest.raises(SolverError):
        solve(STACK, method="lexqp", shortcut=False)


def test_a_failing_backend_is_replaced_and_the_result_says_so(monkeypatch):
    from lexsdp_teach.backends import clarabel_

    good = solve(STACK, method="lexqp", shortcut=False)
    monkeypatch.setattr(
        clarabel_,
        "solve_qp",
        lambda qp, **kw: BackendResult(y=None, status="infeasible", raw_status="PrimalInfeasible"),
    )
    sol = solve(STACK, method="lexqp", shortcut=False)
    np.testing.assert_allclose(sol.x, good.x, atol=1e-8)
    assert sol.info["fallback_levels"] == [1, 2, 3]
    assert sol.level(1).attempts[0].startswith("clarabel (lexqp): PrimalInfeasible")
    assert "cvxpy" in sol.level(1).attempts[-1]


def test_missing_backend_package_names_the_extra(monkeypatch):
    real = backends.importlib.import_module

    def fake(name, *a, **k):
        if name.endswith("sdpa_"):
            raise ImportError("No module named 'sdpap'")
        return real(name, *a, **k)

    monkeypatch.setattr(backends.importlib, "import_module", fake)
    with pytest.raises(BackendNotAvailableError, match=r"pip install 'lexsdp_teach\[sdpa\]'"):
        solve(STACK, method="lexsdp", backend="sdpa")


def test_available_backends_lists_installed_ones():
    avail = available_backends()
    assert avail["clarabel"] and avail["cvxpy"]
    assert set(avail) >= {"clarabel", "cvxpy", "sdpa"}


def test_solve_qp_and_sdp_directly():
    from lexsdp_teach import build_level_qp, build_level_sdp, solve_qp, solve_sdp

    sol = solve(STACK, method="lexqp", keep_problems=True, eliminate=False)
    problem = sol.level(2).problem
    qp = build_level_qp(problem)
    qp_res = solve_qp(qp)
    sdp_res = solve_sdp(build_level_sdp(problem), backend="cvxpy")
    assert qp_res.ok and sdp_res.ok
    # the level's optimum set is a segment: compare the costs (gamma is the last SDP unknown)
    assert qp.objective(qp_res.y) == pytest.approx(sdp_res.y[-1], abs=1e-6)
    with pytest.raises(MethodError):
        solve_qp(build_level_qp(problem), backend="sdpa")


@pytest.mark.parametrize("tasks", [None, STACK[0], 3, "task"])
def test_solve_wants_a_list_of_tasks(tasks):
    with pytest.raises(StackError, match="list"):
        solve(tasks)


@pytest.mark.parametrize(
    "option", [{"sv_cutoff": np.nan}, {"sv_cutoff": -1.0}, {"damping": np.nan}, {"damping": "x"}]
)
def test_bad_ls_options(option):
    with pytest.raises(MethodError):
        solve(STACK[1:], method="ls", **option)


@pytest.mark.parametrize(
    "option", [{"tol": np.nan}, {"slack_weight": -1.0}, {"solver_options": "fast"}]
)
def test_bad_cascade_options(option):
    with pytest.raises(MethodError):
        solve(STACK, method="lexqp", **option)


@pytest.mark.parametrize(
    "method, backend",
    [
        ("lexqp", "clarabel"),
        ("lexqp", "cvxpy"),
        ("lexsdp", "clarabel"),
        ("lexsdp", "cvxpy"),
        ("lexsdp", "sdpa"),
        ("lexqp", "daqp"),
        ("wqp", "clarabel"),
        ("wqp", "cvxpy"),
    ],
)
def test_unknown_solver_options_are_named_on_every_backend(method, backend):
    if not available_backends()[backend]:
        pytest.skip(f"{backend} not installed")
    with pytest.raises(MethodError, match="bogus_setting"):
        solve(STACK, method=method, backend=backend, solver_options={"bogus_setting": 1})


def test_tiny_weights_warn():
    tasks = [Task.equality(f"t{p}", [1.0, float(p)], [1.0], priority=p) for p in range(1, 8)]
    with pytest.warns(UserWarning, match="below"):
        solve(tasks, method="wqp", weight_ratio=100.0)


def test_a_kept_stack_takes_new_bounds_with_tasks_of_another_size():
    from lexsdp_teach import Stack

    def tasks(n):
        return [Task.equality("track", np.ones((1, n)), [1.0], priority=1)]

    stack = Stack(bounds=(-np.ones(3), np.ones(3)))
    stack.solve(tasks(3))
    # the new bounds come with the new tasks: they were checked against the old ones' size
    sol = stack.solve(tasks(4), bounds=(-np.ones(4), np.ones(4)))
    np.testing.assert_allclose(sol.x, np.full(4, 0.25))
    with pytest.raises(StackError, match="3 entries but the tasks have 5 columns"):
        Stack(bounds=(-np.ones(3), np.ones(3))).solve(tasks(5))


def test_a_kept_stack_gives_what_solve_gives_step_after_step():
    from lexsdp_teach import Stack

    rng = np.random.default_rng(4)
    stack = Stack(method="lexqp", bounds=(-2.0, 2.0))
    for _ in range(3):
        tasks = [
            Task.inequality("limit", rng.normal(size=(2, 3)), rng.normal(size=2), priority=1),
            Task.equality("track", rng.normal(size=(2, 3)), rng.normal(size=2), priority=2),
            Task.equality("rest", np.eye(3), np.zeros(3), priority=3),
        ]
        kept = stack.solve(tasks)
        once = solve(tasks, method="lexqp", bounds=(-2.0, 2.0))
        np.testing.assert_allclose(kept.x, once.x, atol=1e-12)
        np.testing.assert_allclose(kept.costs, once.costs, atol=1e-12)
    stack.update("track", rhs=[1.0, -1.0])
    tasks[1] = Task.equality("track", tasks[1].J, [1.0, -1.0], priority=2)
    np.testing.assert_allclose(stack.solve().x, solve(tasks, bounds=(-2.0, 2.0)).x, atol=1e-12)
    swapped = [t.with_priority(4 - t.priority) for t in tasks]  # another structure
    np.testing.assert_allclose(
        stack.solve(swapped).x, solve(swapped, bounds=(-2.0, 2.0)).x, atol=1e-12
    )
    with pytest.raises(TaskError, match="shapes"):
        stack.update("track", rhs=[1.0])
    with pytest.raises(StackError, match="no task"):
        stack.update("nope", rhs=[1.0])
    with pytest.raises(StackError, match="no tasks yet"):
        Stack().solve()
