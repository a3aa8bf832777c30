r"""Checkers for the exercises of notebook 07 (CLIK in the acceleration domain, thesis 2.5).

Every checker calls the student's function on inputs it draws itself (poles, random states,
random planar arms), compares with a reference computed here, names the kind of mistake and
never prints the expected value. Calls of the package functions that compute the answer
(:func:`~lexsdp_teach.clik.gains_from_poles`, :func:`~lexsdp_teach.clik.reference_acceleration`,
:meth:`~lexsdp_teach.robots.planar.PlanarArm.planar_jacobian_dot`) are refused.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..clik import gains_from_poles, reference_acceleration
from ..robots.planar import PlanarArm
from ._feedback import Feedback, Verdict, call, call_own, close, compare, numbers
from ._feedback import fresh_rng as _rng

__all__ = [
    "check_approach_speed",
    "check_dt_limit",
    "check_gains",
    "check_jacobian_dot",
    "check_sigma_tilde",
]


def _poles(rng: np.random.Generator, count: int) -> list[tuple[float, float]]:
    """Distinct pole pairs (lambda_1, lambda_2), unordered, one double pole among them."""
    pairs = [tuple(np.round(rng.uniform(0.5, 12.0, 2), 2)) for _ in range(count - 1)]
    double = round(float(rng.uniform(1.0, 8.0)), 2)
    return [*pairs, (double, double)]


# ---------------------------------------------------------------------------- exercise 1
def check_gains(func: Callable) -> Verdict:
    r"""Check ``func(l1, l2) -> (K_D, K_P)``, the gains (57) of the poles :math:`-\lambda_{1,2}`.

    Called with scalar poles and with per-coordinate poles (arrays of shape ``(r,)``, for
    which ``K_D`` and ``K_P`` are the diagonal gain matrices of (54), shape ``(r, r)``).

    Parameters
    ----------
    func : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every test case matches.
    """
    fb = Feedback("nb07, exercise 1: gains from poles")
    rng = _rng(1)
    cases = [(float(a), float(b)) for a, b in _poles(rng, 3)]
    r = int(rng.integers(2, 4))
    cases.append((np.round(rng.uniform(0.5, 9.0, r), 2), np.round(rng.uniform(0.5, 9.0, r), 2)))
    for l1, l2 in cases:
        # scalar poles are handed over as Python floats (np.copy would make 0-d arrays, which
        # np.isscalar and isinstance(l1, float) reject), per-coordinate poles as fresh arrays
        args = (np.copy(l1), np.copy(l2)) if np.ndim(l1) else (float(l1), float(l2))
        out = call_own(fb, func, *args, forbidden=[gains_from_poles], returns="the pair (K_D, K_P)")
        if not fb.ok:
            return fb.done()
        try:
            k_d, k_p = out
        except (TypeError, ValueError):
            fb.fail("your function must return a pair (K_D, K_P)")
            return fb.done()
        ref_d, ref_p = (np.atleast_2d(g) for g in gains_from_poles(l1, l2))
        k_d, k_p = (np.asarray(g, dtype=float) for g in (k_d, k_p))
        if np.ndim(l1) and (k_d.shape != ref_d.shape or k_p.shape != ref_p.shape):
            fb.fail(
                f"with {np.size(l1)} poles per coordinate, K_D has shape {k_d.shape} and "
                f"K_P {k_p.shape}; (54) needs ({np.size(l1)}, {np.size(l1)}) gain matrices",
                "one pair of poles per task coordinate: put the gains on a diagonal (np.diag)",
            )
            return fb.done()
        k_d, k_p = np.atleast_2d(k_d), np.atleast_2d(k_p)
        where = "per-coordinate poles" if np.ndim(l1) else "scalar poles"
        if k_d.shape != ref_d.shape or k_p.shape != ref_p.shape:
            fb.fail(
                f"with {where}, K_D and K_P have shapes {k_d.shape} and {k_p.shape}",
                "scalar poles give two numbers",
            )
        elif close(k_d, ref_d) and close(k_p, ref_p):
            continue
        elif close(k_d, ref_p) and close(k_p, ref_d):
            fb.fail(
                f"with {where}, K_D and K_P are swapped",
                "expand (s + l1)(s + l2): the coefficient of s is the damping K_D, the "
                "constant term is the stiffness K_P",
            )
        elif close(np.abs(k_d), ref_d) and close(np.abs(k_p), ref_p):
            fb.fail(
                f"with {where}, a sign is wrong",
                "the poles are at -l1 and -l2; (s + l1)(s + l2) has positive "
                "coefficients, which is what makes the error converge",
            )
        elif not close(k_d, ref_d):
            fb.fail(
                f"with {where}, K_D is not right",
                "(57): the coefficient of e_dot collects both poles",
            )
        else:
            fb.fail(
                f"with {where}, K_P is not right",
                "(57): the coefficient of e is what (55) and (56) multiply together",
            )
        return fb.done()
    return fb.done("Correct: each pair of poles fixes one coordinate's damping and stiffness.")


# ---------------------------------------------------------------------------- exercise 2
def _sigma_tilde_cases(rng: np.random.Generator) -> list[tuple]:
    """Random test states with diagonal gains of different values per coordinate."""
    cases = []
    for r, n in ((2, 3), (3, 5), (1, 4)):
        J = rng.normal(size=(r, n))
        J_dot = rng.normal(size=(r, n))
        qd = rng.normal(size=n)
        sigma, sigma_d, sigma_d_dot, sigma_d_ddot = rng.normal(size=(4, r))
        K_D = np.diag(rng.uniform(2.0, 6.0, size=r))
        K_P = np.diag(rng.uniform(7.0, 12.0, size=r))
        cases.append((J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P))
    return cases


def check_sigma_tilde(func: Callable) -> Verdict:
    r"""Check ``func(J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P)``.

    It should return :math:`\widetilde{\ddot\sigma} = \ddot\sigma^d - \dot J\dot q +
    K_D(\dot\sigma^d - J\dot q) + K_P(\sigma^d - \sigma)`, thesis (61), of shape ``(r,)``,
    with ``J``, ``J_dot`` of shape ``(r, n)`` and ``K_D``, ``K_P`` of shape ``(r, r)``.

    Parameters
    ----------
    func : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every random state matches.
    """
    fb = Feedback("nb07, exercise 2: reference acceleration (61)")
    for case in _sigma_tilde_cases(_rng(2)):
        J, J_dot, qd, sigma, sigma_d, sigma_d_dot, sigma_d_ddot, K_D, K_P = case
        r = J.shape[0]
        out = call_own(
            fb,
            func,
            *(np.array(a, copy=True) for a in case),
            forbidden=[reference_acceleration],
            returns="the vector sigma-tilde, shape (r,)",
        )
        if not fb.ok:
            return fb.done()
        if r > 1 and np.shape(out) == (r, r):
            fb.fail(
                "your result is an (r, r) array: K_D * v with a gain matrix K_D multiplies "
                "entry by entry and broadcasts",
                "use K_D @ v and K_P @ e",
            )
            return fb.done()
        out = numbers(fb, out, r, f"{r} numbers, one per task row", "your result")
        if out is None:
            return fb.done()
        ref = reference_acceleration(*case)
        drift = J_dot @ qd
        e, e_rate = sigma_d - sigma, sigma_d_dot - J @ qd
        if compare(
            fb,
            out,
            ref,
            "your result",
            [
                (
                    ref + 2 * drift,
                    "the J_dot q_dot term has the wrong sign",
                    "from (59), sigma_ddot = J_dot q_dot + J q_ddot: the drift J_dot q_dot is "
                    "already there, so it is subtracted from the desired acceleration",
                ),
                (
                    ref + drift,
                    "the J_dot q_dot term is missing",
                    "(59): the task acceleration has a part J_dot q_dot that q_ddot does not "
                    "control; subtract it",
                ),
                (
                    sigma_d_ddot - drift + K_P @ e_rate + K_D @ e,
                    "K_D and K_P are swapped",
                    "K_D multiplies the rate error (sigma_d_dot - J q_dot), K_P the error",
                ),
                (
                    ref - 2 * (K_D @ e_rate + K_P @ e),
                    "the error terms have the wrong sign",
                    "the error is e = sigma_d - sigma (48), not sigma - sigma_d",
                ),
                (
                    ref - K_D @ e_rate + K_D @ sigma_d_dot,
                    "the rate error uses sigma_d_dot only",
                    "the rate error is sigma_d_dot - J q_dot: the measured task velocity counts",
                ),
            ],
            (
                "the result does not match (61) on a random test state",
                "sigma_tilde = sigma_d_ddot - J_dot qd + K_D (sigma_d_dot - J qd) + "
                "K_P (sigma_d - sigma); use @ for the matrix products",
            ),
            rtol=0,
        ):
            continue
        return fb.done()
    return fb.done("Correct: any q_ddot with J q_ddot = sigma_tilde makes the error obey (54).")


# ---------------------------------------------------------------------------- exercise 3
def _dt_limit(l1: float, l2: float) -> float:
    """Largest stable step of the one-joint loop under (63), from Jury's conditions."""
    k_d, k_p = gains_from_poles(l1, l2)
    return min(2.0 / k_d, 2.0 * k_d / k_p)


