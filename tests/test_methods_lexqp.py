"""The lexicographic QP and the cascade it runs in (methods/lexqp.py, methods/cascade.py)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_problems import random_stack, slack_example

from lexsdp_teach import build_level_qp, solve
from lexsdp_teach.backends import clarabel_


@pytest.mark.parametrize("backend", ["clarabel", "cvxpy"])
def test_slack_example_variant_1_thesis_answer(backend):
    """Appendix A.1: x* = [x, w1, w2] = [3, 2, 0] (thesis text under (114))."""
    sol = solve(slack_example(1), method="lexqp", backend=backend)
    assert sol.x[0] == pytest.approx(3.0, abs=1e-8)
    lv = sol.level(2)
    assert lv.slacks["-x + 5 <= 0"][0] == pytest.approx(2.0, abs=1e-8)
    assert lv.slacks["x - 3.5 <= 0"][0] == pytest.approx(0.0, abs=1e-8)
    assert lv.locked_rows["-x + 5 <= 0"].tolist() == [0]
    assert lv.kept_rows["x - 3.5 <= 0"].tolist() == [0]


def test_slack_example_variant_2_both_weightings():
    r"""Variant 2 (x <= 0 instead of x <= 3.5): the thesis reports x* = [2.8, 2.2, 2.8].

    That answer is the optimum of (113) with H = diag(2 * 0.5^2, 1, 1): the 1/2 in front of
    x^T H x halves the slack term against the equality term, i.e. slack_weight = 0.5. The cost
    printed in (112), ||0.5 x - 2||^2 + ||w||^2 (slack_weight = 1), gives x = 8/3 instead.
    """
    half = solve(slack_example(2), method="lexqp", slack_weight=0.5)
    assert half.x[0] == pytest.approx(2.8, abs=1e-8)
    assert half.level(2).slacks["-x + 5 <= 0"][0] == pytest.approx(2.2, abs=1e-8)
    assert half.level(2).slacks["x <= 0"][0] == pytest.approx(2.8, abs=1e-8)
    full = solve(slack_example(2), method="lexqp")
    assert full.x[0] == pytest.approx(8.0 / 3.0, abs=1e-8)


def test_slack_example_printed_qp_needs_sign_fixes():
    """(113)-(114) as printed (f = +2, b = [-3, 5, -3.5]) encode another problem; with the
    signs fixed (f = -2, b = [3, -5, 3.5]) the QP gives the thesis's answer [3, 2, 0]."""
    from lexsdp_teach import QPData

    H = np.diag([2 * 0.5**2, 1.0, 1.0])
    A = np.array([[1.0, 0, 0], [-1, -1, 0], [1, 0, -1]])

    def qp_of(f, b):
        L = np.linalg.cholesky(H / 2).T  # (1/2) y^T H y = ||L y||^2
        m = np.linalg.solve(L.T, -np.asarray(f) / 2)
        return QPData(
            L=L, m=m, C=A, d=np.asarray(b, float), E=np.zeros((0, 3)), g=np.zeros(0), n_x=1
        )

    fixed = clarabel_.solve_qp(qp_of([-2.0, 0, 0], [3.0, -5.0, 3.5]))
    np.testing.assert_allclose(fixed.y, [3.0, 2.0, 0.0], atol=1e-6)
    printed = clarabel_.solve_qp(qp_of([2.0, 0, 0], [-3.0, 5.0, -3.5]))
    assert printed.y is None or not np.allclose(printed.y, [3.0, 2.0, 0.0], atol=1e-3)


def test_build_level_qp_matrices():
    sol = solve(slack_example(1), method="lexqp", keep_problems=True, eliminate=False)
    qp = build_level_qp(sol.level(2).problem)
    # y = [x, w1, w2]; H = 2 blkdiag(A^T A, I); f = [-2 A^T b, 0]
    np.testing.assert_allclose(qp.H, np.diag([0.5, 2.0, 2.0]))
    np.testing.assert_allclose(qp.f, [-2.0, 0.0, 0.0])
    np.testing.assert_allclose(qp.C, [[-1, -1, 0], [1, 0, -1], [1, 0, 0]])
    np.testing.assert_allclose(qp.d, [-5.0, 3.5, 3.0])
    y = np.array([3.0, 2.0, 0.0])
    assert qp.objective(y) == pytest.approx(0.5 * y @ qp.H @ y + qp.f @ y + qp.m @ qp.m)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), n=st.integers(2, 6), levels=st.integers(1, 4))
def test_clarabel_and_cvxpy_backends_agree(seed, n, levels):
    rng = np.random.default_rng(seed)
    tasks = random_stack(rng, n, levels)
    a = solve(tasks, method="lexqp", backend="clarabel")
    b = solve(tasks, method="lexqp", backend="cvxpy")
    np.testing.assert_allclose(a.x, b.x, atol=1e-6)
    np.testing.assert_allclose(a.costs, b.costs, atol=1e-6, rtol=1e-6)
