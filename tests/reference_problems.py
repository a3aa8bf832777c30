"""Shared reference problems with known answers, and random stacks for property tests."""

from __future__ import annotations

import numpy as np

from lexsdp_teach import Task


def slack_example(variant: int = 1) -> list[Task]:
    """Appendix A.1, (111): x <= 3 (priority 1); 0.5 x = 2, -x + 5 <= 0, and x - 3.5 <= 0
    (variant 1) or x <= 0 (variant 2) at priority 2."""
    last = (
        Task.inequality("x - 3.5 <= 0", [1.0], [3.5], priority=2)
        if variant == 1
        else Task.inequality("x <= 0", [1.0], [0.0], priority=2)
    )
    return [
        Task.inequality("x - 3 <= 0", [1.0], [3.0], priority=1),
        Task.equality("0.5 x - 2 = 0", [0.5], [2.0], priority=2),
        Task.inequality("-x + 5 <= 0", [-1.0], [-5.0], priority=2),
        last,
    ]


def uam_like_stack(rng: np.random.Generator, n: int = 10, regularise: bool = True) -> list[Task]:
    """A stack shaped like the thesis's UAM step: 7 levels, inequalities at three of them."""
    tasks = [
        Task.inequality("obstacle", rng.normal(size=(1, n)), [-abs(rng.normal())], priority=1),
        Task.inequality(
            "joint position limits",
            np.vstack([np.eye(n)[:3], -np.eye(n)[:3]]),
            rng.normal(size=6),
            priority=2,
        ),
        Task.inequality("joint velocity limits", rng.normal(size=(4, n)), rng.normal(size=4),
                        priority=3),
        Task.equality("arm CoG", rng.normal(size=(2, n)), rng.normal(size=2), priority=4),
        Task.equality("platform pose", rng.normal(size=(4, n)), rng.normal(size=4), priority=5),
        Task.equality("EE pose", rng.normal(size=(6, n)), rng.normal(size=6), priority=6),
    ]
    if regularise:
        tasks.append(Task.equality("acceleration", np.eye(n), np.zeros(n), priority=7))
    return tasks


def random_stack(rng: np.random.Generator, n: int, levels: int, *, inequalities: bool = True,
                 regularise: bool = True) -> list[Task]:
    """Random levels of 1-3 rows each, mixing equality and inequality tasks."""
    tasks = []
    for p in range(1, levels + 1):
        for j in range(int(rng.integers(1, 3))):
            rows = int(rng.integers(1, 4))
            J = rng.normal(size=(rows, n))
            rhs = rng.normal(size=rows)
            if inequalities and rng.random() < 0.5:
                tasks.append(Task.inequality(f"in{p}.{j}", J, rhs, priority=p))
            else:
                tasks.append(Task.equality(f"eq{p}.{j}", J, rhs, priority=p))
    if regularise:
        tasks.append(Task.equality("regularisation", np.eye(n), np.zeros(n),
                                   priority=levels + 1))
    return tasks
