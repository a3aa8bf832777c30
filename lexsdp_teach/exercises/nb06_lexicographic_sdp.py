r"""Checkers for the exercises of notebook 06, the lexicographic SDP (thesis 3.2, Algorithm 1).

All three exercises use the stack of :func:`exercise_stack` (three unknowns, three levels):

* :func:`check_locked_rows` — which rows of the inequality task ``"box"`` are locked as
  equalities after level 2 (Algorithm 1, lines 12-15);
* :func:`check_dof` — how many free directions are left after each level;
* :func:`check_hard_rows` — the hard rows (86) that level 3 receives, written in the level's
  SDP unknown :math:`z = [x;\, w;\, \gamma]` in the original unknowns (``eliminate=False``).
"""

from __future__ import annotations

import numpy as np

from .. import Task, build_level_sdp, solve
from ._feedback import Feedback, Verdict, as_array, close, missing, numbers

__all__ = ["exercise_stack", "check_locked_rows", "check_dof", "check_hard_rows"]


def exercise_stack() -> list[Task]:
    r"""Return the stack of the exercises, :math:`x \in \mathbb{R}^3`.

    * priority 1, equality ``target``: :math:`x_1 + x_2 = 2`;
    * priority 2, inequality ``box`` (4 rows): :math:`x_1 \le 0.5`, :math:`x_2 \le 0.5`,
      :math:`-x_1 \le 0`, :math:`x_1 - x_2 \le 0`;
    * priority 3, equality ``lift``: :math:`x_3 = 1`, and inequality ``low``:
      :math:`x_3 \le 0.5`.
    """
    return [
        Task.equality("target", [[1.0, 1.0, 0.0]], [2.0], priority=1),
        Task.inequality("box", [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0],
                                [1.0, -1.0, 0.0]], [0.5, 0.5, 0.0, 0.0], priority=2),
        Task.equality("lift", [[0.0, 0.0, 1.0]], [1.0], priority=3),
        Task.inequality("low", [[0.0, 0.0, 1.0]], [0.5], priority=3),
    ]


def _as_index_set(fb: Feedback, rows, n_rows: int) -> set[int] | None:
    try:
        vals = [int(r) for r in np.atleast_1d(np.asarray(rows)).reshape(-1)]
    except (TypeError, ValueError):
        fb.fail("give the row indices as a list of integers, e.g. [0, 2]")
        return None
    if any(v < 0 or v >= n_rows for v in vals):
        fb.fail(f"row indices run from 0 to {n_rows - 1}")
        return None
    return set(vals)


def check_locked_rows(rows) -> Verdict:
    r"""Check which rows of ``box`` (0-based) are locked as equalities after level 2.

    Parameters
    ----------
    rows
        A list of row indices, e.g. ``[0, 3]``; ``[]`` if none.

        Whether the set of rows is right.
    """
    fb = Feedback("nb06, exercise 1: which rows are locked")
    if missing(fb, rows):
        return fb.done()
    got = _as_index_set(fb, rows, 4)
    if got is None:
        return fb.done()
    sol = solve(exercise_stack(), method="lexsdp")
    lv = sol.level(2)
    locked = set(int(i) for i in lv.locked_rows["box"])
    kept = set(int(i) for i in lv.kept_rows["box"])
    res = exercise_stack()[1].residual(sol.x)
    active = {int(i) for i in np.flatnonzero(np.abs(res) <= 1e-7)}
    if got == locked:
        return fb.done(f"Correct: rows {sorted(locked)} are violated at the level's optimum "
                       f"(slacks {np.round(lv.slacks['box'], 4)}) and locked; rows "
                       f"{sorted(kept)} hold and stay as hard inequalities.")
    if got == kept:
        fb.fail("you listed the rows that are kept, not the ones that are locked",
                "a row is locked (c x = c x*) when it is violated at the level's optimum")
    elif got == locked | active:
        fb.fail(f"rows {sorted(active)} hold with equality at the optimum: they are satisfied, "
                "so they are kept as hard inequalities, not locked",
                "Algorithm 1 line 12 as printed tests C x < d strictly; a row on its boundary "
                "has zero slack and is kept (2.4.2: only violated rows become equalities)")
    elif got < locked:
        fb.fail(f"rows {sorted(locked - got)} are violated too",
                "with x1 + x2 = 2 locked, x1 <= 0.5 and x2 <= 0.5 cannot both hold; minimise "
                "the sum of squared violations along the line")
    else:
        fb.fail(f"rows {sorted(got - locked)} hold at the optimum and are not locked",
                "find the level's optimum on x1 + x2 = 2 and evaluate every row's residual")
    return fb.done()


