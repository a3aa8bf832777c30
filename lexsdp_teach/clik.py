r"""Closed-loop inverse kinematics (CLIK) in the acceleration domain, thesis 2.5.

Task error (48) :math:`e = \sigma^d - \sigma`. Velocity domain (49)-(53): impose
:math:`\dot e = -\lambda e`, i.e. :math:`J \dot q = \dot\sigma^d + \lambda(\sigma^d - \sigma)`.
Acceleration domain (54): impose the second-order error dynamics

.. math:: \ddot e + K_D \dot e + K_P e = 0 .

Pole placement (55)-(58): nesting :math:`\dot e = -\lambda_1 e` and, for
:math:`\bar e = \dot e + \lambda_1 e`, :math:`\dot{\bar e} = -\lambda_2 \bar e`, gives
:math:`\ddot e + (\lambda_1 + \lambda_2)\dot e + \lambda_1\lambda_2 e = 0`, so
:math:`K_D = \lambda_1 + \lambda_2`, :math:`K_P = \lambda_1 \lambda_2`, and the state matrix

.. math:: A = \begin{bmatrix} 0 & 1 \\ -\lambda_1\lambda_2 & -(\lambda_1+\lambda_2) \end{bmatrix}

has eigenvalues :math:`-\lambda_1, -\lambda_2`.

With :math:`\dot\sigma = J\dot q` (2) and :math:`\ddot\sigma = \dot J\dot q + J\ddot q` (59), (54)
becomes a linear condition :math:`J \ddot q = \widetilde{\ddot\sigma}` on the accelerations with

.. math::

    \widetilde{\ddot\sigma} = \ddot\sigma^d - \dot J \dot q
        + K_D (\dot\sigma^d - J \dot q) + K_P (\sigma^d - \sigma) \qquad (61).

Erratum/notation (60)-(61)
--------------------------
(60)-(61) are printed with the scalars :math:`\lambda_1 + \lambda_2` and :math:`\lambda_1\lambda_2`
while (54) uses matrices :math:`K_D, K_P`; they agree for :math:`K_D = \lambda_1 + \lambda_2`,
:math:`K_P = \lambda_1\lambda_2` per coordinate, and this module accepts either form (scalar,
per-coordinate vector, or full matrix). (60) also writes the references as :math:`\sigma_d`
(subscript) where (48) writes :math:`\sigma^d`, and the left-hand symbol of (61) is garbled to a
double tilde; it is :math:`\widetilde{\ddot\sigma}`, the right-hand side of the acceleration
task :math:`\min \|J\ddot q - \widetilde{\ddot\sigma}\|^2`. (64)-(66) call the sampling time
:math:`T`; it is the :math:`\delta t` of (63).

Discrete implementation (63)-(66), :math:`t_k = k\,\delta t`:

.. math::

    \dot q_k = \dot q_{k-1} + \ddot q_k\,\delta t, \qquad
    q_k = q_{k-1} + \dot q_{k-1}\,\delta t + \ddot q_k\,\tfrac{\delta t^2}{2} \qquad (63),

    \ddot\sigma_k \simeq \frac{\dot\sigma_k - \dot\sigma_{k-1}}{\delta t} \ (64), \qquad
    \dot J_k \simeq \frac{J_k - J_{k-1}}{\delta t} \ (65), \qquad
    \dot q_k \simeq \frac{q_k - q_{k-1}}{\delta t} \ (66).

(63) is exact when the acceleration is constant over each step.
"""

from __future__ import annotations

from numbers import Real

import numpy as np
from numpy.typing import ArrayLike

from .errors import TaskError

__all__ = [
    "error_response",
    "error_state_matrix",
    "gains_from_poles",
    "integrate",
    "jacobian_dot_fd",
    "poles_from_gains",
    "reference_acceleration",
    "task_acceleration_fd",
    "velocity_fd",
    "velocity_reference",
]


