r"""Checkers for the exercises of notebook 11 (how fast is a control step?).

Also the loader of the stored benchmark results the notebook reads.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ._feedback import Feedback, Verdict

__all__ = ["RESULTS", "load_results", "within_budget", "check_merge_copies",
           "check_epigraph_sizes", "check_real_time"]

RESULTS = Path(__file__).resolve().parents[2] / "benchmarks" / "results" / "bench_step.json"
"""Where ``benchmarks/bench_step.py`` writes its results."""


def load_results(path=None) -> dict:
    """Return the stored benchmark results (a dict with ``meta``, ``stacks``, ``results``)."""
    with open(RESULTS if path is None else path, encoding="utf-8") as handle:
        return json.load(handle)


def within_budget(results: dict, stack: str, budget_ms: float) -> set[str]:
    """Labels of the configurations whose median step on ``stack`` took at most ``budget_ms``."""
    return {r["label"] for r in results["results"]
            if r["stack"] == stack and r.get("median_ms", np.inf) <= budget_ms}


# ---------------------------------------------------------------------------- exercise 1
def _as_system(out, n_cols, fb):
    try:
        C, d = out
        C = np.atleast_2d(np.asarray(C, dtype=float))
        d = np.asarray(d, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        fb.fail("merge_copies must return a pair (C_merged, d_merged)",
                "return two arrays: the distinct rows and one bound per row")
        return None
    if C.shape[1:] != (n_cols,) or C.shape[0] != d.size:
        fb.fail(f"the result has shapes {C.shape} and {d.shape}",
                f"C_merged needs {n_cols} columns and one row per entry of d_merged")
        return None
    return C, d


def _bounds_by_row(C, d) -> dict:
    out: dict[bytes, float] = {}
    for row, bound in zip(np.asarray(C, float) + 0.0, np.asarray(d, float), strict=True):
        key = row.tobytes()
        out[key] = min(bound, out.get(key, np.inf))
    return out


def check_merge_copies(merge_copies) -> Verdict:
    r"""Check a function that merges identical rows of :math:`C y \le d`.

    ``merge_copies(C, d)`` takes ``C`` of shape ``(m, n)`` and ``d`` of shape ``(m,)`` and must
    return ``(C_merged, d_merged)``: each distinct row of ``C`` once (any order), with the
    *smallest* bound among its copies, so that the feasible set is unchanged.
    """
    fb = Feedback("merging copies of a row")
    if not callable(merge_copies):
        fb.fail("pass your function, not its result", "check_merge_copies(merge_copies)")
        return fb.done()
    rng = np.random.default_rng(11)
    n = 3
    eye = np.eye(n)
    cases = [
        ("the box, limit and velocity rows of three joints",
         np.vstack([eye, -eye, eye, -eye, eye[:1]]), rng.uniform(0.5, 3.0, 13)),
        ("rows that are all different", rng.normal(size=(4, n)), rng.normal(size=4)),
        ("a row written once with 0.0 and once with -0.0",
         np.array([[1.0, 0.0, 0.0], [1.0, -0.0, 0.0]]), np.array([2.0, 1.0])),
    ]
    for what, C, d in cases:
        try:
            out = merge_copies(C.copy(), d.copy())
        except Exception as exc:  # the student's code may raise anything
            fb.fail(f"on {what}, your function raised {type(exc).__name__}: {exc}")
            continue
        system = _as_system(out, n, fb)
        if system is None:
            break
        want, got = _bounds_by_row(C, d), _bounds_by_row(*system)
        if len(system[0]) != len(want):
            if len(system[0]) > len(want):
                fb.fail(f"on {what}: {len(system[0])} rows left, {len(want)} are distinct",
                        "copies remain: compare whole rows (np.unique(..., axis=0) or the "
                        "rows' bytes); 0.0 and -0.0 are the same number but not the same "
                        "bytes, so add 0.0 first")
            else:
                fb.fail(f"on {what}: only {len(system[0])} rows left, {len(want)} are "
                        "distinct", "rows that differ in any entry must all stay")
            continue
        if set(got) != set(want):
            fb.fail(f"on {what}: the rows are not those of C", "keep the rows themselves")
            continue
        wrong = [k for k in want if not np.isclose(got[k], want[k])]
        if wrong:
            larger = all(got[k] > want[k] for k in wrong)
            fb.fail(f"on {what}: {len(wrong)} bound(s) differ from the tightest copy",
                    "keep the smallest right-hand side: the largest one would let y violate "
                    "the other copies" if larger else "each bound is the minimum over the "
                    "row's copies")
    return fb.done("Correct: the same feasible set with fewer rows, so a smaller KKT system.")


# ---------------------------------------------------------------------------- exercise 2
def _sizes(r_e: int, r_i: int) -> tuple[int, int, int]:
    order = 1 + r_e + r_i
    return order, order * (order + 1) // 2, r_e + r_i


def check_epigraph_sizes(sizes) -> Verdict:
    r"""Check ``sizes(r_e, r_i) -> (order, svec_entries, blocks)`` for the epigraph LMI.

    For a level with ``r_e`` equality rows and ``r_i`` inequality rows (each with a slack):
    the order of the epigraph block :math:`M` of (83)-(84), the number of entries of its
    scaled triangle (what a PSD cone of that order takes), and the number of :math:`2\times 2`
    blocks chordal decomposition splits it into.
    """
    fb = Feedback("size of the epigraph LMI")
    if not callable(sizes):
        fb.fail("pass your function, not its result", "check_epigraph_sizes(sizes)")
        return fb.done()
    for r_e, r_i in ((6, 0), (0, 12), (2, 1), (100, 0)):
        want = _sizes(r_e, r_i)
        try:
            got = tuple(int(v) for v in sizes(r_e, r_i))
        except Exception as exc:  # the student's code may raise anything
            fb.fail(f"sizes({r_e}, {r_i}) raised {type(exc).__name__}: {exc}",
                    "return three integers")
            return fb.done()
        if len(got) != 3:
            fb.fail(f"sizes({r_e}, {r_i}) returned {len(got)} values, expected 3")
            return fb.done()
        order, svec, blocks = got
        if order != want[0]:
            hint = ("the block also has the row and column of gamma"
                    if order == r_e + r_i else
                    "each equality row and each slack is one residual r_k: M = [[gamma, "
                    "r^T], [r, I]]")
            fb.fail(f"sizes({r_e}, {r_i}): order {order}, expected {want[0]}", hint)
        elif svec != want[1]:
            hint = ("a symmetric matrix is stored by its upper triangle, not all "
                    "order^2 entries" if svec == order * order else
                    "the triangle of an order-m matrix has m (m + 1) / 2 entries")
            fb.fail(f"sizes({r_e}, {r_i}): {svec} triangle entries, expected {want[1]}", hint)
        elif blocks != want[2]:
            hint = ("M is an arrow: gamma is linked to every r_k, the r_k not to each "
                    "other, so its cliques are the pairs {gamma, r_k}"
                    if blocks in (0, 1) else "one 2x2 block [[gamma_k, r_k], [r_k, 1]] per "
                    "residual r_k")
            fb.fail(f"sizes({r_e}, {r_i}): {blocks} blocks, expected {want[2]}", hint)
    if fb.ok:
        order, svec, _ = _sizes(100, 0)
        fb.note(f"the acceleration level at n = 100: one {order} x {order} cone with {svec} "
                "entries, or 100 blocks of 3 entries each")
    return fb.done("Correct.")


# ---------------------------------------------------------------------------- exercise 3
def check_real_time(answer: Iterable[str], *, stack: str = "synthetic n=100",
                    budget_ms: float = 10.0, results: dict | None = None) -> Verdict:
    r"""Check the set of configurations that fit a control-step budget in the stored results.

    ``answer``: the labels (``results["results"][i]["label"]``) of the configurations whose
    median step on ``stack`` took at most ``budget_ms`` (10 ms: a 100 Hz loop).
    """
    fb = Feedback(f"configurations within {budget_ms:g} ms on {stack}")
    results = load_results() if results is None else results
    want = within_budget(results, stack, budget_ms)
    if isinstance(answer, str) or not isinstance(answer, Iterable):
        fb.fail("give a set (or list) of configuration labels",
                "e.g. {r['label'] for r in results['results'] if ...}")
        return fb.done()
    got = set(answer)
    labels = {r["label"] for r in results["results"] if r["stack"] == stack}
    unknown = sorted(got - labels)
    if unknown:
        fb.fail(f"unknown labels {unknown}", f"the labels on this stack are {sorted(labels)}")
        return fb.done()
    missing, extra = sorted(want - got), sorted(got - want)
    if missing:
        fb.fail(f"missing {missing}", "compare each row's median_ms with the budget")
    if extra:
        skipped = [e for e in extra if "median_ms" not in next(
            r for r in results["results"] if r["stack"] == stack and r["label"] == e)]
        fb.fail(f"too slow or not run: {extra}",
                "rows without a median were skipped or failed: they do not count"
                if skipped else "their median is above the budget")
    if fb.ok:
        fb.note("none of them solves an SDP" if not any("sdp" in w for w in want) else
                "an SDP fits: check the ratio to the reference too")
    return fb.done("Correct.")