def check_dt_limit(func: Callable) -> Verdict:
    r"""Check ``func(l1, l2) -> dt_max``, the largest stable step of the one-joint loop.

    The loop is :math:`\ddot q_k = -K_P q_k - K_D \dot q_k` with the gains of the poles
    :math:`-\lambda_1, -\lambda_2` (57), integrated with (63) (acceleration held over the step).
    An answer within 1 % of the limit passes (a bisection on the spectral radius is fine).

    Parameters
    ----------
    func : callable
        The student's function of two positive floats.

    Returns
    -------
    Verdict
        True when every pole pair matches.
    """
    fb = Feedback("nb07, exercise 3: largest stable time step")
    for l1, l2 in _poles(_rng(3), 4):
        out = call_own(
            fb,
            func,
            float(l1),
            float(l2),
            forbidden=[_dt_limit],
            returns="one number, the step in seconds",
        )
        if not fb.ok:
            return fb.done()
        arr = numbers(fb, out, 1, "one number, the step in seconds", "your result")
        if arr is None:
            return fb.done()
        dt = float(arr[0])
        k_d, k_p = gains_from_poles(l1, l2)
        ref = _dt_limit(l1, l2)
        poles = f"poles ({l1:g}, {l2:g})"
        if dt <= 0:
            fb.fail(f"for {poles} your step is not positive")
        elif abs(dt - ref) <= 0.01 * ref:
            continue
        elif abs(dt - 2.0 * k_d / k_p) <= 0.01 * 2.0 * k_d / k_p:
            fb.fail(
                f"for {poles}: that is the limit of the condition |det| < 1 alone",
                "the roots must also stay away from -1: check p(-1) > 0 as well, and take "
                "the tighter of the conditions",
            )
        elif min(abs(dt - 2.0 / lam) for lam in (l1, l2)) <= 0.01 * 2.0 / max(l1, l2):
            fb.fail(
                f"for {poles}: the limit of a single first-order pole does not carry over",
                "the step matrix couples q and q_dot; write its characteristic polynomial "
                "z^2 - tr z + det and apply Jury's conditions",
            )
        elif abs(dt - ref / 2) <= 0.01 * ref / 2:
            fb.fail(f"for {poles}: a factor of 2 is missing", "look at p(-1) = 1 + tr + det > 0")
        else:
            fb.fail(
                f"for {poles}: at your step the loop is "
                + ("still stable, and a larger step is too" if dt < ref else "unstable"),
                "compute the trace and determinant of the step matrix in terms of K_D, K_P "
                "and dt, then require p(1) > 0, p(-1) > 0 and |det| < 1",
            )
        return fb.done()
    return fb.done(
        "Correct: the limit depends on the sum of the poles only; an eigenvalue "
        "leaves the unit circle through -1."
    )