def _poles(l1: ArrayLike, l2: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    try:
        l1 = np.array(l1, dtype=float)
        l2 = np.array(l2, dtype=float)
        l1, l2 = np.broadcast_arrays(l1, l2)
    except (TypeError, ValueError) as exc:
        raise TaskError(
            f"poles must be real numbers or matching arrays ({exc})",
            hint="give lambda_1, lambda_2 as positive scalars or one value per coordinate",
        ) from exc
    if l1.ndim > 1:
        raise TaskError(f"poles must be scalars or 1-D arrays, got shape {l1.shape}")
    for label, value in (("lambda_1", l1), ("lambda_2", l2)):
        if not np.all(np.isfinite(value)) or np.any(value <= 0):
            raise TaskError(
                f"{label} = {value} is not positive; the error would not converge "
                "(poles at -lambda must lie in the left half plane)",
                hint="choose lambda_1 > 0 and lambda_2 > 0 (larger = faster convergence)",
            )
    return l1.copy(), l2.copy()


def _dt(dt: float) -> float:
    if not isinstance(dt, Real) or not np.isfinite(dt) or dt <= 0:
        raise TaskError(
            f"time step dt = {dt!r} must be a positive finite number (seconds)",
            hint="use the sampling time of the controller, e.g. dt = 0.1",
        )
    return float(dt)


def gains_from_poles(l1: ArrayLike, l2: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    r"""Gains :math:`K_D = \lambda_1 + \lambda_2`, :math:`K_P = \lambda_1\lambda_2`, (55)-(58).

    Parameters
    ----------
    l1, l2 : float or array_like, shape (r,)
        Positive pole magnitudes (poles at :math:`-\lambda_1, -\lambda_2`), per coordinate.

    Returns
    -------
    K_D, K_P : float, or ndarray of shape (r, r)
        Floats for scalar poles; **diagonal matrices** for per-coordinate poles, ready for (54).

    Raises
    ------
    TaskError
        If a pole is not positive or not finite.
    """
    l1, l2 = _poles(l1, l2)
    if l1.ndim == 0:
        return float(l1 + l2), float(l1 * l2)
    return np.diag(l1 + l2), np.diag(l1 * l2)


def _diagonal(gain: ArrayLike, what: str) -> np.ndarray:
    gain = np.array(gain, dtype=float)
    if gain.ndim == 2:
        if gain.shape[0] != gain.shape[1] or np.any(gain != np.diag(np.diag(gain))):
            raise TaskError(
                f"{what} must be diagonal to split into per-coordinate poles, got\n{gain}"
            )
        gain = np.diag(gain)
    return gain


def poles_from_gains(K_D: ArrayLike, K_P: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    r"""Pole magnitudes :math:`\lambda_{1,2}` of :math:`s^2 + K_D s + K_P`.

    Inverse of :func:`gains_from_poles`.

    :math:`\lambda_{1,2} = \tfrac12\big(K_D \mp \sqrt{K_D^2 - 4K_P}\big)`, so the poles are
    :math:`-\lambda_1, -\lambda_2` with :math:`\lambda_1 \le \lambda_2`; complex (an oscillating
    error) when :math:`K_D^2 < 4 K_P`.

    Parameters
    ----------
    K_D, K_P : float, array_like (r,), or diagonal array_like (r, r)

    Returns
    -------
    l1, l2 : float/ndarray (r,), complex where the discriminant is negative
    """
    k_d, k_p = np.broadcast_arrays(_diagonal(K_D, "K_D"), _diagonal(K_P, "K_P"))
    discriminant = k_d**2 - 4.0 * k_p
    root = (
        np.sqrt(discriminant.astype(complex)) if np.any(discriminant < 0) else np.sqrt(discriminant)
    )
    l1, l2 = (k_d - root) / 2.0, (k_d + root) / 2.0
    if l1.ndim == 0:
        return l1.item(), l2.item()
    return l1, l2


def error_state_matrix(l1: ArrayLike, l2: ArrayLike) -> np.ndarray:
    r"""State matrix of :math:`[e, \dot e]` under (57), thesis (58).

    Returns
    -------
    ndarray, shape (2, 2) for scalar poles, (2r, 2r) for per-coordinate poles
        :math:`\begin{bmatrix} 0 & I \\ -K_P & -K_D \end{bmatrix}` with the state ordered
        :math:`[e_1..e_r, \dot e_1..\dot e_r]`; eigenvalues :math:`-\lambda_1, -\lambda_2`.
    """
    k_d, k_p = gains_from_poles(l1, l2)
    k_d, k_p = np.atleast_2d(k_d), np.atleast_2d(k_p)
    size = k_d.shape[0]
    return np.block([[np.zeros((size, size)), np.eye(size)], [-k_p, -k_d]])


def _gain_matrix(gain: ArrayLike, size: int, what: str) -> np.ndarray:
    gain = np.array(gain, dtype=float)
    if gain.ndim == 0:
        matrix = gain * np.eye(size)
    elif gain.shape == (size,):
        matrix = np.diag(gain)
    elif gain.shape == (size, size):
        matrix = gain
    else:
        raise TaskError(
            f"{what} has shape {gain.shape}; the task has {size} rows",
            hint=f"give a scalar, {size} per-coordinate gains or a {size}x{size} matrix",
        )
    if not np.all(np.isfinite(matrix)):
        raise TaskError(f"{what} contains NaN or inf")
    return matrix


def check_vector(value: ArrayLike, size: int, what: str, task: str | None = None) -> np.ndarray:
    """Return ``value`` as a finite float array of shape ``(size,)``; raise TaskError if not."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TaskError(f"{what} is not numeric ({exc})", task=task) from exc
    if array.ndim == 0 and size == 1:
        array = array.reshape(1)
    if array.shape != (size,):
        raise TaskError(
            f"{what} has shape {array.shape}, expected ({size},)",
            task=task,
            hint="give one value per task row (per joint for q_dot)",
        )
    if not np.all(np.isfinite(array)):
        raise TaskError(f"{what} contains NaN or inf", task=task)
    return array


def _matrix(value: ArrayLike, what: str) -> np.ndarray:
    matrix = np.array(value, dtype=float)
    if matrix.ndim == 1:
        matrix = matrix[None, :]
    if matrix.ndim != 2 or not np.all(np.isfinite(matrix)):
        raise TaskError(f"{what} must be a finite (r, n) matrix, got shape {matrix.shape}")
    return matrix


def velocity_reference(
    sigma: ArrayLike, sigma_d: ArrayLike, sigma_d_dot: ArrayLike, lam: ArrayLike
) -> np.ndarray:
    r"""Velocity-domain CLIK right-hand side (r,), thesis (51)-(53).

    :math:`\widetilde\sigma = \dot\sigma^d + \Lambda(\sigma^d - \sigma)`, with ``lam`` a
    scalar :math:`\lambda`, a per-coordinate vector (50) or a matrix :math:`\Lambda`.
    """
    sigma_d = np.atleast_1d(np.array(sigma_d, dtype=float))
    size = sigma_d.size
    gain = _gain_matrix(lam, size, "lambda")
    return check_vector(sigma_d_dot, size, "sigma_d_dot") + gain @ (
        check_vector(sigma_d, size, "sigma_d") - check_vector(sigma, size, "sigma")
    )


def reference_acceleration(
    J: ArrayLike,
    J_dot: ArrayLike,
    qd: ArrayLike,
    sigma: ArrayLike,
    sigma_d: ArrayLike,
    sigma_d_dot: ArrayLike,
    sigma_d_ddot: ArrayLike,
    K_D: ArrayLike,
    K_P: ArrayLike,
) -> np.ndarray:
    r"""Right-hand side :math:`\widetilde{\ddot\sigma}` (r,) of the task in (61).

    The acceleration task is :math:`J\ddot q = \widetilde{\ddot\sigma}` with

    .. math:: \widetilde{\ddot\sigma} = \ddot\sigma^d - \dot J\dot q + K_D(\dot\sigma^d - J\dot q)
              + K_P(\sigma^d - \sigma).

    Any :math:`\ddot q` meeting it makes the error obey (54).

    Parameters
    ----------
    J, J_dot : array_like, shape (r, n)
        Task Jacobian and its time derivative.
    qd : array_like, shape (n,)
    sigma, sigma_d, sigma_d_dot, sigma_d_ddot : array_like, shape (r,)
        Current task value and the reference with its first two derivatives.
    K_D, K_P : float, array_like (r,) (diagonal) or (r, r)
    """
    J = _matrix(J, "J")
    J_dot = _matrix(J_dot, "J_dot")
    rows, cols = J.shape
    if J_dot.shape != J.shape:
        raise TaskError(f"J_dot has shape {J_dot.shape} but J has shape {J.shape}")
    qd = check_vector(qd, cols, "q_dot")
    k_d = _gain_matrix(K_D, rows, "K_D")
    k_p = _gain_matrix(K_P, rows, "K_P")
    error = check_vector(sigma_d, rows, "sigma_d") - check_vector(sigma, rows, "sigma")
    error_rate = check_vector(sigma_d_dot, rows, "sigma_d_dot") - J @ qd
    acceleration = check_vector(sigma_d_ddot, rows, "sigma_d_ddot")
    return acceleration - J_dot @ qd + k_d @ error_rate + k_p @ error


def integrate(
    q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    r"""One step of the discrete integration (63).

    :math:`\dot q_k = \dot q_{k-1} + \ddot q_k\delta t`,
    :math:`q_k = q_{k-1} + \dot q_{k-1}\delta t + \ddot q_k \delta t^2/2`.

    Parameters
    ----------
    q, qd : array_like, shape (n,)
        :math:`q_{k-1}, \dot q_{k-1}`.
    qdd : array_like, shape (n,)
        :math:`\ddot q_k`, held constant over the step.
    dt : float
        :math:`\delta t > 0`.

    Returns
    -------
    q_next, qd_next : ndarray, shape (n,)
    """
    dt = _dt(dt)
    q = np.atleast_1d(np.array(q, dtype=float))
    size = q.size
    q = check_vector(q, size, "q")
    qd = check_vector(qd, size, "q_dot")
    qdd = check_vector(qdd, size, "q_ddot")
    return _integrate(q, qd, qdd, dt)


def _integrate(
    q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """(63) on arrays already checked (the simulation loop's own), as :func:`integrate`."""
    return q + qd * dt + qdd * (dt**2 / 2.0), qd + qdd * dt


def jacobian_dot_fd(J_k: ArrayLike, J_km1: ArrayLike, dt: float) -> np.ndarray:
    r"""Backward difference :math:`\dot J_k \simeq (J_k - J_{k-1})/\delta t`, (65); shape (r, n)."""
    dt = _dt(dt)
    J_k, J_km1 = _matrix(J_k, "J_k"), _matrix(J_km1, "J_km1")
    if J_k.shape != J_km1.shape:
        raise TaskError(f"J_k has shape {J_k.shape} but J_km1 has shape {J_km1.shape}")
    return (J_k - J_km1) / dt


def velocity_fd(q_k: ArrayLike, q_km1: ArrayLike, dt: float) -> np.ndarray:
    r"""Backward difference :math:`\dot q_k \simeq (q_k - q_{k-1})/\delta t`, (66); shape (n,)."""
    dt = _dt(dt)
    q_k = np.atleast_1d(np.array(q_k, dtype=float))
    return (check_vector(q_k, q_k.size, "q_k") - check_vector(q_km1, q_k.size, "q_km1")) / dt


def task_acceleration_fd(sigma_dot_k: ArrayLike, sigma_dot_km1: ArrayLike, dt: float) -> np.ndarray:
    r"""Backward difference (64), shape (r,).

    :math:`\ddot\sigma_k \simeq (\dot\sigma_k - \dot\sigma_{k-1})/\delta t`.
    """
    dt = _dt(dt)
    rate = np.atleast_1d(np.array(sigma_dot_k, dtype=float))
    return (
        check_vector(rate, rate.size, "sigma_dot_k")
        - check_vector(sigma_dot_km1, rate.size, "sigma_dot_km1")
    ) / dt


def error_response(
    e0: ArrayLike,
    ed0: ArrayLike,
    l1: ArrayLike,
    l2: ArrayLike,
    t: ArrayLike,
    *,
    return_rate: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    r"""Analytic solution of the error dynamics (54), (57).

    :math:`\ddot e + (\lambda_1+\lambda_2)\dot e + \lambda_1\lambda_2 e = 0` from
    :math:`e(0) = e_0`, :math:`\dot e(0) = \dot e_0`:

    .. math::

        e(t) = e_0\, e^{-\lambda_1 t} + (\dot e_0 + \lambda_1 e_0)\, \phi(t), \qquad
        \phi(t) = \frac{e^{-\lambda_1 t} - e^{-\lambda_2 t}}{\lambda_2 - \lambda_1}
        \xrightarrow{\lambda_2 \to \lambda_1} t\, e^{-\lambda_1 t},

    so the double pole :math:`\lambda_1 = \lambda_2` needs no special case (:math:`\phi` is
    evaluated with ``expm1`` to stay accurate when the poles are close).

    Parameters
    ----------
    e0, ed0, l1, l2 : float or array_like, shape (r,)
        Broadcast together; poles positive.
    t : float or array_like, shape (m,)
        Times (s), :math:`t \ge 0` expected.
    return_rate : bool
        Also return :math:`\dot e(t)`.

    Returns
    -------
    e : ndarray, shape ``t.shape + coords.shape``
    e_dot : ndarray, same shape, only if ``return_rate``
    """
    l1, l2 = _poles(l1, l2)
    e0, ed0, l1, l2 = np.broadcast_arrays(
        np.array(e0, dtype=float), np.array(ed0, dtype=float), l1, l2
    )
    times = np.array(t, dtype=float)
    times = times.reshape(times.shape + (1,) * e0.ndim)
    gap = l2 - l1
    decay1 = np.exp(-l1 * times)
    # (1 - exp(-gap t)) / gap, continuous at gap = 0 where it equals t.
    small = np.abs(gap * times) < 1e-12
    safe_gap = np.where(gap == 0, 1.0, gap)
    ratio = np.where(small, times, -np.expm1(-gap * times) / safe_gap)
    phi = decay1 * ratio
    phi_rate = -l1 * phi + np.exp(-l2 * times)
    slope = ed0 + l1 * e0
    error = e0 * decay1 + slope * phi
    if not return_rate:
        return error
    return error, -l1 * e0 * decay1 + slope * phi_rate
