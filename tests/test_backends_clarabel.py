import importlib.util
from pathlib import Path

import numpy as np
import pytest
from reference_problems import random_stack, uam_like_stack

from lexsdp_teach import QPData, build_level_qp, build_level_sdp, qp_to_sdp, solve
from lexsdp_teach.backends import clarabel_

TOL = 1e-6


def _qp(L, m, C=None, d=None, E=None, g=None):
    L = np.atleast_2d(np.asarray(L, float))
    ny = L.shape[1]
    empty = np.zeros((0, ny))
    return QPData(
        L=L,
        m=np.asarray(m, float),
        C=empty if C is None else np.atleast_2d(np.asarray(C, float)),
        d=np.zeros(0) if d is None else np.asarray(d, float),
        E=empty if E is None else np.atleast_2d(np.asarray(E, float)),
        g=np.zeros(0) if g is None else np.asarray(g, float),
        n_x=ny,
    )


def _level_problems(seed=0, n=10):
    sol = solve(
        uam_like_stack(np.random.default_rng(seed), n=n),
        method="lexqp",
        bounds=(-1.5, 1.5),
        keep_problems=True,
    )
    return [lv.problem for lv in sol.levels if lv.problem is not None]


def test_qp_answer_and_status():
    # min (y0 - 2)^2 + (y1 - 1)^2  s.t. y0 + y1 <= 2, y0 - y1 == 0  ->  y = (1, 1)
    res = clarabel_.solve_qp(_qp(np.eye(2), [2.0, 1.0], [[1.0, 1.0]], [2.0], [[1.0, -1.0]], [0.0]))
    assert res.status == "solved" and res.ok
    np.testing.assert_allclose(res.y, [1.0, 1.0], atol=1e-8)
    unconstrained = clarabel_.solve_qp(_qp(np.eye(2), [2.0, 1.0]))
    np.testing.assert_allclose(unconstrained.y, [2.0, 1.0], atol=1e-8)


@pytest.mark.parametrize("big", [3e4, 3e5])
def test_the_cost_is_accurate_when_the_right_hand_side_is_large(big):
    """min ||y - (big, big)||^2 s.t. y0 + y1 <= 2 big - 1: y = big - 1/2, cost 1/2. Written
    as 1/2 y'Hy + f'y the objective is the cost minus 2 big^2, and a relative tolerance on that
    lets the answer drift by 2e-4 at big = 3e5."""
    qp = _qp(np.eye(2), [big, big], [[1.0, 1.0]], [2 * big - 1.0])
    res = clarabel_.solve_qp(qp)
    np.testing.assert_allclose(res.y, [big - 0.5, big - 0.5], atol=1e-8)
    assert abs(qp.objective(res.y) - 0.5) <= 1e-8


def test_infeasible_and_stopped_early_are_mapped():
    infeasible = _qp(np.eye(2), [0.0, 0.0], [[1.0, 0.0], [-1.0, 0.0]], [-1.0, -1.0])
    res = clarabel_.solve_qp(infeasible)
    assert res.status == "infeasible" and not res.ok
    stopped = clarabel_.solve_qp(
        _qp(np.eye(2), [2.0, 1.0], [[1.0, 1.0]], [2.0]), solver_options={"max_iter": 1}
    )
    assert stopped.status == "inaccurate" and stopped.usable and not stopped.ok
    with pytest.raises(ValueError, match="no setting"):
        clarabel_.solve_qp(infeasible, solver_options={"bogus": 1})


def test_a_kept_solver_gives_the_new_answer():
    clarabel_.clear_cache()
    rng = np.random.default_rng(4)
    C = np.vstack([np.eye(3), -np.eye(3)])
    clarabel_.solve_qp(_qp(rng.normal(size=(4, 3)), rng.normal(size=4), C, np.ones(6)))
    for _ in range(5):  # same sizes and pattern, new numbers: the kept solver is updated
        L, m, d = rng.normal(size=(4, 3)), rng.normal(size=4), rng.uniform(0.1, 1.0, 6)
        qp = _qp(L, m, C, d)
        kept = clarabel_.solve_qp(qp)
        assert clarabel_.cache_info()["size"] == 1
        clarabel_.clear_cache()
        fresh = clarabel_.solve_qp(qp)  # built afresh (and kept for the next round)
        np.testing.assert_allclose(kept.y, fresh.y, atol=1e-8)
    # an infeasible problem with a kept structure is reported, and the next one solves
    bad = clarabel_.solve_qp(_qp(np.eye(3), np.zeros(3), C, -np.ones(6)))
    assert bad.status == "infeasible"
    assert clarabel_.solve_qp(_qp(np.eye(3), np.ones(3), C, np.ones(6))).status == "solved"


