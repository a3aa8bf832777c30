r"""Checkers for the exercises of notebook 11 (how fast is a control step?).

Also the loader of the stored benchmark results the notebook reads. Every checker calls the
student's function on inputs it draws itself (fresh on every call), names the kind of mistake
and never prints the expected value.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ._feedback import Feedback, Verdict, call
from ._feedback import fresh_rng as _rng

__all__ = [
    "RESULTS",
    "load_results",
    "check_merge_copies",
    "check_epigraph_sizes",
    "check_fits_budget",
]

RESULTS = Path(__file__).resolve().parents[2] / "benchmarks" / "results" / "bench_step.json"
"""Where ``benchmarks/bench_step.py`` writes its results."""


def load_results(path: str | Path | None = None) -> dict:
    """Return the stored benchmark results (a dict with ``meta``, ``stacks``, ``results``)."""
    with open(RESULTS if path is None else path, encoding="utf-8") as handle:
        return json.load(handle)


# ---------------------------------------------------------------------------- exercise 1
def _as_system(out, n_cols, fb):
    try:
        C, d = out
        C = np.atleast_2d(np.asarray(C, dtype=float))
        d = np.asarray(d, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        fb.fail(
            "merge_copies must return a pair (C_merged, d_merged)",
            "return two arrays: the distinct rows and one bound per row",
        )
        return None
    if C.shape[1:] != (n_cols,) or C.shape[0] != d.size:
        fb.fail(
            f"the result has shapes {C.shape} and {d.shape}",
            f"C_merged needs {n_cols} columns and one row per entry of d_merged",
        )
        return None
    return C, d


def _bounds_by_row(C, d) -> dict:
    out: dict[bytes, float] = {}
    for row, bound in zip(np.asarray(C, float) + 0.0, np.asarray(d, float), strict=True):
        key = row.tobytes()
        out[key] = min(bound, out.get(key, np.inf))
    return out


def check_merge_copies(merge_copies: Callable) -> Verdict:
    r"""Check a function that merges identical rows of :math:`C y \le d`.

    ``merge_copies(C, d)`` takes ``C`` of shape ``(m, n)`` and ``d`` of shape ``(m,)`` and must
    return ``(C_merged, d_merged)``: each distinct row of ``C`` once (any order), with the
    *smallest* bound among its copies, so that the feasible set :math:`\{y : C y \le d\}` is
    unchanged. Called on random systems with copied rows (and a row written with ``-0.0``).

    Parameters
    ----------
    merge_copies : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every system is merged right.
    """
    fb = Feedback("nb11, exercise 1: merging copies of a row")
    rng = _rng(1)
    n = int(rng.integers(3, 6))
    eye = np.eye(n)
    joints = rng.permutation(n)[:3]
    box = np.vstack([eye[joints], -eye[joints]])
    limits = np.vstack([box, box, eye[joints[:1]]])
    cases = [
        (
            "the box, limit and velocity rows of three joints",
            limits[rng.permutation(len(limits))],
            rng.uniform(0.5, 3.0, len(limits)),
        ),
        ("rows that are all different", rng.normal(size=(4, n)), rng.normal(size=4)),
        (
            "a row written once with 0.0 and once with -0.0",
            np.vstack([eye[0], eye[0] * np.r_[1.0, -np.ones(n - 1)]]),
            rng.uniform(0.5, 3.0, 2),
        ),
    ]
    for what, C, d in cases:
        out = call(fb, merge_copies, C.copy(), d.copy(), returns="the pair (C_merged, d_merged)")
        if not fb.ok:
            return fb.done()
        system = _as_system(out, n, fb)
        if system is None:
            break
        want, got = _bounds_by_row(C, d), _bounds_by_row(*system)
        if len(system[0]) != len(want):
            if len(system[0]) > len(want):
                fb.fail(
                    f"on {what}: copies of a row remain",
                    "copies remain: compare whole rows (np.unique(..., axis=0) or the "
                    "rows' bytes); 0.0 and -0.0 are the same number but not the same "
                    "bytes, so add 0.0 first",
                )
            else:
                fb.fail(
                    f"on {what}: rows that are not copies of each other were merged",
                    "rows that differ in any entry must all stay",
                )
            continue
        if set(got) != set(want):
            fb.fail(f"on {what}: the rows are not those of C", "keep the rows themselves")
            continue
        wrong = [k for k in want if not np.isclose(got[k], want[k])]
        if wrong:
            larger = all(got[k] > want[k] for k in wrong)
            fb.fail(
                f"on {what}: some bounds are not the tightest among the copies",
                "keep the smallest right-hand side: the largest one would let y violate "
                "the other copies"
                if larger
                else "each bound is the minimum over the row's copies",
            )
    return fb.done("Correct: the same feasible set with fewer rows, so a smaller KKT system.")


# ---------------------------------------------------------------------------- exercise 2
def check_epigraph_sizes(sizes: Callable) -> Verdict:
    r"""Check ``sizes(r_e, r_i) -> (order, svec_entries, blocks)`` for the epigraph LMI.

    For a level with ``r_e`` equality rows and ``r_i`` inequality rows (each with a slack):
    the order of the epigraph block :math:`M` of (83)-(84), the number of entries of its
    scaled triangle (what a PSD cone of that order takes), and the number of :math:`2\times 2`
    blocks chordal decomposition splits it into. Called on random row counts.

    Parameters
    ----------
    sizes : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every case matches.
    """
    fb = Feedback("nb11, exercise 2: size of the epigraph LMI")
    rng = _rng(2)
    cases = [
        (int(rng.integers(1, 40)), 0),
        (0, int(rng.integers(1, 40))),
        (int(rng.integers(1, 9)), int(rng.integers(1, 9))),
        (int(rng.integers(50, 200)), 0),
    ]
    for r_e, r_i in cases:
        out = call(fb, sizes, r_e, r_i, returns="three integers")
        if not fb.ok:
            return fb.done()
        try:
            got = tuple(int(v) for v in out)
        except (TypeError, ValueError, OverflowError):  # OverflowError: int(inf)
            fb.fail(f"sizes({r_e}, {r_i}) did not return three integers")
            return fb.done()
        if len(got) != 3:
            fb.fail(f"sizes({r_e}, {r_i}) returned {len(got)} values, expected 3")
            return fb.done()
        order, svec, blocks = got
        want = 1 + r_e + r_i
        if order != want:
            hint = (
                "the block also has the row and column of gamma"
                if order == r_e + r_i
                else "each equality row and each slack is one residual r_k: M = [[gamma, "
                "r^T], [r, I]]"
            )
            fb.fail(f"sizes({r_e}, {r_i}): the order is not right", hint)
        elif svec != want * (want + 1) // 2:
            hint = (
                "a symmetric matrix is stored by its upper triangle, not all order^2 entries"
                if svec == order * order
                else "count the entries on and above the diagonal of an order-m matrix"
            )
            fb.fail(f"sizes({r_e}, {r_i}): the number of triangle entries is not right", hint)
        elif blocks != r_e + r_i:
            hint = (
                "M is an arrow: gamma is linked to every r_k, the r_k not to each "
                "other, so its cliques are the pairs {gamma, r_k}"
                if blocks in (0, 1)
                else "one 2x2 block [[gamma_k, r_k], [r_k, 1]] per residual r_k"
            )
            fb.fail(f"sizes({r_e}, {r_i}): the number of blocks is not right", hint)
        if not fb.ok:
            return fb.done()
    return fb.done(
        "Correct: the blocks grow linearly with the rows, the single cone quadratically."
    )


# ---------------------------------------------------------------------------- exercise 3
def _budget_case(rng: np.random.Generator):
    """Random step times (ms) per configuration, built so that each rule decides differently."""
    dt = float(rng.choice([0.01, 0.02, 0.05]))
    step_ms = 1e3 * dt
    kinematics = round(float(rng.uniform(0.25, 0.35)) * step_ms, 2)
    room = step_ms - kinematics  # what the solver may take

    def mix(size, parts):
        chunks = [rng.uniform(lo, hi, int(round(share * size))) for share, lo, hi in parts]
        return rng.permutation(np.concatenate(chunks))

    size = int(rng.integers(150, 400))
    samples = {
        "comfortable": mix(size, [(1.0, 0.1 * room, 0.5 * room)]),
        "slow tail": mix(size, [(0.75, 0.3 * room, 0.8 * room), (0.25, 1.2 * room, 2.0 * room)]),
        "rare outliers": mix(
            size, [(0.95, 0.3 * room, 0.8 * room), (0.05, 1.5 * room, 3.0 * room)]
        ),
        "one stall": mix(size, [(0.98, 0.3 * room, 0.8 * room), (0.02, 40 * room, 60 * room)]),
        "no room for kinematics": mix(size, [(1.0, 1.07 * room, 1.3 * room)]),
        "too slow": mix(size, [(1.0, 1.6 * step_ms, 2.5 * step_ms)]),
    }
    labels = list(samples)
    for i in rng.permutation(len(labels))[:2]:  # the names say nothing about the answer
        samples[f"config {i}"] = samples.pop(labels[i])
    return samples, dt, kinematics


def _fits(samples: dict, budget_ms: float, kinematics_ms: float, statistic) -> set[str]:
    return {
        label
        for label, t in samples.items()
        if statistic(np.asarray(t) + kinematics_ms) <= budget_ms
    }


def check_fits_budget(func: Callable) -> Verdict:
    r"""Check ``func(samples_ms, dt, kinematics_ms) -> set of labels``.

    ``samples_ms`` maps a configuration's label to its measured solve times of one control step
    (ms, an array); ``dt`` is the control step (s); ``kinematics_ms`` is the time the rest of
    the step takes (building the tasks from the state). A configuration fits when at least
    90 % of its steps, kinematics included, end within ``dt``: the 90th percentile of
    ``samples + kinematics_ms`` is at most ``1000 * dt``. Called on random measurements.

    Parameters
    ----------
    func : callable
        The student's function.

    Returns
    -------
    Verdict
        True when every random case matches.
    """
    fb = Feedback("nb11, exercise 3: configurations that fit the control step")
    rng = _rng(3)
    for _ in range(3):
        samples, dt, kinematics = _budget_case(rng)
        out = call(
            fb,
            func,
            {k: v.copy() for k, v in samples.items()},
            dt,
            kinematics,
            returns="a set of labels",
        )
        if not fb.ok:
            return fb.done()
        try:
            got = None if isinstance(out, str) else set(out)
        except TypeError:  # not iterable, or items that are no labels (arrays, lists)
            got = None
        if got is None:
            fb.fail("your function must return a set (or list) of labels, the keys of samples_ms")
            return fb.done()
        unknown = got - set(samples)
        if unknown:
            fb.fail(
                "your set holds labels that are not keys of samples_ms",
                "return the keys of the configurations that fit",
            )
            return fb.done()
        budget = 1e3 * dt

        def p90(t):
            return np.percentile(t, 90)

        if got == _fits(samples, budget, kinematics, p90):
            continue
        mistakes = [
            (
                _fits(samples, budget, kinematics, np.median),
                "you judged by the median: a loop that is late on one step in five is late",
                "the requirement is about 90 % of the steps: take the 90th percentile",
            ),
            (
                _fits(samples, budget, kinematics, np.mean),
                "you judged by the mean: a single very long step moves it, and a steady "
                "fraction of late steps hides in it",
                "the requirement is about 90 % of the steps: take the 90th percentile",
            ),
            (
                _fits(samples, budget, kinematics, np.max),
                "you judged by the slowest step: that asks for every step, stricter than 90 %",
                "take the 90th percentile",
            ),
            (
                _fits(samples, budget, 0.0, p90),
                "the kinematics are missing: the solver shares the step with them",
                "add kinematics_ms to each sample (or subtract it from the budget)",
            ),
            (
                _fits(samples, dt, kinematics, p90),
                "the units are mixed: dt is in seconds, the samples in milliseconds",
                "compare 1000 * dt with the times in ms",
            ),
        ]
        for wrong, message, hint in mistakes:
            if got == wrong:
                fb.fail(message, hint)
                break
        else:
            fb.fail(
                "your set is not the configurations whose 90th percentile, kinematics "
                "included, fits in the step",
                "for each label: np.percentile(samples + kinematics_ms, 90) <= 1000 * dt",
            )
        return fb.done()
    return fb.done("Correct: the spread decides, not the typical step.")
