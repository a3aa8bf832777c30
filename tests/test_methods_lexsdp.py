"""The lexicographic SDP agrees with the lexicographic QP on every backend."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_problems import random_stack, slack_example, uam_like_stack

from lexsdp_teach import available_backends, solve

SDP_VARIANTS = [
    ("clarabel", {}),
    ("clarabel", {"single_cone": True}),
    ("clarabel", {"eliminate": False}),
    ("cvxpy", {}),
]
if available_backends()["sdpa"]:
    SDP_VARIANTS.append(("sdpa", {}))


@pytest.mark.parametrize("backend, options", SDP_VARIANTS)
def test_slack_example(backend, options):
    sol = solve(slack_example(1), method="lexsdp", backend=backend, **options)
    assert sol.x[0] == pytest.approx(3.0, abs=1e-7)
    half = solve(slack_example(2), method="lexsdp", backend=backend, slack_weight=0.5, **options)
    assert half.x[0] == pytest.approx(2.8, abs=1e-7)


@pytest.mark.parametrize("backend, options", SDP_VARIANTS)
def test_uam_like_stack_agrees_with_lexqp(backend, options):
    rng = np.random.default_rng(11)
    for _ in range(3):
        tasks = uam_like_stack(rng)
        ref = solve(tasks, method="lexqp", bounds=(-2.0, 2.0))
        sol = solve(tasks, method="lexsdp", backend=backend, bounds=(-2.0, 2.0), **options)
        np.testing.assert_allclose(sol.x, ref.x, atol=1e-6)
        np.testing.assert_allclose(sol.costs, ref.costs, atol=1e-6, rtol=1e-6)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), n=st.integers(1, 6), levels=st.integers(1, 4))
def test_random_stacks_agree(seed, n, levels):
    rng = np.random.default_rng(seed)
    tasks = random_stack(rng, n, levels)
    ref = solve(tasks, method="lexqp")
    sol = solve(tasks, method="lexsdp")
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-6)
    np.testing.assert_allclose(sol.costs, ref.costs, atol=1e-6, rtol=1e-6)


def test_polish_is_what_makes_the_epigraph_accurate():
    """Without polishing, the epigraph SDP recovers x only to about sqrt(solver tolerance)."""
    rng = np.random.default_rng(5)
    tasks = uam_like_stack(rng)
    ref = solve(tasks, method="lexqp", bounds=(-2.0, 2.0))
    loose = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8}
    raw = solve(tasks, method="lexsdp", bounds=(-2.0, 2.0), polish=False, solver_options=loose)
    polished = solve(tasks, method="lexsdp", bounds=(-2.0, 2.0), solver_options=loose)
    assert np.max(np.abs(raw.x - ref.x)) > 1e-7
    assert np.max(np.abs(polished.x - ref.x)) < 1e-8