def test_a_new_sparsity_pattern_gets_its_own_solver():
    clarabel_.clear_cache()
    a = clarabel_.solve_qp(_qp(np.eye(2), [1.0, 1.0], [[1.0, 0.0]], [0.5]))
    b = clarabel_.solve_qp(_qp(np.eye(2), [1.0, 1.0], [[0.0, 1.0]], [0.5]))
    np.testing.assert_allclose(a.y, [0.5, 1.0], atol=1e-8)
    np.testing.assert_allclose(b.y, [1.0, 0.5], atol=1e-8)
    assert clarabel_.cache_info()["size"] == 2


def test_copies_of_a_row_are_merged_with_the_tightest_bound():
    n = 3
    rows = np.vstack([np.eye(n), -np.eye(n)] * 12)  # 72 rows, 6 distinct
    rhs = np.random.default_rng(0).uniform(0.2, 2.0, rows.shape[0])
    merged, d = clarabel_._merge_copies(rows, rhs)
    assert merged.shape == (2 * n, n)
    for row, bound in zip(merged, d, strict=True):
        same = np.all(rows == row, axis=1)
        assert bound == rhs[same].min()
    qp = _qp(np.eye(n), [5.0, -5.0, 0.3], rows, rhs)
    direct = clarabel_.solve_qp(_qp(np.eye(n), [5.0, -5.0, 0.3], merged, d))
    np.testing.assert_allclose(clarabel_.solve_qp(qp).y, direct.y, atol=1e-8)
    zeros = -0.0 * rows  # -0.0 and 0.0 entries: equal rows all the same
    assert clarabel_._merge_copies(zeros, rhs)[0].shape == (1, n)


@pytest.mark.parametrize("single_cone", [False, True])
def test_sdp_levels_match_the_qp(single_cone):
    for problem in _level_problems(1):
        qp, sdp = build_level_qp(problem), build_level_sdp(problem)
        res_qp = clarabel_.solve_qp(qp)
        res = clarabel_.solve_sdp(sdp, single_cone=single_cone)
        assert res.status in ("solved", "almost_solved")
        cost = qp.objective(res_qp.y)
        assert abs(res.y[-1] - cost) <= 1e-6 * (1 + cost)  # gamma is the level cost
        assert abs(qp.objective(res.y[:-1]) - cost) <= 1e-5 * (1 + cost)


def test_sdp_clique_merging_can_be_chosen():
    sdp = qp_to_sdp(_qp(np.eye(2), [2.0, 1.0], [[1.0, 1.0]], [2.0]))
    a = clarabel_.solve_sdp(sdp)
    b = clarabel_.solve_sdp(
        sdp, solver_options={"chordal_decomposition_merge_method": "clique_graph"}
    )
    np.testing.assert_allclose(a.y[:2], [1.5, 0.5], atol=1e-5)
    np.testing.assert_allclose(a.y, b.y, atol=1e-6)


@pytest.mark.parametrize("method", ["lexqp", "lexsdp"])
@pytest.mark.parametrize("seed", range(6))
def test_cascade_agrees_with_daqp_on_random_stacks(method, seed):
    rng = np.random.default_rng(100 + seed)
    tasks = random_stack(rng, int(rng.integers(2, 8)), int(rng.integers(1, 5)))
    a = solve(tasks, method=method, backend="clarabel", bounds=(-2.0, 2.0))
    b = solve(tasks, method="lexqp", backend="daqp", bounds=(-2.0, 2.0))
    np.testing.assert_allclose(a.x, b.x, atol=TOL)


def test_benchmark_stacks_agree():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "stacks.py"
    spec = importlib.util.spec_from_file_location("benchmark_stacks", path)
    stacks = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(stacks)
    for n in (10, 30):
        tasks, bounds = stacks.synthetic_stack(n)
        ref = solve(tasks, method="lexqp", backend="daqp", bounds=bounds).x
        for method in ("lexqp", "lexsdp"):
            for eliminate in (True, False):
                x = solve(
                    tasks, method=method, backend="clarabel", bounds=bounds, eliminate=eliminate
                ).x
                np.testing.assert_allclose(x, ref, atol=TOL)


