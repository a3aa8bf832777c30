import pytest

from lexsdp_teach import MethodError
from lexsdp_teach.backends import BACKENDS, default_backend, get_backend


def test_registry():
    assert default_backend("lexsdp") == "clarabel"
    for name, (_, _, _, methods) in BACKENDS.items():
        for method in methods:
            module = get_backend(name, method) if name != "sdpa" or _has("sdpap") else None
            if module is not None:
                assert hasattr(module, "solve_qp") or hasattr(module, "solve_sdp") or hasattr(
                    module, "solve_hierarchy")


def test_unsupported_method_names_the_alternatives():
    with pytest.raises(MethodError, match="for 'wqp' use one of"):
        get_backend("sdpa", "wqp")


def _has(package):
    import importlib.util

    return importlib.util.find_spec(package) is not None
