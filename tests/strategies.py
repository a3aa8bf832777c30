"""Hypothesis strategies for the degenerate stacks real robots produce.

Each strategy draws a list of :class:`~lexsdp_teach.Task` (and a box, or None) built from the
patterns that broke strict priority before it was certified: a row repeated at a lower
priority (the same joints in the CoG, pose and limit tasks), zero rows, low-rank blocks,
contradictory inequality pairs, huge inactive or ``+inf`` right-hand sides, nearly parallel rows
and rows of very different scales in one task, with and without a box (whose bounds may be
written as huge numbers for "none").
"""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from lexsdp_teach import Task

PATTERNS = (
    "random",
    "repeat",
    "zero",
    "low_rank",
    "contradiction",
    "huge_rhs",
    "inf_rhs",
    "near_parallel",
    "mixed_scale",
)


def _small_ints(draw, shape, low=-3, high=3) -> np.ndarray:
    flat = draw(
        st.lists(st.integers(low, high), min_size=int(np.prod(shape)), max_size=int(np.prod(shape)))
    )
    return np.array(flat, dtype=float).reshape(shape)


@st.composite
def equality_stacks(draw, max_n: int = 4, max_levels: int = 4) -> list[Task]:
    """Equality tasks with small integer entries (exact in rationals): random rows, rows
    repeated from a level above with another rhs, zero rows and rank-deficient blocks."""
    n = draw(st.integers(1, max_n))
    levels = draw(st.integers(1, max_levels))
    tasks, seen = [], []
    for p in range(1, levels + 1):
        kind = draw(st.sampled_from(("random", "repeat", "zero", "low_rank")))
        if kind == "repeat" and seen:
            J = seen[draw(st.integers(0, len(seen) - 1))][None, :]
        elif kind == "zero":
            J = np.zeros((1, n))
        elif kind == "low_rank":
            row = _small_ints(draw, (n,))
            J = np.vstack([row, draw(st.integers(-2, 2)) * row])
        else:
            J = _small_ints(draw, (draw(st.integers(1, 2)), n))
        rhs = _small_ints(draw, (J.shape[0],), -4, 4)
        tasks.append(Task.equality(f"eq{p}", J, rhs, priority=p))
        seen.extend(list(J))
    return tasks


@st.composite
def degenerate_stacks(draw, max_n: int = 5, max_levels: int = 4):
    """``(tasks, bounds)``: mixed equality/inequality levels drawn from :data:`PATTERNS`."""
    n = draw(st.integers(2, max_n))
    levels = draw(st.integers(1, max_levels))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    tasks, seen = [], []
    for p in range(1, levels + 1):
        for j in range(draw(st.integers(1, 2))):
            pattern = draw(st.sampled_from(PATTERNS))
            inequality = draw(st.booleans())
            rows = rng.normal(size=(int(rng.integers(1, 3)), n))
            rhs = rng.normal(size=rows.shape[0])
            if pattern == "repeat" and seen:
                rows = seen[int(rng.integers(len(seen)))][None, :] * rng.choice([-1.0, 1.0, 2.0])
                rhs = rng.normal(size=1)
            elif pattern == "zero":
                rows[0] = 0.0
            elif pattern == "low_rank":
                rows = np.vstack([rows[0], 3.0 * rows[0]])
                rhs = rng.normal(size=2)
            elif pattern == "contradiction":
                rows = np.vstack([rows[0], -rows[0]])
                rhs = np.array([-1.0, -1.0])  # c x <= -1 and c x >= 1
                inequality = True
            elif pattern in ("huge_rhs", "inf_rhs"):
                rhs = rhs.copy()
                rhs[0] = np.inf if pattern == "inf_rhs" else 10.0 ** rng.integers(9, 21)
                inequality = True
            elif pattern == "near_parallel":
                rows = np.vstack([rows[0], rows[0] + 1e-6 * rng.normal(size=n)])
                rhs = rng.normal(size=2)
            elif pattern == "mixed_scale":
                rows = np.vstack([1e6 * rows[0], 1e-6 * rng.normal(size=n)])
                rhs = np.array([1e6 * rhs[0], 1e-6 * rng.normal()])
            name = f"{'in' if inequality else 'eq'}{p}.{j}"
            make = Task.inequality if inequality else Task.equality
            tasks.append(make(name, rows, rhs, priority=p))
            seen.extend(list(rows))
    box = draw(st.sampled_from(("none", "box", "huge")))
    if box == "none":
        bounds = None
    elif box == "box":
        bounds = (-2.0, 2.0)
    else:  # "no bound" written as a big number, DAQP's and LexLS's habits
        bounds = (np.full(n, -1e30), np.where(np.arange(n) % 2, 1e12, 2.0))
    return tasks, bounds
