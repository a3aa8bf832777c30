r"""Checkers for the exercises of notebook 07 (CLIK in the acceleration domain, thesis 2.5)."""

from __future__ import annotations

import numpy as np

from ..clik import gains_from_poles, reference_acceleration
from ..robots.planar import PlanarArm
from ._feedback import Feedback, Verdict, as_array, call, close, compare, missing, numbers

__all__ = [
    "check_dt_limit",
    "check_gains",
    "check_jacobian_dot",
    "check_sigma_tilde",
]

GAIN_POLES = (3.0, 6.0)
DT_POLES = (2.0, 10.0)
ARM_LENGTHS = (0.5, 0.4, 0.3)
ARM_Q = (0.3, 0.8, -0.4)
ARM_QD = (0.5, -0.2, 0.7)


def check_gains(answer) -> Verdict:
    r"""Check :math:`(K_D, K_P)` for the error poles :math:`-3` and :math:`-6`, (55)-(57).

    Parameters
    ----------
    answer : tuple of float
        ``(K_D, K_P)``.
    """
    fb = Feedback("gains from poles")
    arr = numbers(fb, answer, 2, "two numbers (K_D, K_P)")
    if arr is None:
        return fb.done()
    k_d, k_p = arr
    l1, l2 = GAIN_POLES
    ref_d, ref_p = gains_from_poles(l1, l2)
    if close(arr, (ref_d, ref_p)):
        return fb.done(f"Correct: s^2 + {ref_d:g} s + {ref_p:g} = (s + {l1:g})(s + {l2:g}).")
    if close(arr, (ref_p, ref_d)):
        fb.fail("K_D and K_P are swapped",
                "expand (s + l1)(s + l2): the coefficient of s is the damping K_D, the "
                "constant term is the stiffness K_P")
    elif close(arr, (-ref_d, ref_p)) or close(arr, (-ref_d, -ref_p)) or close(arr, (ref_d, -ref_p)):
        fb.fail("a sign is wrong",
                "the poles are at -3 and -6; (s + 3)(s + 6) has only positive coefficients, "
                "and positive gains are what makes the error converge")
    else:
        if not close(k_d, ref_d):
            fb.fail(f"K_D = {k_d:g} is not right",
                    "(57): the coefficient of e_dot is lambda_1 + lambda_2")
        if not close(k_p, ref_p):
            fb.fail(f"K_P = {k_p:g} is not right",
                    "(57): the coefficient of e is lambda_1 * lambda_2")
    return fb.done()


def _sigma_tilde_cases():
    """Random test states (r = 2, n = 3) with diagonal gains of different values."""
    rng = np.random.default_rng(2024)
    cases = []
    for _ in range(3):
        J = rng.normal(size=(2, 3))
        J_dot = rng.normal(size=(2, 3))
        qd = rng.normal(size=3)
        sigma, sigma_d, sigma_d_dot, sigma_d_ddot = rng.normal(size=(4, 2))
        K_D = np.diag(rng.uniform(2.0, 6.0, size=2))
        K_P = np.diag(rng.uniform(7.0, 12.0, size=2))
        cases.append((J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P))
    return cases


def check_sigma_tilde(func) -> Verdict:
    r"""Check ``func(J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P)``.

    It should return :math:`\widetilde{\ddot\sigma} = \ddot\sigma^d - \dot J\dot q +
    K_D(\dot\sigma^d - J\dot q) + K_P(\sigma^d - \sigma)`, thesis (61), of shape (r,).

    Parameters
    ----------
    func : callable
    """
    fb = Feedback("reference acceleration (61)")
    for case in _sigma_tilde_cases():
        J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P = case
        out = call(fb, func, *(np.array(a, copy=True) for a in case),
                   returns="the vector sigma-tilde, shape (r,)")
        if not fb.ok:
            return fb.done()
        out = numbers(fb, out, 2, "2 numbers, one per task row", "your result")
        if out is None:
            return fb.done()
        ref = reference_acceleration(*case)
        drift = J_dot @ qd
        e, e_rate = sigma_d - sigma, sigma_d_dot - J @ qd
        if compare(fb, out, ref, "your result", [
                (ref + 2 * drift, "the J_dot q_dot term has the wrong sign",
                 "from (59), sigma_ddot = J_dot q_dot + J q_ddot: the drift J_dot q_dot is "
                 "already there, so it is subtracted from the desired acceleration"),
                (ref + drift, "the J_dot q_dot term is missing",
                 "(59): the task acceleration has a part J_dot q_dot that q_ddot does not "
                 "control; subtract it"),
                (sigma_d_ddot - drift + K_P @ e_rate + K_D @ e, "K_D and K_P are swapped",
                 "K_D multiplies the rate error (sigma_d_dot - J q_dot), K_P the error"),
                (ref - 2 * (K_D @ e_rate + K_P @ e), "the error terms have the wrong sign",
                 "the error is e = sigma_d - sigma (48), not sigma - sigma_d"),
                (ref - K_D @ e_rate + K_D @ sigma_d_dot, "the rate error uses sigma_d_dot only",
                 "the rate error is sigma_d_dot - J q_dot: the measured task velocity counts")],
                ("the result does not match (61) on a random test state",
                 "sigma_tilde = sigma_d_ddot - J_dot qd + K_D (sigma_d_dot - J qd) + "
                 "K_P (sigma_d - sigma); use @ for the matrix products"), rtol=0):
            continue
        return fb.done()
    return fb.done("Correct: any q_ddot with J q_ddot = sigma_tilde makes the error obey (54).")


