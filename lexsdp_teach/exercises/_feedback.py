r"""Shared feedback helpers for the exercise checkers.

A checker builds a :class:`Feedback`, records what is wrong with the answer using the helpers
below and ends with :meth:`Feedback.done`. Each helper that can find a problem records it on
the :class:`Feedback` and returns ``None`` (or ``False``), so a checker stops with::

    out = call(fb, func, q, returns="a (3, 3) array")
    if not fb.ok:
        return fb.done()
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Sequence
from numbers import Integral
from types import CodeType, FrameType

import numpy as np
from numpy.typing import ArrayLike

from ..tasks import Task

__all__ = [
    "Verdict",
    "Feedback",
    "as_array",
    "call",
    "call_own",
    "multiple_choice",
    "close",
    "compare",
    "derived",
    "fresh_rng",
    "missing",
    "numbers",
    "priority_table",
    "task_list",
]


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

    def done(self, success: str = "Correct.") -> Verdict:
        """Print the verdict and findings; return whether the answer passed."""
        lines = [f"[{self.exercise}] " + (success if self.ok else "Not yet.")]
        lines += [f"  - {p}" for p in self.problems]
        lines += [f"  * {n}" for n in self.notes]
        print("\n".join(lines))
        return Verdict(self.ok)


class Verdict:
    """The outcome of a check: true when the answer passed.

    It behaves as a bool (``if check(...):``, ``assert check(...)``); in a notebook it shows
    nothing more, since the feedback was printed already.
    """

    def __init__(self, ok: bool) -> None:
        self.ok = bool(ok)

    def __bool__(self) -> bool:
        return self.ok

    def __eq__(self, other: object) -> bool:
        return self.ok == bool(other)

    def __hash__(self) -> int:
        return hash(self.ok)

    def __repr__(self) -> str:
        return f"Verdict({self.ok})"

    def _ipython_display_(self) -> None:
        """Display nothing: the checker has printed its feedback."""


def fresh_rng(exercise: int) -> np.random.Generator:
    r"""Return a generator with fresh entropy, for the draws of one exercise.

    Every call draws anew, so a number copied from an earlier run fits no later one. A module
    binds it as ``_rng`` and calls ``_rng(k)`` for exercise ``k``, so that a test can make the
    draws of each exercise reproducible with ``monkeypatch.setattr(ex, "_rng", ...)``.

    Parameters
    ----------
    exercise : int
        The exercise's number in its notebook (for a test's replacement only).

    Returns
    -------
    numpy.random.Generator
    """
    return np.random.default_rng()


def as_array(
    fb: Feedback, value: object, shape: tuple[int, ...] | None = None, name: str = "answer"
) -> np.ndarray | None:
    """Convert ``value`` to a float array.

    Records a problem (and returns None) when the conversion fails, the shape is wrong or the
    values are not finite.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        fb.fail(
            f"{name} is not a numeric array (got {type(value).__name__})",
            "return a numpy array or a list of numbers",
        )
        return None
    if shape is not None and arr.shape != shape:
        fb.fail(
            f"{name} has shape {arr.shape}, expected {shape}",
            "check the number of rows (task coordinates) and columns (joints)",
        )
        return None
    if not np.all(np.isfinite(arr)):
        fb.fail(f"{name} contains NaN or inf")
        return None
    return arr


def close(a: ArrayLike, b: ArrayLike, tol: float = 1e-6) -> bool:
    """True when ``a`` and ``b`` agree to ``tol`` (absolute, max norm)."""
    return bool(np.max(np.abs(np.asarray(a, float) - np.asarray(b, float))) <= tol)


def missing(
    fb: Feedback, *values: object, hint: str = "replace None by your answer and run the cell again"
) -> bool:
    r"""Record "no answer yet" when any of ``values`` is still ``None``.

    Parameters
    ----------
    fb : Feedback
    *values
        The parts of the answer.
    hint : str
        What to give instead.

    Returns
    -------
    bool
        True when an answer is missing (the problem is recorded).
    """
    if any(v is None for v in values):
        fb.fail("no answer yet", hint)
        return True
    return False


def call(
    fb: Feedback,
    func: object,
    *args: object,
    what: str = "your function",
    returns: str | None = None,
) -> object:
    r"""Call the student's function, turning every way it can fail into feedback.

    Parameters
    ----------
    fb : Feedback
    func
        The student's answer, expected to be a function.
    *args
        Its arguments.
    what : str
        How the messages name the function.
    returns : str, optional
        What the function should return, for the hint when it returns ``None``.

    Returns
    -------
    object or None
        The function's result; ``None`` when ``func`` is not callable, raises or returns
        ``None`` (the problem is recorded).
    """
    if func is None:
        fb.fail("no answer yet", "define the function and pass it (without calling it)")
        return None
    if not callable(func):
        fb.fail(
            f"the answer is not a function (got {type(func).__name__})",
            "pass your function itself, without calling it",
        )
        return None
    try:
        out = func(*args)
    except Exception as exc:  # noqa: BLE001 - any error of the student's code is feedback
        fb.fail(
            f"{what} raised {type(exc).__name__}: {exc}",
            "run it yourself on a test input and fix the error",
        )
        return None
    if out is None:
        # a stub (``return None``) is no answer yet, not a mistake
        fb.fail(
            f"no answer yet: {what} returned None",
            "write the body of the function and return " + (returns if returns else "the result"),
        )
    return out


