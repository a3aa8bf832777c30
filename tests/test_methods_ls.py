"""The null-space projection hierarchy (methods/ls.py)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_problems import random_stack

from lexsdp_teach import Task, solve
from lexsdp_teach.linalg import pinv


def test_two_levels_match_equation_29():
    rng = np.random.default_rng(1)
    J1, J2 = rng.normal(size=(2, 4)), rng.normal(size=(1, 4))
    s1, s2 = rng.normal(size=2), rng.normal(size=1)
    P1 = np.eye(4) - np.linalg.pinv(J1) @ J1
    expected = np.linalg.pinv(J1) @ s1 + P1 @ np.linalg.pinv(J2 @ P1) @ (
        s2 - J2 @ np.linalg.pinv(J1) @ s1
    )  # (29)
    sol = solve(
        [Task.equality("1", J1, s1, priority=1), Task.equality("2", J2, s2, priority=2)],
        method="ls",
    )
    np.testing.assert_allclose(sol.x, expected, atol=1e-12)
    np.testing.assert_allclose(
        sol.info["projector"], P1 - np.linalg.pinv(J2 @ P1) @ J2 @ P1, atol=1e-12
    )


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), n=st.integers(1, 7), levels=st.integers(1, 4))
def test_ls_equals_lexqp_on_equality_stacks(seed, n, levels):
    rng = np.random.default_rng(seed)
    tasks = random_stack(rng, n, levels, inequalities=False)
    ls = solve(tasks, method="ls")
    qp = solve(tasks, method="lexqp")
    np.testing.assert_allclose(ls.x, qp.x, atol=1e-6)
    np.testing.assert_allclose(ls.costs, qp.costs, atol=1e-6, rtol=1e-6)


def test_ls_is_minimum_norm_among_lexicographic_optima():
    rng = np.random.default_rng(2)
    tasks = random_stack(rng, 6, 2, inequalities=False, regularise=False)
    ls = solve(tasks, method="ls")
    with_rest = solve(
        tasks + [Task.equality("rest", np.eye(6), np.zeros(6), priority=99)], method="lexqp"
    )
    np.testing.assert_allclose(ls.x, with_rest.x, atol=1e-7)


def test_absolute_cutoff_ignores_a_used_up_direction():
    """Two levels asking the same direction: the second projected Jacobian is round-off."""
    J = np.array([[1.0, 1.0, 0.0]])
    tasks = [
        Task.equality("a", J, [1.0], priority=1),
        Task.equality("b", J * (1 + 1e-15), [2.0], priority=2),
    ]
    sol = solve(tasks, method="ls")
    assert np.max(np.abs(sol.x)) < 1.0  # x = [0.5, 0.5, 0]
    # A relative cutoff would invert the round-off singular value (about 1e-16):
    A = tasks[1].J @ (np.eye(3) - np.linalg.pinv(J) @ J)
    assert np.max(np.abs(np.linalg.pinv(A, rcond=1e-3) @ [1.0])) > 1e6 or np.allclose(A, 0)


def test_damping_bounds_the_answer_near_a_singularity():
    eps = 1e-6
    J = np.array([[1.0, 0.0], [0.0, eps]])
    tasks = [Task.equality("near singular", J, [0.0, 1.0])]
    plain = solve(tasks, method="ls")
    damped = solve(tasks, method="ls", damping=0.1)
    assert np.max(np.abs(plain.x)) == pytest.approx(1 / eps)
    assert np.max(np.abs(damped.x)) < 1e-3
    np.testing.assert_allclose(pinv(J, damping=0.1) @ [0.0, 1.0], damped.x)


def test_bad_options():
    from lexsdp_teach import MethodError

    with pytest.raises(MethodError):
        solve([Task.equality("a", [1.0], [0.0])], method="ls", damping=-1.0)
