"""Acceleration-domain CLIK (thesis 2.5): gains, error dynamics, (61), (63)-(66)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from lexsdp_teach.clik import (
    error_response,
    error_state_matrix,
    gains_from_poles,
    integrate,
    jacobian_dot_fd,
    poles_from_gains,
    reference_acceleration,
    task_acceleration_fd,
    velocity_fd,
    velocity_reference,
)
from lexsdp_teach.errors import TaskError
from lexsdp_teach.robots import PlanarArm

poles = st.floats(0.05, 20.0)


@given(l1=poles, l2=poles)
@settings(max_examples=40, deadline=None)
def test_state_matrix_has_eigenvalues_minus_poles(l1, l2):
    k_d, k_p = gains_from_poles(l1, l2)
    assert k_d == pytest.approx(l1 + l2) and k_p == pytest.approx(l1 * l2)
    eigenvalues = np.sort(np.linalg.eigvals(error_state_matrix(l1, l2)).real)
    np.testing.assert_allclose(eigenvalues, np.sort([-l1, -l2]), rtol=1e-6, atol=1e-6)
    back = poles_from_gains(k_d, k_p)
    np.testing.assert_allclose(np.sort(np.real(back)), np.sort([l1, l2]), rtol=1e-6, atol=1e-6)


def test_per_coordinate_gains_are_diagonal_matrices():
    k_d, k_p = gains_from_poles([1.0, 5.5], [7.0, 5.5])
    np.testing.assert_allclose(k_d, np.diag([8.0, 11.0]))
    np.testing.assert_allclose(k_p, np.diag([7.0, 30.25]))
    matrix = error_state_matrix([1.0, 5.5], [7.0, 5.5])
    assert matrix.shape == (4, 4)
    np.testing.assert_allclose(
        np.sort(np.linalg.eigvals(matrix).real), [-7.0, -5.5, -5.5, -1.0], atol=1e-6
    )
    l1, l2 = poles_from_gains(np.diag([8.0, 11.0]), np.diag([3.0, 30.25]))
    np.testing.assert_allclose(l1 * l2, [3.0, 30.25])
    np.testing.assert_allclose(l1 + l2, [8.0, 11.0])


def test_complex_poles_when_underdamped():
    l1, l2 = poles_from_gains(1.0, 4.0)
    assert np.iscomplex(l1) and l1 * l2 == pytest.approx(4.0)


@pytest.mark.parametrize("l1, l2", [(0.0, 1.0), (-1.0, 2.0), (1.0, np.nan), ([1.0, -2.0], 3.0)])
def test_non_positive_poles_raise(l1, l2):
    with pytest.raises(TaskError, match="positive"):
        gains_from_poles(l1, l2)


@pytest.mark.parametrize("l1, l2", [(0.7, 3.0), (2.5, 2.5), (2.5, 2.5 + 1e-9), (10.0, 10.0)])
def test_error_response_matches_numerical_simulation(l1, l2):
    k_d, k_p = gains_from_poles(l1, l2)
    e0, ed0 = np.array([0.4, -1.0]), np.array([-0.3, 2.0])
    times = np.linspace(0.0, 3.0, 31)

    def dynamics(_, state):
        e, e_dot = state[:2], state[2:]
        return np.concatenate([e_dot, -k_d * e_dot - k_p * e])

    solution = solve_ivp(
        dynamics, (0, 3.0), np.concatenate([e0, ed0]), t_eval=times, rtol=1e-10, atol=1e-12
    )
    error, rate = error_response(e0, ed0, l1, l2, times, return_rate=True)
    assert error.shape == (31, 2)
    np.testing.assert_allclose(error, solution.y[:2].T, atol=1e-7)
    np.testing.assert_allclose(rate, solution.y[2:].T, atol=1e-7)


def test_error_response_scalar_and_initial_values():
    assert error_response(1.0, 0.0, 1.0, 2.0, 0.0) == pytest.approx(1.0)
    _, rate = error_response(1.0, -0.5, 1.0, 2.0, 0.0, return_rate=True)
    assert rate == pytest.approx(-0.5)
    assert abs(error_response(1.0, 0.0, 1.0, 2.0, 30.0)) < 1e-12


def test_reference_acceleration_imposes_error_dynamics():
    arm = PlanarArm([0.5, 0.433, 0.35, 0.22])
    rng = np.random.default_rng(7)
    q, qd = rng.uniform(-1, 1, 4), rng.normal(size=4)
    jac, jac_dot = arm.planar_jacobian(q)[:2], arm.planar_jacobian_dot(q, qd)[:2]
    sigma = arm.position(q)[:2]
    sigma_d, sigma_d_dot, sigma_d_ddot = np.array([1.0, 0.2]), np.array([0.1, -0.2]), np.zeros(2)
    k_d, k_p = gains_from_poles([1.0, 5.5], [7.0, 5.5])
    rhs = reference_acceleration(
        jac, jac_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, k_d, k_p
    )
    qdd = np.linalg.lstsq(jac, rhs, rcond=None)[0]
    e, e_dot = sigma_d - sigma, sigma_d_dot - jac @ qd
    e_ddot = sigma_d_ddot - (jac_dot @ qd + jac @ qdd)
    np.testing.assert_allclose(e_ddot + k_d @ e_dot + k_p @ e, 0.0, atol=1e-12)
    # Gains given as per-coordinate vectors mean the same diagonal matrices.
    same = reference_acceleration(
        jac, jac_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, [8.0, 11.0], [7.0, 30.25]
    )
    np.testing.assert_allclose(same, rhs)
    with pytest.raises(TaskError, match="K_D"):
        reference_acceleration(
            jac, jac_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, np.ones(3), 1.0
        )
    with pytest.raises(TaskError, match="q_dot"):
        reference_acceleration(
            jac, jac_dot, qd[:3], sigma, sigma_d, sigma_d_dot, sigma_d_ddot, 1.0, 1.0
        )


def test_velocity_reference():
    np.testing.assert_allclose(
        velocity_reference([1.0, 0.0], [2.0, 1.0], [0.5, 0.0], 2.0), [2.5, 2.0]
    )


def test_integrate_reproduces_63_and_constant_acceleration_exactly():
    q, qd, qdd, dt = np.array([0.1, -0.2]), np.array([0.3, 0.0]), np.array([-1.0, 2.0]), 0.1
    q_next, qd_next = integrate(q, qd, qdd, dt)
    np.testing.assert_allclose(qd_next, qd + qdd * dt)
    np.testing.assert_allclose(q_next, q + qd * dt + qdd * dt**2 / 2)
    state_q, state_qd = q, qd
    for _ in range(50):
        state_q, state_qd = integrate(state_q, state_qd, qdd, dt)
    total = 50 * dt
    np.testing.assert_allclose(state_q, q + qd * total + qdd * total**2 / 2, atol=1e-12)
    np.testing.assert_allclose(state_qd, qd + qdd * total, atol=1e-12)


@pytest.mark.parametrize("dt", [0.0, -0.1, np.nan, np.inf])
def test_non_positive_time_step_raises(dt):
    with pytest.raises(TaskError, match="positive"):
        integrate([0.0], [0.0], [0.0], dt)
    with pytest.raises(TaskError, match="positive"):
        velocity_fd([0.0], [0.0], dt)


def test_finite_difference_approximations_64_to_66():
    arm = PlanarArm([0.5, 0.433, 0.35, 0.22])
    q, qd, dt = np.array([0.2, 0.5, 0.4, -0.3]), np.array([0.3, -0.2, 0.1, 0.4]), 1e-4
    q_prev = q - qd * dt
    np.testing.assert_allclose(velocity_fd(q, q_prev, dt), qd)
    jac_dot = jacobian_dot_fd(arm.jacobian(q), arm.jacobian(q_prev), dt)
    np.testing.assert_allclose(jac_dot, arm.jacobian_dot(q, qd), atol=1e-3)
    np.testing.assert_allclose(task_acceleration_fd([1.0, 2.0], [0.5, 2.5], 0.5), [1.0, -1.0])
    with pytest.raises(TaskError, match="shape"):
        jacobian_dot_fd(np.zeros((2, 3)), np.zeros((2, 4)), 0.1)