def _code(target: Callable) -> CodeType:
    target = getattr(target, "__func__", target)
    code = getattr(target, "__code__", None)
    if code is None:
        raise TypeError(f"{target!r} is not a Python function or method")
    return code


def call_own(
    fb: Feedback,
    func: object,
    *args: object,
    forbidden: Sequence[Callable],
    what: str = "your function",
    returns: str | None = None,
) -> object:
    r"""Call the student's function like :func:`call`, and refuse the package's own answer.

    The exercise asks the student to write the computation; calling the package function that
    does it would pass any comparison. While ``func`` runs, a profile hook watches for calls of
    the ``forbidden`` functions (however they were imported or renamed); one is a mistake of its
    own kind, reported without any number.

    Parameters
    ----------
    fb : Feedback
    func
        The student's answer, expected to be a function.
    *args
        Its arguments.
    forbidden : sequence of callable
        The package functions or methods that compute the answer, e.g.
        ``[PlanarArm.planar_jacobian]``.
    what : str
        How the messages name the function.
    returns : str, optional
        What the function should return, for the hint when it returns ``None``.

    Returns
    -------
    object or None
        The function's result; ``None`` when :func:`call` records a problem or a forbidden
        function ran (the problem is recorded).
    """
    codes = {_code(f): getattr(f, "__qualname__", repr(f)) for f in forbidden}
    seen: list[str] = []

    def watch(frame: FrameType, event: str, arg: object) -> None:  # noqa: ARG001 - setprofile's signature
        if event == "call" and frame.f_code in codes and not seen:
            seen.append(codes[frame.f_code])

    previous = sys.getprofile()
    sys.setprofile(watch)
    try:
        out = call(fb, func, *args, what=what, returns=returns)
    finally:
        sys.setprofile(previous)
    if seen:
        fb.fail(
            f"{what} calls the package's {seen[0]}: the exercise asks for your own implementation",
            "write the computation yourself with numpy; the package's function stays yours "
            "to use outside the exercises",
        )
        return None
    return out


def multiple_choice(
    fb: Feedback, choice: str | None, choices: dict[str, str], wrong: dict[str, tuple[str, str]]
) -> None:
    r"""Record what is wrong with the answer ``choice`` to a multiple-choice question.

    Parameters
    ----------
    fb : Feedback
    choice : str or None
        The student's letter, as given ("b", "(b)", " B " all read as ``"b"``).
    choices : dict of str -> str
        Every choice, letter -> text.
    wrong : dict of str -> (str, str)
        The wrong letters, each with the message and the hint it deserves; a letter of
        ``choices`` not in ``wrong`` is right.
    """
    if missing(fb, choice, hint=f"give one letter of {sorted(choices)}"):
        return
    key = str(choice).strip().lower().strip("()")
    if key not in choices:
        fb.fail(f"{choice!r} is not one of the choices {sorted(choices)}")
    elif key in wrong:
        fb.fail(*wrong[key])


def numbers(
    fb: Feedback, value: object, count: int, what: str, name: str = "your answer"
) -> np.ndarray | None:
    r"""Return ``value`` as a flat array of ``count`` finite numbers.

    Parameters
    ----------
    fb : Feedback
    value
        The answer: a number, a sequence or an array of any shape with ``count`` entries.
    count : int
        How many numbers the answer holds.
    what : str
        What is expected, e.g. ``"two numbers (K_D, K_P)"``; the messages read "give ..."
        and "expected ...".
    name : str
        How the messages name the answer.

    Returns
    -------
    numpy.ndarray or None
        Shape ``(count,)``; ``None`` when the answer is missing, not numeric, not finite or of
        another size (the problem is recorded).
    """
    if missing(fb, value, hint=f"give {what}"):
        return None
    arr = as_array(fb, value, name=name)
    if arr is None:
        return None
    if arr.size != count:
        fb.fail(f"{name} has {arr.size} numbers, expected {what}")
        return None
    return arr.reshape(-1)