def check_dof(dofs) -> Verdict:
    r"""Check the number of free directions left after each of the three levels.

    These are the ``dof_after`` counts of the null-space elimination.

    Parameters
    ----------
    dofs
        Three non-negative integers.

        Whether the counts are right.
    """
    fb = Feedback("nb06, exercise 2: the shrinking freedom")
    arr = numbers(fb, dofs, 3, "three counts, one per level", "your list of free directions")
    if arr is None:
        return fb.done()
    sol = solve(exercise_stack(), method="lexsdp")
    ref = np.array([lv.dof_after for lv in sol.levels], dtype=float)
    if close(arr, ref, 1e-9):
        return fb.done(f"Correct: {ref.astype(int).tolist()} (from 3 unknowns).")
    if np.any(arr < 0):
        fb.fail("a count is negative",
                "locking rows that depend on rows already locked removes no freedom: the "
                "count is 3 minus the rank of all locked rows")
    if arr[0] != ref[0]:
        fb.fail(f"after level 1: {arr[0]:g} free directions is wrong",
                "one equality row (of rank 1) is locked")
    if arr[1] != ref[1]:
        if arr[1] == arr[0]:
            fb.fail("after level 2 you left the freedom unchanged",
                    "the violated rows of an inequality level are locked as equalities, so "
                    "they remove freedom")
        else:
            fb.fail(f"after level 2: {arr[1]:g} is wrong",
                    "count the rank of all locked rows so far: x1 + x2 = 2 and the two "
                    "violated box rows x1 = c1, x2 = c2 — are they independent?")
    if arr[2] != ref[2]:
        fb.fail(f"after level 3: {arr[2]:g} is wrong",
                "level 3's equality x3 = 1 is locked; its violated row x3 <= 0.5 is locked "
                "too, in the same direction")
    return fb.done()


def check_hard_rows(G, h) -> Verdict:
    r"""Check the hard rows (86) of level 3, :math:`[C,\; 0]\, z - d \le 0`.

    The unknown is :math:`z = [x_1, x_2, x_3, w, \gamma]`; one row per inequality row kept
    from levels 1-2.

    Parameters
    ----------
    G
        The rows, shape ``(s, 5)``.
    h
        Their right-hand sides, shape ``(s,)`` (the row reads ``G[k] @ z <= h[k]``).

        Whether the rows are right (any order).
    """
    fb = Feedback("nb06, exercise 3: the hard rows (86) of level 3")
    if missing(fb, G, h):
        return fb.done()
    sol = solve(exercise_stack(), method="lexsdp", eliminate=False, keep_problems=True)
    sdp = build_level_sdp(sol.level(3).problem)
    G_ref = sdp.G[sdp.n_slack_rows:]
    h_ref = sdp.h[sdp.n_slack_rows:]
    n_var = sdp.n_var
    G = as_array(fb, G, None, "G")
    h = as_array(fb, h, None, "h")
    if G is None or h is None:
        return fb.done()
    G = np.atleast_2d(G)
    h = np.atleast_1d(h).reshape(-1)
    if G.shape[1] != n_var:
        if G.shape[1] == 3:
            fb.fail("G has 3 columns: the rows are written in x only",
                    "(86) pads with zeros for the level's slack w and for gamma: "
                    "z = [x1, x2, x3, w, gamma], 5 columns")
        else:
            fb.fail(f"G has {G.shape[1]} columns, expected {n_var}",
                    "z = [x; w; gamma]: 3 unknowns, 1 slack (level 3 has one inequality row), "
                    "gamma")
        return fb.done()
    if G.shape[0] != h.size:
        fb.fail(f"G has {G.shape[0]} rows but h has {h.size} entries")
        return fb.done()
    if np.any(np.abs(G[:, 3:]) > 1e-12):
        fb.fail("some hard row has a nonzero coefficient on w or gamma",
                "hard rows carry no slack: the block of (86) over w and gamma is zero")
    box = exercise_stack()[1]
    locked = sol.level(2).locked_rows["box"]
    pairs = {tuple(np.round(np.append(r, v), 9)) for r, v in zip(G, h, strict=True)}
    ref_pairs = {tuple(np.round(np.append(r, v), 9)) for r, v in zip(G_ref, h_ref, strict=True)}
    locked_pairs = {tuple(np.round(np.concatenate([box.J[i], [0.0, 0.0], [box.rhs[i]]]), 9))
                    for i in locked}
    if pairs == ref_pairs and G.shape[0] == G_ref.shape[0]:
        return fb.done(f"Correct: the rows {sorted(int(i) for i in sol.level(2).kept_rows['box'])}"
                       " of box, padded with zeros for w and gamma.")
    if pairs & locked_pairs:
        fb.fail("you included box rows that were violated at level 2",
                "violated rows are locked as equalities (they go into E, g), not into the "
                "hard inequalities")
    absent = ref_pairs - pairs
    if absent and fb.ok:
        fb.fail(f"{len(absent)} kept row(s) are missing or have a wrong right-hand side",
                "every row of box that holds at level 2's optimum is kept, each with its own "
                "right-hand side d_k")
    extra = pairs - ref_pairs - locked_pairs
    if extra and fb.ok:
        fb.fail(f"{len(extra)} row(s) are not kept inequality rows",
                "level 1 is an equality level: its row is locked, not kept")
    if fb.ok:
        fb.fail("the rows do not match (check duplicates)")
    return fb.done()
