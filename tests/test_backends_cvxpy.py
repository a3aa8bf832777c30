import cvxpy as cp
import numpy as np
import pytest
from reference_problems import random_stack, uam_like_stack

from lexsdp_teach import QPData, build_level_qp, build_level_sdp, solve
from lexsdp_teach.backends import cvxpy_

TOL = 1e-6


def _qp(rng, ny=3, p=4, q=6, t=1):
    return QPData(
        L=rng.normal(size=(p, ny)),
        m=rng.normal(size=p),
        C=np.vstack([np.eye(ny), -np.eye(ny)])[:q],
        d=rng.uniform(0.1, 1.0, q),
        E=rng.normal(size=(t, ny)),
        g=rng.normal(size=t) * 0.1,
        n_x=ny,
    )


def _readable(model):
    problem, var = model
    problem.solve(solver=cp.CLARABEL, **cvxpy_.TOLERANCES)
    return np.asarray(var.value)


def test_parametrised_qp_matches_the_readable_model_and_is_kept_by_shape():
    cvxpy_.clear_cache()
    rng = np.random.default_rng(0)
    for _ in range(3):  # same shape, new numbers
        qp = _qp(rng)
        res = cvxpy_.solve_qp(qp)
        assert res.status == "solved"
        np.testing.assert_allclose(res.y, _readable(cvxpy_.qp_model(qp)), atol=1e-7)
    assert cvxpy_.cache_info()["size"] == 1
    cvxpy_.solve_qp(_qp(rng, t=0))  # another shape, another model
    assert cvxpy_.cache_info()["size"] == 2


def test_parametrised_sdp_matches_the_readable_model():
    problems = solve(
        uam_like_stack(np.random.default_rng(2), n=4),
        method="lexsdp",
        bounds=(-1.0, 1.0),
        keep_problems=True,
    )
    for lv in problems.levels:
        if lv.problem is None:
            continue
        sdp = build_level_sdp(lv.problem)
        res = cvxpy_.solve_sdp(sdp)
        assert res.status in ("solved", "almost_solved")
        cost = build_level_qp(lv.problem).objective(res.y[:-1])
        readable = _readable(cvxpy_.sdp_model(sdp))
        assert abs(res.y[-1] - readable[-1]) <= 1e-6 * (1 + abs(cost))


def test_status_mapping(monkeypatch):
    rng = np.random.default_rng(1)
    infeasible = _qp(rng)
    infeasible.d[:] = -1.0  # y <= -1 and -y <= -1
    assert cvxpy_.solve_qp(infeasible).status == "infeasible"
    assert cvxpy_.solve_qp(_qp(rng)).status == "solved"  # the kept model recovers

    def broken(self, *args, **kwargs):
        raise cp.error.SolverError("boom")

    monkeypatch.setattr(cp.Problem, "solve", broken)
    res = cvxpy_.solve_qp(_qp(rng))
    assert res.status == "failed" and res.y is None and "boom" in res.raw_status


@pytest.mark.parametrize("method", ["lexqp", "lexsdp"])
@pytest.mark.parametrize("seed", range(3))
def test_cascade_agrees_with_daqp(method, seed):
    rng = np.random.default_rng(200 + seed)
    tasks = random_stack(rng, 4, 3)
    a = solve(tasks, method=method, backend="cvxpy", bounds=(-2.0, 2.0))
    b = solve(tasks, method="lexqp", backend="daqp", bounds=(-2.0, 2.0))
    np.testing.assert_allclose(a.x, b.x, atol=TOL)


def test_uam_like_stack_through_cvxpy_twice():
    """A second step with new numbers and the same level shapes compiles nothing new."""
    from lexsdp_teach import Task

    cvxpy_.clear_cache()
    rng = np.random.default_rng(5)
    tasks = uam_like_stack(rng)
    first = solve(tasks, method="lexqp", backend="cvxpy", bounds=(-2.0, 2.0))
    size = cvxpy_.cache_info()["size"]
    nudged = [
        Task(t.name, t.J, t.rhs + 1e-3 * rng.normal(size=t.rows), t.kind, t.priority) for t in tasks
    ]
    second = solve(nudged, method="lexqp", backend="cvxpy", bounds=(-2.0, 2.0))
    ref = solve(nudged, method="lexqp", backend="daqp", bounds=(-2.0, 2.0))
    np.testing.assert_allclose(second.x, ref.x, atol=TOL)
    assert not np.allclose(first.x, second.x, atol=1e-6)
    assert cvxpy_.cache_info()["size"] == size