def test_a_kept_solver_does_not_change_the_outcome_on_badly_scaled_data():
    """An updated Clarabel solver keeps the equilibration of the data it was built with; on a
    stack of rows of 1e6 and 1e-6 that once made the same solve fail in a fresh process and
    succeed after an earlier solve of the same structure. The outcome is now the same."""
    from lexsdp_teach import LexError, Task

    tasks = [
        Task.inequality(
            "in1.0",
            [
                [-0.43480494, -0.81371738, 0.84979539, 0.06429864],
                [-1.30441481, -2.44115215, 2.54938617, 0.19289592],
            ],
            [-1.77829899, -0.65265206],
            priority=1,
        ),
        Task.equality(
            "eq1.1",
            [
                [-9.59496655e05, 8.06429636e05, -2.27920620e06, 2.28142115e05],
                [-6.87497903e-07, -1.67350729e-06, 7.43230873e-08, -1.20572238e-06],
            ],
            [1.16145931e06, 2.84060698e-07],
            priority=1,
        ),
        Task.equality(
            "eq2.0",
            [
                [-1.45585339e06, 6.74332926e05, 6.06456821e05, 4.95860126e05],
                [-1.78244358e-06, -5.73224664e-07, 9.44071070e-07, -1.35129425e-06],
            ],
            [-8.96175366e05, -2.16615754e-07],
            priority=2,
        ),
        Task.inequality(
            "in3.0",
            [
                [0.1498862, 0.58284617, -1.90517962, 0.23238522],
                [-0.25550237, -0.36310003, -0.26087892, 0.17695474],
            ],
            [1.0e12, -4.46172042e-01],
            priority=3,
        ),
        Task.inequality(
            "in3.1",
            [[-0.01582895, 0.68757766, -0.95203678, -0.11710154]],
            [-1.47273828],
            priority=3,
        ),
    ]
    bounds = (np.full(4, -1e30), np.array([2.0, 1e12, 2.0, 1e12]))

    def outcomes():
        rng = np.random.default_rng(7)
        out = []
        for step in range(3):
            nudged = [
                Task(
                    t.name,
                    t.J,
                    t.rhs + 1e-3 * step * rng.normal(size=t.rhs.shape),
                    t.kind,
                    t.priority,
                )
                for t in tasks
            ]
            try:
                out.append(np.round(solve(nudged, method="lexqp", bounds=bounds).costs, 6))
            except LexError as exc:
                out.append(type(exc).__name__)
        return out

    clarabel_.clear_cache()
    first = outcomes()
    for again in (outcomes(), outcomes()):
        assert [str(v) for v in again] == [str(v) for v in first]


class PanicException(BaseException):
    """What a panic in Clarabel's Rust code raises through pyo3: not an ``Exception``."""


def test_a_panic_in_clarabel_is_a_failed_solve_and_the_cascade_goes_on(monkeypatch):
    """Clarabel's chordal decomposition panicked ("index out of bounds") on some SDP levels of
    a property search; the panic went through every ``except Exception`` to the user. Now: once
    more without the decomposition, then a failed result, and the next solver is tried."""
    tasks = uam_like_stack(np.random.default_rng(3), n=4)
    sdp = build_level_sdp(_level_problems(3, n=4)[0])
    real = clarabel_.clarabel.DefaultSolver
    calls, always = [], []

    def panicking(P, q, A, b, cones, settings):
        calls.append(settings.chordal_decomposition_enable)
        sdp_level = any(isinstance(c, clarabel_.clarabel.PSDTriangleConeT) for c in cones)
        if sdp_level and (settings.chordal_decomposition_enable or always):
            raise PanicException("index out of bounds")
        return real(P, q, A, b, cones, settings)

    monkeypatch.setattr(clarabel_.clarabel, "DefaultSolver", panicking)
    assert clarabel_.solve_sdp(sdp).ok and calls == [True, False]  # the retry answers
    always.append(True)  # from now on every SDP panics
    failed = clarabel_.solve_sdp(sdp)
    assert failed.status == "failed" and "panicked" in failed.raw_status
    sol = solve(tasks, method="lexsdp", shortcut=False)  # the level's QP answers
    ref = solve(tasks, method="lexqp", backend="daqp")
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-7)
    assert any("panicked" in a for lv in sol.levels for a in lv.attempts)

    def interrupted(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(clarabel_.clarabel, "DefaultSolver", interrupted)
    with pytest.raises(KeyboardInterrupt):  # any other BaseException goes through
        clarabel_.solve_sdp(sdp)
