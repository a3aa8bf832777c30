"""Tests of the notebook 07 checkers: right answers pass, typical mistakes get named, the
package's own functions and copied numbers are refused, and no expected value is printed."""

import numpy as np
import pytest
from stored_stubs import assert_stubs_say_only_no_answer_yet, printed_none_of

from lexsdp_teach import clik
from lexsdp_teach.exercises import nb07_clik as ex
from lexsdp_teach.robots.planar import PlanarArm


@pytest.fixture
def fixed_draws(monkeypatch):
    """Make the checkers' draws reproducible, so that the test knows the expected values."""
    monkeypatch.setattr(ex, "_rng", lambda k: np.random.default_rng(100 + k))
    return lambda k: np.random.default_rng(100 + k)


def gains(l1, l2):
    l1, l2 = np.asarray(l1, float), np.asarray(l2, float)
    if l1.ndim == 0:
        return float(l1 + l2), float(l1 * l2)
    return np.diag(l1 + l2), np.diag(l1 * l2)


def test_gains(capsys, fixed_draws):
    assert ex.check_gains(gains)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_gains(lambda a, b: gains(a, b)[::-1])
    assert "swapped" in capsys.readouterr().out
    assert not ex.check_gains(lambda a, b: (-gains(a, b)[0], gains(a, b)[1]))
    assert "sign" in capsys.readouterr().out
    assert not ex.check_gains(lambda a, b: (np.add(a, b), np.multiply(a, b)))  # no diagonal
    assert "np.diag" in capsys.readouterr().out
    assert not ex.check_gains(lambda a, b: (gains(a, b)[0], gains(a, b)[0]))
    assert "K_P is not right" in capsys.readouterr().out
    assert not ex.check_gains(lambda a, b: (9.0, 18.0))  # a number copied from elsewhere
    out = capsys.readouterr().out
    assert "Not yet" in out
    assert not ex.check_gains(clik.gains_from_poles)
    assert "gains_from_poles" in capsys.readouterr().out
    assert not ex.check_gains(None)
    assert "no answer yet" in capsys.readouterr().out
    assert not ex.check_gains(lambda a, b: None)
    out = capsys.readouterr().out
    assert "no answer yet" in out
    refs = [gains(a, b) for a, b in ex._poles(fixed_draws(1), 3)]
    printed_none_of(out, refs)


