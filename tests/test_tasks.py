import numpy as np
import pytest

from lexsdp_teach import InfeasibleError, Kind, StackError, Task, TaskError, group_levels
from lexsdp_teach.tasks import MAX_MAGNITUDE, check_bounds


def test_constructors_and_shapes():
    t = Task.equality("track", np.ones((2, 3)), [1.0, 2.0], priority=2)
    assert t.kind is Kind.EQUALITY and t.priority == 2 and t.rows == 2 and t.n == 3
    u = Task.inequality("limits", [1.0, 0.0, 0.0], 3.0, priority=1)
    assert u.kind is Kind.INEQUALITY and u.J.shape == (1, 3) and u.rhs.shape == (1,)
    x = np.array([4.0, 0.0, 0.0])
    assert u.violation(x)[0] == pytest.approx(1.0)
    assert u.violation(-x)[0] == 0.0
    assert t.with_priority(5).priority == 5


def test_task_is_immutable():
    t = Task.equality("a", np.eye(2), [0.0, 0.0])
    with pytest.raises(ValueError):
        t.J[0, 0] = 3.0


@pytest.mark.parametrize(
    "J, rhs, match",
    [
        (np.ones((2, 3)), [1.0], "rhs has 1 entries? but J has 2 rows|rhs has 1 entry but J has 2"),
        (np.ones((2, 3)), [1.0, 2.0, 3.0], "rhs has 3 entries but J has 2 rows"),
        (np.ones((2, 3, 1)), [1.0, 2.0], "2-D array"),
        (np.array([[1.0, np.nan]]), [0.0], "NaN or inf"),
        (np.array([[1.0, np.inf]]), [0.0], "NaN or inf"),
        (np.array([[1.0, 2.0]]), [np.nan], "rhs contains NaN"),
        (np.zeros((0, 3)), [], "at least one row"),
        ("abc", [0.0], "not numeric"),
    ],
)
def test_bad_task_data_names_the_task(J, rhs, match):
    with pytest.raises(TaskError, match=match) as err:
        Task.equality("my task", J, rhs, priority=3)
    assert "my task" in str(err.value) and err.value.task == "my task"


@pytest.mark.parametrize("priority", [0, -1, 1.5, True, "1", None])
def test_priority_must_be_positive_integer(priority):
    with pytest.raises(TaskError, match="priority must be a positive integer"):
        Task.equality("t", [1.0], [0.0], priority=priority)


@pytest.mark.parametrize("weight", [0.0, -1.0, np.nan, np.inf, "big"])
def test_bad_weight(weight):
    with pytest.raises(TaskError, match="weight"):
        Task.equality("t", [1.0], [0.0], weight=weight)


def test_bad_kind_and_name():
    with pytest.raises(TaskError, match="kind"):
        Task("t", [1.0], [0.0], kind="soft")
    with pytest.raises(TaskError, match="name"):
        Task.equality("", [1.0], [0.0])


def test_group_levels_stacks_rows_by_priority():
    tasks = [
        Task.equality("b", np.ones((2, 3)), [1.0, 2.0], priority=3),
        Task.inequality("a", np.eye(3), [1.0, 1.0, 1.0], priority=1),
        Task.inequality("c", np.ones((1, 3)), [0.5], priority=3),
        Task.equality("d", np.ones((1, 3)), [0.0], priority=3),
    ]
    levels = group_levels(tasks)
    assert [lv.priority for lv in levels] == [1, 3]
    lv = levels[1]
    assert lv.names == ("b", "c", "d")
    assert lv.E.shape == (3, 3) and lv.C.shape == (1, 3)
    np.testing.assert_array_equal(lv.eq_owner, [0, 0, 2])
    np.testing.assert_array_equal(lv.in_owner, [1])
    assert "priority 3" in lv.describe()


def test_stack_errors():
    with pytest.raises(StackError, match="empty"):
        group_levels([])
    with pytest.raises(StackError, match="columns") as err:
        group_levels(
            [
                Task.equality("a", np.eye(3), np.zeros(3)),
                Task.equality("b", np.eye(2), np.zeros(2), priority=2),
            ]
        )
    assert err.value.task == "b" and err.value.level == 2
    with pytest.raises(StackError, match="two tasks are named 'a'"):
        group_levels(
            [
                Task.equality("a", np.eye(2), np.zeros(2)),
                Task.inequality("a", np.eye(2), np.zeros(2), priority=2),
            ]
        )
    with pytest.raises(StackError, match="not a Task"):
        group_levels([np.eye(2)])


