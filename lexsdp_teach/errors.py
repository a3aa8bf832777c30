r"""Exceptions raised by :mod:`lexsdp_teach`.

Every exception names what failed (the task, the priority level) and says what to do about it.
Where a level problem was being solved, the exception carries it in ``.problem`` so it can be
printed and inspected.
"""

from __future__ import annotations

from typing import Any


class LexError(Exception):
    r"""Base class of every error of the package.

    Parameters
    ----------
    message
        What went wrong (kept as :attr:`message`, without the task, level and hint).
    task
        Name of the task concerned, if any.
    level
        Priority of the level concerned, if any.
    hint
        What to do about it.
    problem
        The level problem (or other data) that failed, for inspection.
    """

    def __init__(
        self,
        message: str,
        *,
        task: str | None = None,
        level: int | None = None,
        hint: str | None = None,
        problem: Any = None,
    ) -> None:
        self.message = message
        self.task = task
        self.level = level
        self.hint = hint
        self.problem = problem
        where = []
        if task is not None:
            where.append(f"task {task!r}")
        if level is not None:
            where.append(f"priority level {level}")
        text = (", ".join(where) + ": " if where else "") + message
        if hint:
            text += f" -> {hint}"
        super().__init__(text)


class TaskError(LexError, ValueError):
    """A task is malformed: wrong shape, NaN or inf, bad kind, bad priority or weight."""


class StackError(LexError, ValueError):
    """The task stack as a whole is malformed: empty, duplicate names, mismatched columns."""


class MethodError(LexError, ValueError):
    """The method cannot handle this stack or option (e.g. an inequality given to ``"ls"``)."""


class InfeasibleError(LexError):
    """The hard constraints (bounds, hard inequalities, levels above) admit no solution."""


class SolverError(LexError):
    """The numerical solver did not return a solution; ``.status`` holds its status."""

    def __init__(self, message: str, *, status: str | None = None, **kwargs: Any) -> None:
        self.status = status
        super().__init__(message, **kwargs)


class BackendNotAvailableError(LexError, ImportError):
    """The backend's Python package is not installed; the message names the extra to install."""
