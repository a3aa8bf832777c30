r"""Helpers for the lexsdp-teach course on prioritized (hierarchical) task control.

The public interface:

* :class:`Task` — a row block :math:`J x = b` or :math:`J x \le b` with a priority;
* :func:`solve` — one stack through ``method="ls" | "wqp" | "lexqp" | "lexsdp"``;
* :class:`Stack` — a stack kept between control steps (structure once, numbers each step);
* :class:`Solution`, :class:`LevelResult` — what came out, level by level;
* ``build_level_qp``, ``build_level_sdp``, ``build_wqp`` — the matrices a method hands to its
  solver, to print and inspect; ``solve_qp``, ``solve_sdp`` to solve them directly;
* the exceptions in :mod:`lexsdp_teach.errors`.
"""

from .api import METHODS, Stack, solve, solve_qp, solve_sdp
from .backends import available_backends
from .errors import (
    BackendNotAvailableError,
    InfeasibleError,
    LexError,
    MethodError,
    SolverError,
    StackError,
    TaskError,
)
from .lmi import build_level_sdp, qp_to_sdp
from .methods.lexqp import build_level_qp
from .methods.wqp import build_wqp
from .problems import LevelProblem, QPData, SDPData
from .solution import LevelResult, Solution
from .tasks import Kind, Task, group_levels

__all__ = [
    "METHODS",
    "BackendNotAvailableError",
    "InfeasibleError",
    "Kind",
    "LevelProblem",
    "LevelResult",
    "LexError",
    "MethodError",
    "QPData",
    "SDPData",
    "Solution",
    "SolverError",
    "Stack",
    "StackError",
    "Task",
    "TaskError",
    "available_backends",
    "build_level_qp",
    "build_level_sdp",
    "build_wqp",
    "group_levels",
    "qp_to_sdp",
    "solve",
    "solve_qp",
    "solve_sdp",
]

__version__ = "0.1.0"
