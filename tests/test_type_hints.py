"""Share of the public API of ``lexsdp_teach`` that carries type hints.

Counted, from the source (nothing is imported): every parameter and every return of the public
functions of public modules, and of the public methods (plus ``__init__`` and ``__call__``) of
their public classes; ``self``/``cls`` are not parameters, and ``__init__`` has no return to
count. A name is public when it does not start with ``_``.

Run ``python tests/test_type_hints.py`` to print the share and the functions that lack hints.
"""

from __future__ import annotations

import ast
import sys
from dataclasses import dataclass, field
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "lexsdp_teach"

# Public functions and methods of the package carry type hints on at least 90 % of their
# parameters and returns.
THRESHOLD = 0.90

PUBLIC_DUNDERS = ("__init__", "__call__")


@dataclass
class Coverage:
    annotated: int = 0
    total: int = 0
    missing: list[str] = field(default_factory=list)

    @property
    def share(self) -> float:
        return self.annotated / self.total if self.total else 1.0


def _is_public(name: str) -> bool:
    return not name.startswith("_") or name in PUBLIC_DUNDERS


def _count_function(
    node: ast.FunctionDef | ast.AsyncFunctionDef, where: str, is_method: bool, coverage: Coverage
) -> None:
    arguments = node.args
    positional = [*arguments.posonlyargs, *arguments.args]
    is_static = any(isinstance(d, ast.Name) and d.id == "staticmethod" for d in node.decorator_list)
    if is_method and not is_static and positional:
        positional = positional[1:]
    parameters = [*positional, *arguments.kwonlyargs]
    parameters += [a for a in (arguments.vararg, arguments.kwarg) if a is not None]
    for parameter in parameters:
        coverage.total += 1
        if parameter.annotation is not None:
            coverage.annotated += 1
        else:
            coverage.missing.append(f"{where}({parameter.arg})")
    if node.name != "__init__":
        coverage.total += 1
        if node.returns is not None:
            coverage.annotated += 1
        else:
            coverage.missing.append(f"{where} -> return")


def measure_source(source: str, module: str, coverage: Coverage | None = None) -> Coverage:
    """Add the counts of one module's source to ``coverage`` and return it."""
    coverage = Coverage() if coverage is None else coverage
    functions = (ast.FunctionDef, ast.AsyncFunctionDef)
    for node in ast.parse(source).body:
        if isinstance(node, functions) and not node.name.startswith("_"):
            _count_function(node, f"{module}.{node.name}", False, coverage)
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for item in node.body:
                if isinstance(item, functions) and _is_public(item.name):
                    where = f"{module}.{node.name}.{item.name}"
                    _count_function(item, where, True, coverage)
    return coverage


def measure_package(package: Path = PACKAGE) -> Coverage:
    """Measure every public module under ``package``."""
    coverage = Coverage()
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(part.startswith("_") for part in parts):
            continue
        measure_source(path.read_text(encoding="utf-8"), ".".join(parts), coverage)
    return coverage


def test_measurement_counts_parameters_and_returns() -> None:
    source = (
        "def f(a: int, b, *args, key: str = '', **kw) -> int: ...\n"
        "def _private(a, b): ...\n"
        "class Thing:\n"
        "    def __init__(self, x: float): ...\n"
        "    def method(self, y): ...\n"
        "    @staticmethod\n"
        "    def static(z: int) -> None: ...\n"
        "    def _hidden(self, w): ...\n"
        "    def __repr__(self): ...\n"
        "class _Private:\n"
        "    def method(self, v): ...\n"
    )
    coverage = measure_source(source, "m")
    # f: 5 parameters + return; __init__: 1 parameter; method: 1 + return; static: 1 + return.
    assert coverage.total == 11
    assert coverage.annotated == 6
    assert sorted(coverage.missing) == sorted(
        ["m.f(b)", "m.f(args)", "m.f(kw)", "m.Thing.method(y)", "m.Thing.method -> return"]
    )


def test_public_api_has_type_hints() -> None:
    coverage = measure_package()
    assert coverage.total > 100, "the measurement found almost nothing to count"
    worst = "\n".join(coverage.missing[:40])
    assert coverage.share >= THRESHOLD, (
        f"{coverage.annotated}/{coverage.total} = {coverage.share:.1%} of public parameters "
        f"and returns have hints, below {THRESHOLD:.0%}; first missing:\n{worst}"
    )


if __name__ == "__main__":
    result = measure_package()
    if "-v" in sys.argv:
        print("\n".join(result.missing))
    print(
        f"{result.annotated}/{result.total} = {result.share:.1%} of public parameters and "
        f"returns of lexsdp_teach have type hints ({len(result.missing)} missing; -v lists them)"
    )
