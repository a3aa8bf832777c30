r"""Checkers for the exercises of notebook 02 (least squares and the null space, (11)-(32)).

Four exercises:

* :func:`check_pinv` — a pseudo-inverse with an absolute singular-value cutoff;
* :func:`check_null_projector` — the null-space projector (21);
* :func:`check_n_level` — the n-level hierarchy (32);
* :func:`check_damped_hierarchy` — the same with damped steps and exact projectors.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..api import solve
from ..linalg import null_space, pinv
from ..methods.ls import solve_ls
from ._feedback import Feedback, Verdict, as_array, call_own, compare, numbers

__all__ = [
    "check_damped_hierarchy",
    "check_n_level",
    "check_null_projector",
    "check_pinv",
]

_PACKAGE_HIERARCHY = [solve, solve_ls]


def _matrix(s, rows: int, cols: int, seed: int) -> np.ndarray:
    """A ``rows x cols`` matrix with singular values ``s`` and random singular vectors."""
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.normal(size=(rows, rows)))
    V, _ = np.linalg.qr(rng.normal(size=(cols, cols)))
    S = np.zeros((rows, cols))
    S[: len(s), : len(s)] = np.diag(s)
    return U @ S @ V.T


def _reference_n_level(
    pairs,
    damping: float = 0.0,
    damp_projector: bool = False,
    first_only: bool = False,
    uncorrected: bool = False,
) -> np.ndarray:
    """The recursion of (32); the keyword arguments build typical wrong variants."""
    n = pairs[0][0].shape[1]
    x, P = np.zeros(n), np.eye(n)
    for i, (J, s) in enumerate(pairs):
        A = J @ P
        lam = damping if (i == 0 or not first_only) else 0.0
        # a damped step needs no cutoff: s / (s^2 + lambda^2) vanishes with s
        step = pinv(A, cutoff=0.0, damping=lam) if lam > 0 else pinv(A)
        x = x + step @ (s if uncorrected else s - J @ x)
        P = P - (step if damp_projector else pinv(A)) @ A
    return x


def check_pinv(func: Callable) -> Verdict:
    r"""Check ``func(A, cutoff)``: the pseudo-inverse with an *absolute* singular-value cutoff.

    Singular values :math:`s_k \le` ``cutoff`` count as zero; the others are inverted.

    Parameters
    ----------
    func : callable
        ``func(A, cutoff)`` returning :math:`A^+`, shape ``(n, r)`` for ``A`` of shape
        ``(r, n)``.

    Returns
    -------
    Verdict
        True when the answer is right on every test input.
    """
    fb = Feedback("nb02, exercise 1: the pseudo-inverse")
    tests = [
        ("a tall matrix of full column rank (3 x 2)", _matrix([2.0, 0.5], 3, 2, 0), 1e-9),
        (
            "a wide matrix of full row rank (2 x 3), like a redundant robot's Jacobian",
            _matrix([1.5, 0.4], 2, 3, 1),
            1e-9,
        ),
        ("a 3 x 3 matrix of rank 2", _matrix([2.0, 1.0, 0.0], 3, 3, 2), 1e-9),
        (
            "a matrix whose singular values are all 1e-12 and 2e-12 (cutoff 1e-9)",
            _matrix([2e-12, 1e-12], 2, 4, 3),
            1e-9,
        ),
        (
            "a matrix with singular values 1 and 1e-6 (cutoff 1e-9: keep both)",
            _matrix([1.0, 1e-6], 2, 3, 4),
            1e-9,
        ),
        ("the same matrix with cutoff 1e-3 (drop the 1e-6)", _matrix([1.0, 1e-6], 2, 3, 4), 1e-3),
    ]
    for label, A, cutoff in tests:
        out = call_own(fb, func, A.copy(), cutoff, forbidden=[pinv], returns="the matrix A^+")
        if not fb.ok:
            if "wide" in label:
                fb.fail(
                    "it works on the tall matrix but not on the wide one: (A^T A)^-1 A^T "
                    "of (17) needs full column rank",
                    "a redundant robot's Jacobian is wide; use the SVD (or A^T (A A^T)^-1 "
                    "for full row rank)",
                )
            return fb.done()
        Ap = as_array(fb, out, name="your A^+")
        if Ap is None:
            return fb.done()
        ref = pinv(A, cutoff)
        if Ap.shape != ref.shape:
            fb.fail(
                f"for A of shape {A.shape} your A^+ has shape {Ap.shape}, expected {ref.shape}",
                "A^+ has as many rows as A has columns",
            )
            return fb.done()
        if np.allclose(Ap, ref, atol=1e-8 * max(1.0, np.abs(ref).max())):
            continue
        if np.allclose(Ap, A.T):
            fb.fail(
                f"on {label} you returned A^T",
                "the transpose is the pseudo-inverse only when the singular values are all 1 "
                "(orthonormal rows or columns); A^+ inverts them: V S^+ U^T",
            )
        elif "1e-12" in label:
            fb.fail(
                f"on {label} your A^+ has entries up to {np.abs(Ap).max():.3g}: you "
                "inverted singular values below the cutoff",
                "compare each singular value with the cutoff itself, not with cutoff x the "
                "largest one: a relative cutoff keeps round-off when every singular value "
                "is tiny",
            )
        elif "drop" in label:
            fb.fail(
                f"on {label} you kept the small singular value",
                "singular values <= cutoff must count as zero: is the cutoff argument used?",
            )
        elif "keep both" in label:
            fb.fail(
                f"on {label} you dropped a singular value above the cutoff",
                "keep every s_k > cutoff, however small relative to the largest one",
            )
        elif "rank 2" in label:
            fb.fail(
                f"on {label} your A^+ is wrong",
                "a rank-deficient matrix has no (A^T A)^-1 nor (A A^T)^-1; invert only the "
                "nonzero singular values of the SVD",
            )
        elif "wide" in label:
            fb.fail(
                f"on {label} your A^+ is wrong, though it was right on the tall one",
                "(A^T A)^-1 A^T of (17) is the left inverse, for full column rank only; a "
                "wide matrix needs A^T (A A^T)^-1, or in general the SVD",
            )
        elif "tall" in label:
            fb.fail(
                f"on {label} your A^+ is wrong",
                "here A^+ = (A^T A)^-1 A^T; the right inverse A^T (A A^T)^-1 needs full row "
                "rank, which a tall matrix never has. In general, use the SVD",
            )
        else:
            fb.fail(
                f"on {label} your A^+ differs from the Moore-Penrose pseudo-inverse",
                "check A A^+ A = A and A^+ A A^+ = A^+ on it",
            )
        return fb.done()
    return fb.done(
        "Correct: it handles tall, wide and rank-deficient matrices, and the cutoff is absolute."
    )


def check_null_projector(func: Callable) -> Verdict:
    r"""Check ``func(A)``: the null-space projector :math:`P_\mathcal{N} = I - A^+ A` (21).

    Parameters
    ----------
    func : callable
        ``func(A)`` returning :math:`P_\mathcal{N}`, shape ``(n, n)``.

    Returns
    -------
    Verdict
        True when the answer is right on every test input.
    """
    fb = Feedback("nb02, exercise 2: the null-space projector")
    tests = [
        ("a wide 2 x 4 matrix", _matrix([1.2, 0.3], 2, 4, 5)),
        ("a 3 x 3 matrix of rank 2", _matrix([1.0, 0.5, 0.0], 3, 3, 6)),
        ("a tall 3 x 2 matrix of full column rank", _matrix([1.0, 0.2], 3, 2, 7)),
    ]
    for label, A in tests:
        out = call_own(fb, func, A.copy(), forbidden=[null_space], returns="the matrix P_N")
        if not fb.ok:
            return fb.done()
        P = as_array(fb, out, name="your P_N")
        if P is None:
            return fb.done()
        r, n = A.shape
        if r != n and P.shape == (r, r):
            fb.fail(
                f"for {label} your projector is {r} x {r}: it acts on task space",
                "A A^+ is the range projector (20), I - A A^+ its complement; the "
                "null-space projector acts on x, it is n x n",
            )
            return fb.done()
        if compare(
            fb,
            P,
            np.eye(n) - pinv(A) @ A,
            f"for {label} your projector",
            [
                (
                    pinv(A) @ A,
                    f"for {label} you returned A^+ A, the projector onto the row space",
                    "the null space is its complement: I - A^+ A",
                ),
                (
                    np.eye(n) - A.T @ A,
                    f"for {label} you used A^T where A^+ is needed",
                    "P_N = I - A^+ A; A^T equals A^+ only for orthonormal rows",
                ),
            ],
        ):
            continue
        if not fb.ok:
            return fb.done()
        if not np.allclose(A @ P, 0, atol=1e-8):
            fb.fail(
                f"for {label}, A @ P_N is not zero (max {np.abs(A @ P).max():.3g})",
                "anything projected onto the null space must be mapped to 0 by A",
            )
        else:
            fb.fail(
                f"for {label}, A P_N = 0 but P_N is not the orthogonal projector",
                "it must also be symmetric and idempotent; I - A^+ A is",
            )
        return fb.done()
    return fb.done("Correct. Note that for the tall full-rank matrix P_N = 0: no freedom left.")


def check_n_level(func: Callable) -> Verdict:
    r"""Check ``func(pairs)``: the n-level hierarchy (32).

    ``pairs`` is a list of ``(J_i, sigma_i)``, highest priority first.

    Parameters
    ----------
    func : callable
        Returns :math:`\dot q` of shape ``(n,)``.

    Returns
    -------
    Verdict
        True when the answer is right on every test input.
    """
    fb = Feedback("nb02, exercise 3: the n-level hierarchy (32)")
    rng = np.random.default_rng()
    seeds = rng.integers(1 << 30, size=9)
    J_top = _matrix([1.0, 0.6], 2, 4, seeds[7])
    tests = [
        ("one level", [(_matrix([1.0, 0.4], 2, 4, seeds[0]), rng.normal(size=2))]),
        (
            "three levels on 5 joints (2 + 2 + 2 rows)",
            [
                (_matrix([1.0, 0.7], 2, 5, seeds[1]), rng.normal(size=2)),
                (_matrix([0.9, 0.3], 2, 5, seeds[2]), rng.normal(size=2)),
                (_matrix([1.1, 0.2], 2, 5, seeds[3]), rng.normal(size=2)),
            ],
        ),
        (
            "four levels on 4 joints, the last with no freedom left",
            [
                (_matrix([1.0], 1, 4, seeds[4]), rng.normal(size=1)),
                (_matrix([0.8, 0.6], 2, 4, seeds[5]), rng.normal(size=2)),
                (_matrix([0.5], 1, 4, seeds[6]), rng.normal(size=1)),
                (np.eye(4), rng.normal(size=4)),
            ],
        ),
        (
            "a third level that repeats a row of the first with another target",
            [
                (J_top, rng.normal(size=2)),
                (_matrix([0.7], 1, 4, seeds[8]), rng.normal(size=1)),
                (J_top[:1].copy(), rng.normal(size=1) + 2.0),
            ],
        ),
    ]
    for label, pairs in tests:
        arg = [(J.copy(), s.copy()) for J, s in pairs]
        out = call_own(
            fb,
            func,
            arg,
            forbidden=[*_PACKAGE_HIERARCHY, _reference_n_level],
            returns="q_dot, an array of shape (n,)",
        )
        if not fb.ok:
            return fb.done()
        n = pairs[0][0].shape[1]
        x = numbers(fb, out, n, f"an array of shape ({n},)", f"for {label}, your q_dot")
        if x is None:
            return fb.done()
        ref = _reference_n_level(pairs)
        if np.allclose(x, ref, atol=1e-7):
            continue
        if len(pairs) > 1 and np.allclose(x, _reference_n_level(pairs[::-1]), atol=1e-7):
            fb.fail(
                f"for {label} you solved the levels from the last to the first",
                "pairs[0] has the highest priority",
            )
            return fb.done()
        if len(pairs) > 1 and np.allclose(
            x, _reference_n_level(pairs, uncorrected=True), atol=1e-7
        ):
            fb.fail(
                f"for {label} each level inverts its whole target sigma_i, as if the "
                "levels above had not moved the joints",
                "level i only has to correct what is left: sigma_i - J_i q_(i-1), (28)",
            )
            return fb.done()
        if np.linalg.norm(x) > 1e6 * (1.0 + np.linalg.norm(ref)):
            fb.fail(
                f"for {label} your q_dot is huge (norm {np.linalg.norm(x):.1e}): where the "
                "levels above have used up a direction, J_i P_(i-1) keeps a singular value "
                "of round-off size, about 1e-16, and your pseudo-inverse inverted it",
                "use a pseudo-inverse with an absolute cutoff (exercise 1, or "
                "lexsdp_teach.linalg.pinv): np.linalg.pinv's rcond is relative to the "
                "largest singular value, itself round-off there",
            )
            return fb.done()
        costs = [float(np.sum((J @ x - s) ** 2)) for J, s in pairs]
        ref_costs = [float(np.sum((J @ ref - s) ** 2)) for J, s in pairs]
        for k, (c, c_ref) in enumerate(zip(costs, ref_costs, strict=True)):
            if c > c_ref + 1e-8:
                fb.fail(
                    f"for {label}, level {k + 1} has a larger residual than it can reach "
                    "while the levels above keep their optimum",
                    "update the projector after every level: P_i = P_(i-1) - "
                    "(J_i P_(i-1))^+ (J_i P_(i-1))"
                    if k > 0
                    else "level 1 must come out as if it were alone; here a lower "
                    "level disturbed it. Each increment must lie in the null space of the "
                    "levels above (the factor P_(i-1))",
                )
                return fb.done()
            if c < c_ref - 1e-8:
                fb.fail(
                    f"for {label}, level {k + 1} does better than the hierarchy allows, "
                    "so a level above it was sacrificed",
                    "each increment must stay in the null space of all levels above",
                )
                return fb.done()
        fb.fail(
            f"for {label}, every level is solved optimally but your q_dot is not the "
            "minimum-norm one that (32) gives",
            "add only increments (J_i P_(i-1))^+ (sigma_i - J_i q_(i-1)), starting from 0",
        )
        return fb.done()
    return fb.done("Correct: your loop is the recursion of (32).")


def check_damped_hierarchy(func: Callable) -> Verdict:
    r"""Check ``func(pairs, damping)``: the n-level hierarchy with damped steps.

    Each level's step uses :math:`s \mapsto s / (s^2 + \lambda^2)`; the projector update
    uses the undamped pseudo-inverse (with the cutoff of exercise 1), so that it stays an exact
    projector. The checker draws stacks and dampings :math:`\lambda > 0`; with
    :math:`\lambda > 0` a damped step needs no cutoff, so an answer with or without one passes.

    Parameters
    ----------
    func : callable
        ``func(pairs, damping)`` returns :math:`\dot q` of shape ``(n,)``.

    Returns
    -------
    Verdict
        True when every answer matches the damped hierarchy.
    """
    fb = Feedback("nb02, exercise 4: the damped hierarchy")
    rng = np.random.default_rng()
    seeds = rng.integers(1 << 30, size=5)
    tests = [
        (
            "three levels on 4 joints, the last with no freedom left",
            [
                (_matrix([1.0, 0.05], 2, 4, seeds[0]), rng.normal(size=2)),
                (_matrix([0.9, 0.4], 2, 4, seeds[1]), rng.normal(size=2)),
                (_matrix([0.7], 1, 4, seeds[2]), rng.normal(size=1)),
            ],
            rng.uniform(0.05, 0.2),
        ),
        (
            "a nearly singular first level",
            [
                (_matrix([1.0, 1e-3], 2, 3, seeds[3]), rng.normal(size=2)),
                (_matrix([0.6, 0.5], 2, 3, seeds[4]), rng.normal(size=2)),
            ],
            rng.uniform(0.2, 0.4),
        ),
    ]
    for label, pairs, lam in tests:
        arg = [(J.copy(), s.copy()) for J, s in pairs]
        out = call_own(
            fb,
            func,
            arg,
            float(lam),
            forbidden=[*_PACKAGE_HIERARCHY, _reference_n_level],
            returns="q_dot, an array of shape (n,)",
        )
        if not fb.ok:
            return fb.done()
        n = pairs[0][0].shape[1]
        x = numbers(fb, out, n, f"an array of shape ({n},)", f"for {label}, your q_dot")
        if x is None:
            return fb.done()
        where = f"for {label} (damping {lam:.3f})"
        if compare(
            fb,
            x,
            _reference_n_level(pairs, damping=lam),
            "your q_dot",
            [
                (
                    _reference_n_level(pairs, lam, damp_projector=True),
                    f"{where} you damped the projector update too",
                    "P_(i-1) - A_damped^+ A_i is no longer a projector, so lower levels leak "
                    "into the higher ones; update P with the undamped A_i^+",
                ),
                (
                    _reference_n_level(pairs, lam, first_only=True),
                    f"{where} only the first level is damped",
                    "damp the step of every level",
                ),
                (
                    _reference_n_level(pairs),
                    f"{where} your answer is undamped",
                    "is the damping argument used?",
                ),
                (
                    _reference_n_level(pairs, damping=np.sqrt(lam)),
                    f"{where} your damping acts as lambda, not lambda^2",
                    "s / (s^2 + lambda^2), i.e. (A^T A + lambda^2 I)^-1 A^T for lambda > 0",
                ),
            ],
            (
                f"{where} your q_dot is not the damped hierarchy",
                "damp each step as s / (s^2 + lambda^2), keep the projector undamped (with "
                "the cutoff of exercise 1)",
            ),
            atol=1e-7,
        ):
            continue
        return fb.done()
    return fb.done(
        "Correct: damped steps, exact projectors; solve(..., method='ls', "
        "damping=...) does the same."
    )
