r"""Shared feedback helpers for the exercise checkers."""

from __future__ import annotations

import numpy as np

__all__ = ["Feedback", "as_array", "close"]


class Feedback:
    """Collects the findings of one check and prints them as one message.

    Use :meth:`fail` for each problem found (with a hint) and :meth:`done` at the end; the
    printed text starts with a verdict line, so it reads well in a notebook.
    """

    def __init__(self, exercise: str) -> None:
        self.exercise = exercise
        self.problems: list[str] = []
        self.notes: list[str] = []

    def fail(self, what: str, hint: str | None = None) -> Feedback:
        """Record a problem with the answer and, optionally, a hint towards fixing it."""
        self.problems.append(what + (f"\n    Hint: {hint}" if hint else ""))
        return self

    def note(self, text: str) -> Feedback:
        """Record a remark shown on success too."""
        self.notes.append(text)
        return self

    @property
    def ok(self) -> bool:
        """True when no problem was recorded."""
        return not self.problems

    def done(self, success: str = "Correct.") -> bool:
        """Print the verdict and findings; return whether the answer passed."""
        lines = [f"[{self.exercise}] " + (success if self.ok else "Not yet.")]
        lines += [f"  - {p}" for p in self.problems]
        lines += [f"  * {n}" for n in self.notes]
        print("\n".join(lines))
        return self.ok


def as_array(fb: Feedback, value, shape: tuple[int, ...] | None = None, name: str = "answer"):
    """Convert ``value`` to a float array.

    Records a problem (and returns None) when the conversion fails, the shape is wrong or the
    values are not finite.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        fb.fail(f"{name} is not a numeric array (got {type(value).__name__})",
                "return a numpy array or a list of numbers")
        return None
    if shape is not None and arr.shape != shape:
        fb.fail(f"{name} has shape {arr.shape}, expected {shape}",
                "check the number of rows (task coordinates) and columns (joints)")
        return None
    if not np.all(np.isfinite(arr)):
        fb.fail(f"{name} contains NaN or inf")
        return None
    return arr


def close(a, b, tol: float = 1e-6) -> bool:
    """True when ``a`` and ``b`` agree to ``tol`` (absolute, max norm)."""
    return bool(np.max(np.abs(np.asarray(a, float) - np.asarray(b, float))) <= tol)
