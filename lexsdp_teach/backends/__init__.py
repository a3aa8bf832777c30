r"""Solver backends: one module per solver, imported only when used.

=========  =======================  ==========================================================
backend    methods                  what it is
=========  =======================  ==========================================================
clarabel   wqp, lexqp, lexsdp       Clarabel called directly; the package assembles the cone
                                    program (for lexsdp the PSD cone of the LMI (67)) itself
cvxpy      wqp, lexqp, lexsdp       readable cvxpy models, solved by Clarabel underneath
sdpa       lexsdp                   SDPA (the solver the thesis used), via sdpa-python
daqp       lexqp                    DAQP's hierarchical least-squares solver: the whole stack
                                    in one active-set call (extra ``[daqp]``)
=========  =======================  ==========================================================

Each module offers ``solve_qp(qp, **options)`` and/or ``solve_sdp(sdp, **options)`` returning a
:class:`BackendResult`, and ``check_options(solver_options)``, which raises
:class:`~lexsdp_teach.MethodError` on a setting the solver does not have; a module that solves
the whole stack at once (``daqp``) offers ``solve_hierarchy(levels, n, bounds, ...)``
returning a :class:`HierarchyResult`. Backends know nothing of the methods: the cascade
(:mod:`lexsdp_teach.methods.cascade`) certifies what they return.
"""

from __future__ import annotations

import importlib
from collections import OrderedDict
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np

from ..errors import BackendNotAvailableError, MethodError

__all__ = [
    "BackendResult",
    "HierarchyResult",
    "BACKENDS",
    "StructureCache",
    "available_backends",
    "get_backend",
    "default_backend",
]


@dataclass
class BackendResult:
    """What a backend returns: the solution vector, a normalised status and the raw one."""

    y: np.ndarray | None
    status: str  # "solved", "almost_solved", "inaccurate" (stopped early), "infeasible", "failed"
    raw_status: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when the solver reports success and ``y`` can be used."""
        return self.status in ("solved", "almost_solved") and self.y is not None

    @property
    def usable(self) -> bool:
        """True when ``y`` is worth checking: success, or stopped early with a finite point."""
        return (
            self.status in ("solved", "almost_solved", "inaccurate")
            and self.y is not None
            and bool(np.all(np.isfinite(self.y)))
        )


@dataclass
class HierarchyResult:
    """What a one-call hierarchical backend returns: its point, whether it claims success."""

    x: np.ndarray
    ok: bool
    flag: int
    raw_status: str
    info: dict[str, Any] = field(default_factory=dict)


def solver_panicked(exc: BaseException) -> bool:
    """True for a panic inside a solver's Rust code: pyo3's PanicException, a BaseException.

    Clarabel's chordal decomposition panicked ("index out of bounds") on a few SDP levels of a
    property search; such a panic passes every ``except Exception`` up to the user.
    """
    return type(exc).__name__ == "PanicException"


class StructureCache:
    """Solver objects kept per problem structure; the least recently used is dropped first.

    A control loop solves problems of the same shapes step after step: keeping the solver built
    for a structure (and only updating its numbers) skips the setup at every later step.
    """

    def __init__(self, size: int) -> None:
        self.size = size
        self._entries: OrderedDict = OrderedDict()

    def get(self, key):
        """Return the entry kept for ``key`` (now the most recently used), or None."""
        entry = self._entries.get(key)
        if entry is not None:
            self._entries.move_to_end(key)
        return entry

    def put(self, key, entry) -> None:
        """Keep ``entry`` for ``key``, dropping the least recently used beyond ``size``."""
        self._entries[key] = entry
        self._entries.move_to_end(key)
        if len(self._entries) > self.size:
            self._entries.popitem(last=False)

    def drop(self, key) -> None:
        """Forget ``key`` (e.g. a solver whose last run failed)."""
        self._entries.pop(key, None)

    def clear(self) -> None:
        """Forget every entry."""
        self._entries.clear()

    def info(self) -> dict:
        """Return how many entries are kept, and their keys."""
        return {"size": len(self._entries), "keys": list(self._entries)}


# name -> (module, python package it needs, extra that installs it, methods)
BACKENDS: dict[str, tuple[str, str, str | None, frozenset[str]]] = {
    "clarabel": ("clarabel_", "clarabel", None, frozenset({"wqp", "lexqp", "lexsdp"})),
    "cvxpy": ("cvxpy_", "cvxpy", None, frozenset({"wqp", "lexqp", "lexsdp"})),
    "sdpa": ("sdpa_", "sdpap", "sdpa", frozenset({"lexsdp"})),
    "daqp": ("daqp_", "daqp", "daqp", frozenset({"lexqp"})),
}

_DEFAULT = {"wqp": "clarabel", "lexqp": "clarabel", "lexsdp": "clarabel"}


def default_backend(method: str) -> str | None:
    """Return the backend used when ``solve`` gets ``backend=None``."""
    return _DEFAULT.get(method)


def available_backends() -> dict[str, bool]:
    """Return, for every backend name, whether its package is installed."""
    out = {}
    for name, (_, package, _, _) in BACKENDS.items():
        out[name] = importlib.util.find_spec(package) is not None
    return out


def get_backend(name: str, method: str) -> ModuleType:
    """Return the backend module, checking it exists, supports ``method`` and is installed."""
    if name not in BACKENDS:
        raise MethodError(
            f"unknown backend {name!r}",
            hint=f"choose one of {sorted(BACKENDS)} (or None for the default)",
        )
    module, package, extra, methods = BACKENDS[name]
    if method not in methods:
        able = sorted(b for b, v in BACKENDS.items() if method in v[3])
        raise MethodError(
            f"backend {name!r} does not implement method {method!r}",
            hint=f"for {method!r} use one of {able}",
        )
    try:
        return importlib.import_module(f"{__name__}.{module}")
    except ImportError as exc:
        how = f"pip install 'lexsdp_teach[{extra}]'" if extra else f"pip install {package}"
        raise BackendNotAvailableError(
            f"backend {name!r} needs the Python package {package!r}, which is not installed "
            f"({exc})",
            hint=how,
        ) from exc