def compare(
    fb: Feedback,
    answer: object,
    reference: ArrayLike,
    what: str,
    mistakes: Iterable[tuple[np.ndarray, str, str | None]] = (),
    otherwise: tuple[str, str | None] | None = None,
    *,
    atol: float = 1e-8,
    rtol: float = 1e-5,
) -> bool:
    r"""Compare an array answer with the reference and name the mistake when they differ.

    In order: a non-numeric answer, a transposed matrix, a wrong shape, then each of the
    known ``mistakes`` (of the reference's shape); the first that applies is recorded.
    Closeness is that of :func:`numpy.allclose`.

    Parameters
    ----------
    fb : Feedback
    answer
        The student's array.
    reference : array_like
        The right answer.
    what : str
        How the messages name the answer, e.g. ``"the Jacobian"``.
    mistakes : iterable of (array_like, str, str or None)
        Typical wrong answers with the message and hint each deserves, e.g.
        ``(-reference, "the sign is wrong", hint)``.
    otherwise : (str, str or None), optional
        The message and hint when the answer is none of the known mistakes; without it,
        nothing is recorded in that case and ``fb.ok`` stays true, so that the caller can
        look further.
    atol, rtol : float
        Tolerances of :func:`numpy.allclose`.

    Returns
    -------
    bool
        Whether the answer matches the reference.
    """
    ref = np.asarray(reference, dtype=float)
    arr = as_array(fb, answer, name=what)
    if arr is None:
        return False

    def same(a: np.ndarray, b: ArrayLike) -> bool:
        b = np.asarray(b, dtype=float)
        return a.shape == b.shape and np.allclose(a, b, rtol=rtol, atol=atol)

    if same(arr, ref):
        return True
    if arr.ndim == 2 and same(arr.T, ref):
        fb.fail(f"{what} is transposed", "one row per task coordinate, one column per joint")
    elif arr.shape != ref.shape:
        fb.fail(f"{what} has shape {arr.shape}, expected {ref.shape}")
    else:
        for wrong, message, hint in mistakes:
            if same(arr, wrong):
                fb.fail(message, hint)
                break
        else:
            if otherwise is not None:
                fb.fail(*otherwise)
    return False


def derived(
    fb: Feedback, answer: np.ndarray, reference: np.ndarray, what: str = "your Jacobian"
) -> bool:
    r"""Record a problem when ``answer`` matches ``reference`` only to finite-difference accuracy.

    A Jacobian written out from its derivatives agrees with the reference to round-off,
    about :math:`10^{-15}` relative; central differences agree to about :math:`10^{-10}`. An
    exercise that asks for the derivatives refuses the second.

    Parameters
    ----------
    fb : Feedback
    answer, reference : numpy.ndarray
        The student's array, already found close to the reference.
    what : str
        How the message names the answer.

    Returns
    -------
    bool
        True when the agreement is that of an exact computation (nothing is recorded).
    """
    error = float(np.max(np.abs(answer - reference)))
    if error <= 1e-12 * max(1.0, float(np.max(np.abs(reference)))):
        return True
    fb.fail(
        f"{what} agrees only to about {error:.0e}, the accuracy of finite differences",
        "finite differences are the check, not the answer: write each derivative out "
        "(the exercise asks for the formula)",
    )
    return False


def task_list(fb: Feedback, tasks: object, n: int) -> list[Task] | None:
    r"""Return the answer as a list of :class:`~lexsdp_teach.Task` with ``n`` columns each.

    Parameters
    ----------
    fb : Feedback
    tasks
        The answer: a list of tasks (or one task).
    n : int
        The number of unknowns.

    Returns
    -------
    list of Task or None
        ``None`` when the answer is missing or not such a list (the problem is recorded).
    """
    if missing(fb, tasks, hint="pass a list of Task objects"):
        return None
    if isinstance(tasks, Task):
        tasks = [tasks]
    try:
        tasks = list(tasks)
    except TypeError:
        fb.fail(f"the answer is a {type(tasks).__name__}, not a list of Task objects")
        return None
    if not tasks or not all(isinstance(t, Task) for t in tasks):
        fb.fail(
            "the list must hold Task objects only",
            "build each with Task.equality(name, J, rhs, priority=p)",
        )
        return None
    bad = [t for t in tasks if t.n != n]
    if bad:
        fb.fail(f"task {bad[0].name!r} has {bad[0].n} columns, expected {n} (one per unknown)")
        return None
    return tasks


def priority_table(
    fb: Feedback, table: object, names: Sequence[str], optional: Iterable[str] = ()
) -> dict[str, int] | None:
    r"""Return the answer as a dict task name -> priority (1 = highest) for ``names``.

    Parameters
    ----------
    fb : Feedback
    table
        The answer.
    names : sequence of str
        The tasks the table must rank.
    optional : iterable of str
        Further names the table may hold; they are left out of the result.

    Returns
    -------
    dict or None
        ``None`` when the answer is missing, not a dict, names other tasks or holds a priority
        that is not a positive integer (the problem is recorded).
    """
    hint = f"the names are {list(names)}"
    if missing(fb, table, hint=f"give a dict task name -> priority; {hint}"):
        return None
    if not isinstance(table, dict):
        fb.fail(
            f"the answer is a {type(table).__name__}, not a dict",
            "map each task name to its priority number",
        )
        return None
    absent = [n for n in names if n not in table]
    extra = sorted(set(table) - set(names) - set(optional))
    if absent:
        fb.fail(f"missing tasks {absent}", hint)
    if extra:
        fb.fail(f"unknown tasks {extra}", hint)
    if absent or extra:
        return None
    bad = [
        n
        for n in names
        if isinstance(table[n], bool) or not isinstance(table[n], Integral) or table[n] < 1
    ]
    if bad:
        fb.fail(
            f"priorities of {bad} are not positive integers",
            "use 1 for the highest level, 2 for the next, ...",
        )
        return None
    return {n: int(table[n]) for n in names}