# ---------------------------------------------------------------------------- exercise 4
def check_jacobian_dot(func: Callable) -> Verdict:
    r"""Check ``func(lengths, q, qd) -> J_dot``, the derivative of a planar tip Jacobian.

    For a planar arm of revolute joints with link ``lengths`` (n,), ``J_dot`` (2, n) is the
    time derivative of the tip's position Jacobian (rows x, y) along ``qd``. Called on random
    arms of 2 to 5 links.

    Parameters
    ----------
    func : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every random arm matches to 1e-6.
    """
    fb = Feedback("nb07, exercise 4: Jacobian time derivative")
    rng = _rng(4)
    for n in (2, 3, 5):
        lengths = np.round(rng.uniform(0.2, 0.6, n), 3)
        q, qd = rng.uniform(-np.pi, np.pi, n), rng.normal(size=n)
        out = call_own(
            fb,
            func,
            lengths.copy(),
            q.copy(),
            qd.copy(),
            forbidden=[PlanarArm.planar_jacobian_dot, PlanarArm.jacobian_dot],
            returns="a (2, n) array, n the number of joints",
        )
        if not fb.ok:
            return fb.done()
        arm = PlanarArm(lengths)
        ref = arm.planar_jacobian_dot(q, qd)[:2]
        try:  # a ragged or non-numeric answer is named by compare() below
            arr = np.asarray(out, dtype=float)
        except (TypeError, ValueError):
            arr = None
        if arr is not None and arr.shape == (3, n) and close(arr[:2], ref, 1e-6):
            fb.fail(
                "you gave the full planar Jacobian derivative (3 rows)",
                "the task is the tip position: keep the x and y rows",
            )
            return fb.done()
        J = arm.planar_jacobian(q)[:2]
        if compare(
            fb,
            out,
            ref,
            f"your J_dot for {n} links",
            [
                (
                    -ref,
                    "the sign is wrong",
                    "d/dt of -l sin(phi) is -l cos(phi) phi_dot, and of l cos(phi) is "
                    "-l sin(phi) phi_dot",
                ),
                (J, "that is J itself, not its time derivative", None),
            ],
            atol=1e-6,
            rtol=0,
        ):
            continue
        if not fb.ok:
            return fb.done()
        lagging = (J - arm.planar_jacobian(q - qd * 0.01)[:2]) / 0.01
        if close(out, lagging, 0.05 * max(1.0, np.abs(ref).max())):
            fb.fail(
                "that looks like a one-sided difference with a large step (like (65))",
                "use the analytic derivative, or a central difference with a small step",
            )
        else:
            fb.fail(
                f"your J_dot does not match on a random {n}-link arm",
                "entry (row, j) differentiates J[row, j] along q_dot: for the x row, "
                "-sum over links i >= j of l_i cos(phi_i) phi_i_dot, with phi_i = "
                "q_1 + ... + q_i",
            )
        return fb.done()
    return fb.done("Correct: J_dot q_dot is the tip acceleration you get with q_ddot = 0.")


