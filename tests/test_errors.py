import pytest

from lexsdp_teach.errors import (
    BackendNotAvailableError,
    InfeasibleError,
    LexError,
    MethodError,
    SolverError,
    StackError,
    TaskError,
)


def test_message_names_task_level_and_hint():
    err = TaskError("J has NaN", task="track", level=2, hint="check q", problem={"J": 1})
    text = str(err)
    assert text.startswith("task 'track', priority level 2: J has NaN")
    assert text.endswith("-> check q")
    assert err.problem == {"J": 1} and err.task == "track" and err.level == 2


def test_hierarchy_lets_callers_catch_broadly():
    for cls in (TaskError, StackError, MethodError):
        assert issubclass(cls, ValueError) and issubclass(cls, LexError)
    assert issubclass(BackendNotAvailableError, ImportError)
    assert issubclass(InfeasibleError, LexError)
    err = SolverError("stopped", status="MaxIterations", level=3)
    assert err.status == "MaxIterations" and "priority level 3" in str(err)
    with pytest.raises(LexError):
        raise InfeasibleError("no point")


def test_an_error_keeps_its_message_apart_from_where_and_what_to_do():
    from lexsdp_teach.errors import TaskError

    exc = TaskError("J has 3 columns, the stack 2", task="reach", level=2, hint="fix J")
    assert exc.message == "J has 3 columns, the stack 2"
    assert str(exc) == "task 'reach', priority level 2: J has 3 columns, the stack 2 -> fix J"