def test_bounds_checks():
    lo, hi = check_bounds((-1.0, [1.0, 2.0]), 2)
    np.testing.assert_array_equal(lo, [-1.0, -1.0])
    np.testing.assert_array_equal(hi, [1.0, 2.0])
    with pytest.raises(InfeasibleError, match="lower\\[1\\] = 3 > upper\\[1\\] = 2"):
        check_bounds(([0.0, 3.0], [1.0, 2.0]), 2)
    with pytest.raises(StackError, match="3 entries"):
        check_bounds(([0, 0, 0], 1.0), 2)
    with pytest.raises(StackError, match="NaN"):
        check_bounds((np.nan, 1.0), 2)
    with pytest.raises(StackError, match="pair"):
        check_bounds(1.0, 2)
    assert check_bounds(None, 3) is None


def test_complex_input_is_rejected_by_name():
    with pytest.raises(TaskError, match="'c'.*J is complex") as info:
        Task.equality("c", np.array([[1.0 + 1j, 0.0]]), [0.0])
    assert "not numeric" not in str(info.value) and "np.real" in str(info.value)
    with pytest.raises(TaskError, match="rhs is complex"):
        Task.equality("c", [[1.0, 0.0]], np.array([1j]))
    with pytest.raises(StackError, match="lower bound is complex"):
        check_bounds((np.array([1j, 0.0]), 1.0), 2)


def test_infinite_rhs():
    free = Task.inequality("no bound", [[1.0, 0.0], [0.0, 1.0]], [np.inf, 1.0])
    assert free.rhs[0] == np.inf
    with pytest.raises(TaskError, match="-inf"):
        Task.inequality("never", [[1.0, 0.0]], [-np.inf])
    with pytest.raises(TaskError, match="only an inequality"):
        Task.equality("eq", [[1.0, 0.0]], [np.inf])


def test_entries_beyond_the_magnitude_limit_are_refused_by_name():
    huge = 10.0 * MAX_MAGNITUDE
    with pytest.raises(TaskError, match=r"task 'j'.*row 0, column 1.*beyond") as info:
        Task.equality("j", [[1.0, -huge]], [1.0])
    assert "divide its J and rhs" in str(info.value)
    with pytest.raises(TaskError, match=r"task 'b'.*rhs entry 1.*beyond"):
        Task.equality("b", np.eye(2), [1.0, huge])
    with pytest.raises(TaskError, match=r"task 'ub'.*write \+inf"):
        Task.inequality("ub", [[1.0, 0.0]], [huge])  # a huge number for "no bound"
    with pytest.raises(TaskError, match="beyond"):
        Task.inequality("lb", [[1.0, 0.0]], [-huge])
    edge = Task.equality("edge", [[MAX_MAGNITUDE, 0.0]], [-MAX_MAGNITUDE])
    assert edge.J[0, 0] == MAX_MAGNITUDE


def test_box_bounds_beyond_the_magnitude_limit_are_no_bounds():
    huge = 10.0 * MAX_MAGNITUDE
    lower, upper = check_bounds((-huge, [1.0, huge]), 2)
    assert lower.tolist() == [-np.inf, -np.inf] and upper.tolist() == [1.0, np.inf]
    with pytest.raises(StackError, match="beyond what double precision"):
        check_bounds(([0.0, huge], np.inf), 2)  # x_1 >= huge: no admissible point


@pytest.mark.parametrize(
    "bounds", [5.0, "wide", (1.0, 2.0, 3.0), {"lower": 1}, (None, 1.0), (np.array([1j, 0.0]), 1.0)]
)
def test_bounds_of_the_wrong_type(bounds):
    with pytest.raises(StackError):
        check_bounds(bounds, 2)


def test_rows_of_round_off_are_zero_for_the_levels():
    """A Jacobian row at a singular configuration is cos(pi/2) = 6e-17 times the task's other
    entries: the levels read it as zero (the task keeps its own J); a row in other units (1e-6
    next to 1e6: 1e-12 apart) stays a row, and so does a task whose only row is small."""
    from lexsdp_teach.tasks import ROW_ROUNDOFF, solver_rows

    row = np.array([0.3, -0.2, 0.5])
    singular = Task.equality("cog", [row, 6e-17 * row], [0.0, 0.1])
    units = Task.equality("mixed", [1e6 * row, 1e-6 * row[::-1]], [1.0, 1.0], priority=2)
    alone = Task.inequality("small", [1e-17 * row], [1.0], priority=3)
    J = solver_rows([singular, units, alone])
    assert J[0][1].tolist() == [0.0, 0.0, 0.0] and J[0][0].tolist() == row.tolist()
    assert J[1] is units.J and J[2] is alone.J
    assert singular.J[1].any()  # the task itself is unchanged
    (level, *_) = group_levels([singular, units, alone])
    assert not level.E[1].any()
    assert 1e-12 > ROW_ROUNDOFF