# ---------------------------------------------------------------------------- exercise 5
def check_approach_speed(func: Callable) -> Verdict:
    r"""Check ``func(distance, l1, l2) -> v_max`` for an inequality task under (57).

    A joint at ``distance`` > 0 below its limit moves towards it at speed ``v``; the limit task
    :math:`\sigma = q - u_b \le 0` with the poles :math:`-\lambda_1, -\lambda_2` brakes it as
    late as the Gronwall rule allows (the inequality met with equality). ``v_max`` is the
    largest speed for which the joint never crosses the limit.

    Parameters
    ----------
    func : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every case matches to 1 %.
    """
    fb = Feedback("nb07, exercise 5: largest safe approach speed")
    rng = _rng(5)
    for l1, l2 in _poles(rng, 4):
        distance = round(float(rng.uniform(0.05, 0.5)), 3)
        out = call(fb, func, distance, float(l1), float(l2), returns="one number, a speed")
        if not fb.ok:
            return fb.done()
        arr = numbers(fb, out, 1, "one number, the speed", "your result")
        if arr is None:
            return fb.done()
        v = float(arr[0])
        ref = max(l1, l2) * distance
        case = f"distance {distance:g}, poles ({l1:g}, {l2:g})"
        if abs(v - ref) <= 0.01 * ref:
            continue
        if abs(v - min(l1, l2) * distance) <= 0.01 * ref:
            fb.fail(
                f"for {case}: that speed is safe, but a faster one is too",
                "sigma_dot(0) + lambda_1 sigma(0) <= 0 is sufficient for either order of "
                "the poles: which order gives the weaker requirement? Then check that "
                "nothing faster stays below the limit",
            )
        elif min(abs(v - (l1 + l2) * distance), abs(v - l1 * l2 * distance)) <= 0.01 * ref:
            fb.fail(
                f"for {case}: that mixes the gains K_D, K_P with the poles",
                "write sigma(t) as a sum of two exponentials and ask when it changes sign",
            )
        elif v < 0:
            fb.fail(f"for {case}: give the speed towards the limit as a positive number")
        else:
            fb.fail(
                f"for {case}: at your speed the joint {'stays below' if v < ref else 'crosses'}"
                " the limit",
                "write sigma(t) = c1 exp(-l1 t) + c2 exp(-l2 t) and ask when "
                "the slow mode's coefficient changes sign",
            )
        return fb.done()
    return fb.done("Correct: Gronwall's initial condition with the faster pole is exact.")
