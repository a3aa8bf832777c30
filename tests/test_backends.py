import pytest

from lexsdp_teach import MethodError
from lexsdp_teach.backends import BACKENDS, default_backend, get_backend


def test_registry():
    assert default_backend("lexsdp") == "clarabel"
    for name, (_, _, _, methods) in BACKENDS.items():
        for method in methods:
            module = get_backend(name, method) if name != "sdpa" or _has("sdpap") else None
            if module is not None:
                assert (
                    hasattr(module, "solve_qp")
                    or hasattr(module, "solve_sdp")
                    or hasattr(module, "solve_hierarchy")
                )


def test_unsupported_method_names_the_alternatives():
    with pytest.raises(MethodError, match="for 'wqp' use one of"):
        get_backend("sdpa", "wqp")


def _has(package):
    import importlib.util

    return importlib.util.find_spec(package) is not None


def test_structure_cache_drops_the_least_recently_used():
    from lexsdp_teach.backends import StructureCache

    cache = StructureCache(2)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1  # "a" is now the most recent
    cache.put("c", 3)
    assert cache.get("b") is None and cache.info()["keys"] == ["a", "c"]
    cache.drop("a")
    cache.drop("missing")
    assert cache.info() == {"size": 1, "keys": ["c"]}
    cache.clear()
    assert cache.info()["size"] == 0
