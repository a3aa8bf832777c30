r"""Answer checkers for the notebooks' exercises: one module per notebook.

Each checker takes the student's answer, prints feedback (what is right, what is wrong, a hint
towards the fix) and returns a :class:`~lexsdp_teach.exercises._feedback.Verdict`, true (as a
bool) when the answer is right. Example::

    from lexsdp_teach.exercises import nb01_task_jacobian as ex
    ex.check_jacobian(my_function)
"""

from ._feedback import Feedback, as_array, close

__all__ = ["Feedback", "as_array", "close"]