def _step_matrix(dt: float, k_d: float, k_p: float) -> np.ndarray:
    return np.array([[1 - k_p * dt**2 / 2, dt - k_d * dt**2 / 2], [-k_p * dt, 1 - k_d * dt]])


def _dt_limit(l1: float, l2: float) -> float:
    """Largest stable step of the one-joint loop under (63): Jury's conditions."""
    k_d, k_p = gains_from_poles(l1, l2)
    return min(2.0 / k_d, 2.0 * k_d / k_p)


def check_dt_limit(answer) -> Verdict:
    r"""Check the largest stable :math:`\delta t` of the one-joint loop with poles (2, 10).

    The loop is :math:`\ddot q_k = -K_P q_k - K_D \dot q_k` integrated with (63).

    Parameters
    ----------
    answer : float
        The step (s) at which the loop becomes unstable.
    """
    fb = Feedback("largest stable time step")
    arr = numbers(fb, answer, 1, "one number, the step in seconds")
    if arr is None:
        return fb.done()
    dt = float(arr[0])
    l1, l2 = DT_POLES
    k_d, k_p = gains_from_poles(l1, l2)
    ref = _dt_limit(l1, l2)
    if dt <= 0:
        fb.fail("a time step must be positive")
        return fb.done()
    if abs(dt - ref) <= 0.01 * ref:
        radius = max(abs(np.linalg.eigvals(_step_matrix(1.02 * ref, k_d, k_p))))
        return fb.done(
            f"Correct: dt_max = 2 / K_D = 2 / (lambda_1 + lambda_2) = {ref:.4f} s; just above "
            f"it the spectral radius is {radius:.3f} > 1 (an eigenvalue leaves through -1)."
        )
    radius = max(abs(np.linalg.eigvals(_step_matrix(dt, k_d, k_p))))
    state = "stable" if radius < 1 else "unstable"
    if abs(dt - 2.0 * k_d / k_p) <= 0.01 * 2.0 * k_d / k_p:
        fb.fail("that is the limit of the condition |det| < 1 alone",
                "the roots must also stay away from -1: check p(-1) > 0 as well, and take "
                "the tighter of the two conditions")
    elif abs(dt - 2.0 / max(l1, l2)) <= 0.01 * 2.0 / max(l1, l2) or \
            abs(dt - 2.0 / min(l1, l2)) <= 0.01 * 2.0 / min(l1, l2):
        fb.fail("the limit 2 / lambda of a single first-order pole does not carry over",
                "the step matrix couples q and q_dot; write its characteristic polynomial "
                "z^2 - tr z + det and apply Jury's conditions")
    elif abs(dt - 1.0 / k_d) <= 0.01 / k_d:
        fb.fail("a factor of 2 is missing", "look at p(-1) = 1 + tr + det > 0")
    else:
        fb.fail(f"dt = {dt:g} s is not the limit (at that step the loop is {state}: spectral "
                f"radius {radius:.3f})",
                "compute the trace and determinant of the step matrix in terms of K_D, K_P "
                "and dt, then require p(1) > 0, p(-1) > 0 and |det| < 1")
    return fb.done()


def check_jacobian_dot(answer) -> Verdict:
    r"""Check :math:`\dot J` (2, 3) of the 3-link arm's tip position Jacobian.

    Lengths (0.5, 0.4, 0.3), :math:`q = (0.3, 0.8, -0.4)`, :math:`\dot q = (0.5, -0.2, 0.7)`.

    Parameters
    ----------
    answer : array_like, shape (2, 3)
    """
    fb = Feedback("Jacobian time derivative")
    if missing(fb, answer, hint="give a (2, 3) array"):
        return fb.done()
    arr = as_array(fb, answer, name="your answer")
    if arr is None:
        return fb.done()
    arm = PlanarArm(ARM_LENGTHS)
    q, qd = np.array(ARM_Q), np.array(ARM_QD)
    ref = arm.planar_jacobian_dot(q, qd)[:2]
    if arr.shape == (3, 3) and close(arr[:2], ref, 1e-6):
        fb.fail("you gave the full planar Jacobian derivative (3 rows)",
                "the task is the tip position: keep the x and y rows")
        return fb.done()
    J = arm.planar_jacobian(q)[:2]
    if compare(fb, arr, ref, "your answer", [
            (-ref, "the sign is wrong",
             "d/dt of -l sin(phi) is -l cos(phi) phi_dot, and of l cos(phi) is "
             "-l sin(phi) phi_dot"),
            (J, "that is J itself, not its time derivative", None)], atol=1e-6, rtol=0):
        return fb.done("Correct: J_dot q_dot is the tip acceleration you get with q_ddot = 0.")
    if not fb.ok:
        return fb.done()
    if close(arr, (J - arm.planar_jacobian(q - qd * 0.1)[:2]) / 0.1, 1e-3):
        fb.fail("that looks like the backward difference (65) with a large step",
                "use the analytic derivative (or a much smaller step)")
    else:
        fb.fail("your J_dot does not match",
                "entry (row, j) differentiates J[row, j] along q_dot: for the x row, "
                "-sum over links i >= j of l_i cos(phi_i) phi_i_dot, with phi_i = "
                "q_1 + ... + q_i")
    return fb.done()
