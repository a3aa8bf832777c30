"""The shared helpers of the checkers accept right answers and word each failure."""

import numpy as np
import pytest

from lexsdp_teach import Task
from lexsdp_teach.exercises._feedback import (
    Feedback,
    as_array,
    call,
    close,
    compare,
    derived,
    fresh_rng,
    missing,
    numbers,
    priority_table,
    task_list,
)


def text(fb):
    return "\n".join(fb.problems + fb.notes)


def test_feedback_prints_verdict_problems_and_notes(capsys):
    fb = Feedback("ex")
    assert fb.note("a remark").done("Well done.")
    assert capsys.readouterr().out == "[ex] Well done.\n  * a remark\n"
    fb.fail("wrong", "try this")
    assert not fb.done()
    assert capsys.readouterr().out == (
        "[ex] Not yet.\n  - wrong\n    Hint: try this\n  * a remark\n"
    )


def test_as_array_and_close():
    fb = Feedback("ex")
    assert as_array(fb, [[1, 2]], (1, 2)).dtype == float
    assert as_array(fb, "abc", name="J") is None
    assert "J is not a numeric array (got str)" in text(fb)
    assert as_array(Feedback("ex"), [1, 2], (3,)) is None
    assert as_array(Feedback("ex"), [np.nan]) is None
    assert close([1.0, 2.0], [1.0, 2.0 + 1e-7]) and not close(1.0, 1.1)


def test_missing():
    fb = Feedback("ex")
    assert not missing(fb, 1, [2]) and fb.ok
    assert missing(fb, 1, None, hint="give both")
    assert text(fb) == "no answer yet\n    Hint: give both"
    fb = Feedback("ex")
    missing(fb, None)
    assert "replace None by your answer" in text(fb)


def test_call_returns_the_result():
    fb = Feedback("ex")
    assert call(fb, lambda a, b: a + b, 1, 2) == 3
    assert fb.ok


@pytest.mark.parametrize(
    ("func", "kwargs", "expected"),
    [
        ("text", {}, "the answer is not a function (got str)"),
        (lambda x: 1 / 0, {}, "your function raised ZeroDivisionError: division by zero"),
        (lambda x: 1 / 0, {"what": "your builder"}, "your builder raised ZeroDivisionError"),
        (lambda x: None, {}, "no answer yet: your function returned None\n    Hint: write the"),
        (lambda x: None, {"returns": "a (2, 3) array"}, "and return a (2, 3) array"),
    ],
)
def test_call_turns_failures_into_feedback(func, kwargs, expected):
    fb = Feedback("ex")
    assert call(fb, func, 1.0, **kwargs) is None
    assert expected in text(fb)


def test_numbers_accepts_any_shape_with_the_right_count():
    fb = Feedback("ex")
    assert np.array_equal(numbers(fb, [[1, 2, 3]], 3, "three numbers"), [1.0, 2.0, 3.0])
    assert numbers(fb, 0.5, 1, "one number").shape == (1,)
    assert fb.ok


@pytest.mark.parametrize(
    ("value", "expected"),
    [
        (None, "no answer yet\n    Hint: give two numbers (a, b)"),
        ("ab", "your answer is not a numeric array"),
        ([1.0, np.inf], "your answer contains NaN or inf"),
        ([1, 2, 3], "your answer has 3 numbers, expected two numbers (a, b)"),
    ],
)
def test_numbers_failures(value, expected):
    fb = Feedback("ex")
    assert numbers(fb, value, 2, "two numbers (a, b)") is None
    assert expected in text(fb)


def test_numbers_names_the_answer():
    fb = Feedback("ex")
    numbers(fb, [1, 2], 1, "one number", name="your h")
    assert text(fb) == "your h has 2 numbers, expected one number"


REF = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])


def test_compare_accepts_the_reference_within_tolerance():
    fb = Feedback("ex")
    assert compare(fb, REF + 1e-9, REF, "J")
    assert compare(fb, REF.tolist(), REF, "J")
    assert compare(fb, 2.0 + 1e-6, 2.0, "h", rtol=1e-5)
    assert fb.ok
    assert not compare(fb, 2.0 + 1e-6, 2.0, "h", rtol=0)


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (REF.T, "J is transposed\n    Hint: one row per task coordinate, one column per joint"),
        (REF[:1], "J has shape (1, 3), expected (2, 3)"),
        ("abc", "J is not a numeric array"),
        (-REF, "the sign is wrong\n    Hint: flip it"),
        (2 * REF, "twice too large"),
        (REF + 1.0, "no idea\n    Hint: look again"),
    ],
)
def test_compare_names_the_mistake(answer, expected):
    fb = Feedback("ex")
    mistakes = [
        (-REF, "the sign is wrong", "flip it"),
        (2 * REF, "twice too large", None),
        (2 * REF, "never reached", None),
    ]
    assert not compare(fb, answer, REF, "J", mistakes, ("no idea", "look again"))
    assert expected in text(fb)
    assert len(fb.problems) == 1