def sigma_tilde(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
    return sddd - J_dot @ qd + K_D @ (sdd - J @ qd) + K_P @ (sd - s)


def test_gains_accepts_a_branch_on_python_scalars(capsys, fixed_draws):
    # scalar poles arrive as floats: np.isscalar / isinstance answers are right, not an error
    def by_isscalar(l1, l2):
        if np.isscalar(l1):
            return l1 + l2, l1 * l2
        return np.diag(np.add(l1, l2)), np.diag(np.multiply(l1, l2))

    def by_isinstance(l1, l2):
        if isinstance(l1, float):
            return l1 + l2, l1 * l2
        return np.diag(np.add(l1, l2)), np.diag(np.multiply(l1, l2))

    assert ex.check_gains(by_isscalar)
    assert ex.check_gains(by_isinstance)
    assert "raised" not in capsys.readouterr().out


def test_sigma_tilde(capsys, fixed_draws):
    assert ex.check_sigma_tilde(sigma_tilde)
    assert "Correct" in capsys.readouterr().out

    def plus_drift(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd + J_dot @ qd + K_D @ (sdd - J @ qd) + K_P @ (sd - s)

    def swapped(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd - J_dot @ qd + K_P @ (sdd - J @ qd) + K_D @ (sd - s)

    def no_drift(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd + K_D @ (sdd - J @ qd) + K_P @ (sd - s)

    def error_sign(J, J_dot, qd, s, sd, sdd, sddd, K_D, K_P):
        return sddd - J_dot @ qd - K_D @ (sdd - J @ qd) - K_P @ (sd - s)

    for wrong, message in (
        (plus_drift, "wrong sign"),
        (swapped, "swapped"),
        (no_drift, "missing"),
        (error_sign, "error terms"),
    ):
        assert not ex.check_sigma_tilde(wrong)
        out = capsys.readouterr().out
        assert message in out
        case = ex._sigma_tilde_cases(fixed_draws(2))[0]
        printed_none_of(out, clik.reference_acceleration(*case))
    assert not ex.check_sigma_tilde(clik.reference_acceleration)
    assert "reference_acceleration" in capsys.readouterr().out
    assert not ex.check_sigma_tilde(lambda *a: np.array([0.3, -1.2]))
    assert "Not yet" in capsys.readouterr().out
    assert not ex.check_sigma_tilde(lambda *a: None)
    assert "no answer yet" in capsys.readouterr().out


def dt_limit(l1, l2):
    return 2.0 / (l1 + l2)


def test_sigma_tilde_elementwise_gains_named(capsys, fixed_draws):
    def elementwise(J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P):
        return sigma_d_ddot - J_dot @ qd + K_D * (sigma_d_dot - J @ qd) + K_P * (sigma_d - sigma)

    assert not ex.check_sigma_tilde(elementwise)
    assert "K_D @ v" in capsys.readouterr().out


def test_dt_limit(capsys, fixed_draws):
    assert ex.check_dt_limit(dt_limit)
    assert "Correct" in capsys.readouterr().out

    def bisection(l1, l2):  # the numerical route is accepted too
        K_D, K_P = l1 + l2, l1 * l2
        lo, hi = 1e-6, 10.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            M = np.array(
                [[1 - K_P * mid**2 / 2, mid - K_D * mid**2 / 2], [-K_P * mid, 1 - K_D * mid]]
            )
            lo, hi = (mid, hi) if np.abs(np.linalg.eigvals(M)).max() < 1 else (lo, mid)
        return lo

    assert ex.check_dt_limit(bisection)
    capsys.readouterr()
    assert not ex.check_dt_limit(lambda a, b: 2.0 * (a + b) / (a * b))
    assert "det" in capsys.readouterr().out
    assert not ex.check_dt_limit(lambda a, b: 2.0 / max(a, b))
    assert "first-order" in capsys.readouterr().out
    assert not ex.check_dt_limit(lambda a, b: 1.0 / (a + b))
    assert "factor of 2" in capsys.readouterr().out
    assert not ex.check_dt_limit(lambda a, b: 2.0 / 12.0)  # the number of one case, copied
    out = capsys.readouterr().out
    assert "Not yet" in out
    printed_none_of(out, [dt_limit(a, b) for a, b in ex._poles(fixed_draws(3), 4)])
    assert not ex.check_dt_limit(None)
    assert "no answer yet" in capsys.readouterr().out
    assert not ex.check_dt_limit(ex._dt_limit)  # the checker's own reference
    assert "_dt_limit" in capsys.readouterr().out


def jdot(lengths, q, qd):
    phi = np.cumsum(q)
    rate = np.cumsum(qd)
    n = len(q)
    out = np.zeros((2, n))
    for j in range(n):
        out[0, j] = -np.sum(lengths[j:] * np.cos(phi[j:]) * rate[j:])
        out[1, j] = -np.sum(lengths[j:] * np.sin(phi[j:]) * rate[j:])
    return out


def test_jacobian_dot(capsys, fixed_draws):
    assert ex.check_jacobian_dot(jdot)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(lambda *a: -jdot(*a))
    assert "sign" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(lambda *a: jdot(*a).T)
    assert "transposed" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(
        lambda lengths, q, qd: PlanarArm(lengths).planar_jacobian(q)[:2]
    )
    assert "J itself" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(
        lambda lengths, q, qd: PlanarArm(lengths).planar_jacobian_dot(q, qd)[:2]
    )
    assert "planar_jacobian_dot" in capsys.readouterr().out

    def one_sided(lengths, q, qd, h=0.01):
        arm = PlanarArm(lengths)
        return (arm.planar_jacobian(q)[:2] - arm.planar_jacobian(q - qd * h)[:2]) / h

    assert not ex.check_jacobian_dot(one_sided)
    out = capsys.readouterr().out
    assert "one-sided difference" in out

    def central(lengths, q, qd, h=1e-6):
        arm = PlanarArm(lengths)
        return (arm.planar_jacobian(q + qd * h)[:2] - arm.planar_jacobian(q - qd * h)[:2]) / (2 * h)

    assert ex.check_jacobian_dot(central)
    capsys.readouterr()
    assert not ex.check_jacobian_dot(lambda *a: np.zeros((2, 3)))  # a copied (2, 3) array
    assert "shape" in capsys.readouterr().out
    assert not ex.check_jacobian_dot(lambda *a: [[0.0, 1.0], [2.0]])  # ragged: named, no crash
    assert "not a numeric array" in capsys.readouterr().out


def v_max(distance, l1, l2):
    return max(l1, l2) * distance


def test_approach_speed(capsys, fixed_draws):
    assert ex.check_approach_speed(v_max)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_approach_speed(lambda d, a, b: min(a, b) * d)
    assert "sufficient" in capsys.readouterr().out
    assert not ex.check_approach_speed(lambda d, a, b: (a + b) * d)
    assert "gains" in capsys.readouterr().out
    assert not ex.check_approach_speed(lambda d, a, b: 3 * max(a, b) * d)
    assert "crosses" in capsys.readouterr().out
    assert not ex.check_approach_speed(lambda d, a, b: 0.5)
    out = capsys.readouterr().out
    assert "Not yet" in out
    rng = fixed_draws(5)
    refs = [max(a, b) * round(float(rng.uniform(0.05, 0.5)), 3) for a, b in ex._poles(rng, 4)]
    printed_none_of(out, refs)


def test_approach_speed_is_the_crossing_speed():
    """The reference is physics, not a formula: the closed-form error response crosses zero
    just above v_max and not just below it."""
    t = np.linspace(0.0, 60.0, 60001)
    for d, l1, l2 in ((0.2, 2.0, 5.0), (0.1, 3.0, 3.0), (0.3, 7.0, 1.5)):
        v = v_max(d, l1, l2)
        for factor, crosses in ((0.99, False), (1.05, True)):
            sigma = clik.error_response(-d, factor * v, l1, l2, t)
            assert (sigma.max() > 0) == crosses


def test_stored_stubs_say_only_no_answer_yet(capsys):
    checks = [
        ex.check_gains,
        ex.check_sigma_tilde,
        ex.check_dt_limit,
        ex.check_jacobian_dot,
        ex.check_approach_speed,
    ]
    assert_stubs_say_only_no_answer_yet("07_clik_acceleration.ipynb", checks, capsys)