def test_compare_detects_a_transposed_square_matrix():
    fb = Feedback("ex")
    A = np.array([[1.0, 2.0], [3.0, 4.0]])
    assert not compare(fb, A.T, A, "A")
    assert "A is transposed" in text(fb)


def test_compare_without_otherwise_leaves_the_diagnosis_to_the_caller():
    fb = Feedback("ex")
    assert not compare(fb, REF + 1.0, REF, "J", [(-REF, "the sign is wrong", None)])
    assert fb.ok


def right_tasks():
    return [
        Task.equality("a", [[1.0, 0.0]], [1.0], priority=1),
        Task.inequality("b", [[0.0, 1.0]], [2.0], priority=2),
    ]


def test_task_list_accepts_lists_and_one_task():
    fb = Feedback("ex")
    tasks = right_tasks()
    assert task_list(fb, tasks, 2) == tasks
    assert task_list(fb, tuple(tasks), 2) == tasks
    assert task_list(fb, tasks[0], 2) == [tasks[0]]
    assert fb.ok


@pytest.mark.parametrize(
    ("tasks", "expected"),
    [
        (None, "no answer yet\n    Hint: pass a list of Task objects"),
        (5, "the answer is a int, not a list of Task objects"),
        ([], "the list must hold Task objects only"),
        ([Task.equality("a", [[1.0, 0.0]], [1.0]), "b"], "the list must hold Task objects"),
        (
            [Task.equality("a", [[1.0, 0.0, 0.0]], [1.0])],
            "task 'a' has 3 columns, expected 2 (one per unknown)",
        ),
    ],
)
def test_task_list_failures(tasks, expected):
    fb = Feedback("ex")
    assert task_list(fb, tasks, 2) is None
    assert expected in text(fb)


NAMES = ("obstacle", "position")


def test_priority_table_accepts_integers_and_drops_optional_names():
    fb = Feedback("ex")
    table = {"obstacle": 1, "position": np.int64(2), "extra": 3}
    assert priority_table(fb, table, NAMES, optional=["extra"]) == {"obstacle": 1, "position": 2}
    assert fb.ok


@pytest.mark.parametrize(
    ("table", "expected"),
    [
        (
            None,
            "no answer yet\n    Hint: give a dict task name -> priority; the names are "
            "['obstacle', 'position']",
        ),
        ([1, 2], "the answer is a list, not a dict"),
        ({"obstacle": 1}, "missing tasks ['position']\n    Hint: the names are"),
        ({"obstacle": 1, "position": 2, "speed": 3}, "unknown tasks ['speed']"),
        ({"obstacle": 1, "position": 0}, "priorities of ['position'] are not positive integers"),
        (
            {"obstacle": True, "position": 1.0},
            "priorities of ['obstacle', 'position'] are not positive integers",
        ),
    ],
)
def test_priority_table_failures(table, expected):
    fb = Feedback("ex")
    assert priority_table(fb, table, NAMES) is None
    assert expected in text(fb)


def test_verdict_is_a_quiet_bool(capsys):
    from lexsdp_teach.exercises._feedback import Feedback, Verdict

    passed = Feedback("demo").done()
    failed = Feedback("demo").fail("wrong sign", "flip it").done()
    assert isinstance(passed, Verdict) and passed and not failed
    assert passed == True and failed == False  # noqa: E712 - comparing with bools is the point
    assert repr(failed) == "Verdict(False)" and failed._ipython_display_() is None
    assert "Hint: flip it" in capsys.readouterr().out


def test_call_own_refuses_the_package_implementation():
    import numpy as np

    from lexsdp_teach import Task, solve
    from lexsdp_teach.exercises._feedback import Feedback, call_own
    from lexsdp_teach.robots.planar import PlanarArm

    renamed = solve
    fb = Feedback("t")
    out = call_own(fb, lambda: renamed([Task.equality("a", [[1.0]], [2.0])]).x, forbidden=[solve])
    assert out is None and "calls the package's solve" in fb.problems[0]
    fb = Feedback("t")
    out = call_own(
        fb,
        lambda q: PlanarArm([1.0, 1.0]).planar_jacobian(q),
        np.zeros(2),
        forbidden=[PlanarArm.planar_jacobian],
    )
    assert out is None and "PlanarArm.planar_jacobian" in fb.problems[0]
    fb = Feedback("t")
    assert call_own(fb, lambda q: 2 * q, 3.0, forbidden=[solve]) == 6.0 and fb.ok


def test_derived_tells_a_formula_from_finite_differences():
    rng = np.random.default_rng(0)
    reference = rng.normal(size=(3, 3)) * 2.0
    fb = Feedback("x")
    assert derived(fb, reference * (1 + 1e-15), reference) and fb.ok
    fb = Feedback("x")
    assert not derived(fb, reference + 3e-10, reference)
    assert not fb.ok and "finite differences" in fb.problems[0]
    assert "3e-10" in fb.problems[0] and f"{reference[0, 0]:.3f}" not in fb.problems[0]


def test_fresh_rng_draws_anew_on_every_call():
    assert not np.array_equal(fresh_rng(1).random(4), fresh_rng(1).random(4))
