import numpy as np

from lexsdp_teach.exercises import nb11_performance as ex


def good_merge(C, d):
    rows = np.ascontiguousarray(np.asarray(C, float) + 0.0)
    unique, inverse = np.unique(rows, axis=0, return_inverse=True)
    bounds = np.full(unique.shape[0], np.inf)
    np.minimum.at(bounds, inverse.reshape(-1), d)
    return unique, bounds


def test_merge_copies(capsys):
    assert ex.check_merge_copies(good_merge)
    assert "Correct" in capsys.readouterr().out

    def largest(C, d):
        unique, inverse = np.unique(np.asarray(C) + 0.0, axis=0, return_inverse=True)
        bounds = np.full(unique.shape[0], -np.inf)
        np.maximum.at(bounds, inverse.reshape(-1), d)
        return unique, bounds

    assert not ex.check_merge_copies(largest)
    assert "smallest right-hand side" in capsys.readouterr().out

    def no_merge(C, d):
        return C, d

    assert not ex.check_merge_copies(no_merge)
    assert "copies remain" in capsys.readouterr().out

    def bytes_only(C, d):  # forgets -0.0
        seen = {}
        for row, b in zip(C, d, strict=True):
            seen[row.tobytes()] = (row, min(b, seen.get(row.tobytes(), (row, np.inf))[1]))
        return np.array([r for r, _ in seen.values()]), np.array([b for _, b in seen.values()])

    assert not ex.check_merge_copies(bytes_only)
    assert "-0.0" in capsys.readouterr().out

    assert not ex.check_merge_copies(lambda C, d: C[:1])
    assert "pair" in capsys.readouterr().out
    assert not ex.check_merge_copies(good_merge(np.eye(2), np.ones(2)))
    assert "pass your function" in capsys.readouterr().out


def test_epigraph_sizes(capsys):
    def sizes(r_e, r_i):
        m = 1 + r_e + r_i
        return m, m * (m + 1) // 2, r_e + r_i

    assert ex.check_epigraph_sizes(sizes)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_epigraph_sizes(lambda r_e, r_i: (r_e + r_i, 0, 0))
    assert "gamma" in capsys.readouterr().out
    assert not ex.check_epigraph_sizes(
        lambda r_e, r_i: (1 + r_e + r_i, (1 + r_e + r_i) ** 2, r_e + r_i))
    assert "upper triangle" in capsys.readouterr().out
    assert not ex.check_epigraph_sizes(
        lambda r_e, r_i: (1 + r_e + r_i, (1 + r_e + r_i) * (2 + r_e + r_i) // 2, 1))
    assert "arrow" in capsys.readouterr().out


def _results():
    rows = [
        {"stack": "s", "label": "fast", "median_ms": 1.0},
        {"stack": "s", "label": "slow", "median_ms": 50.0},
        {"stack": "s", "label": "skipped", "skipped": "not run"},
        {"stack": "other", "label": "fast", "median_ms": 100.0},
    ]
    return {"results": rows}


def test_real_time(capsys):
    res = _results()
    assert ex.check_real_time({"fast"}, stack="s", results=res)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_real_time({"fast", "slow"}, stack="s", results=res)
    assert "above the budget" in capsys.readouterr().out
    assert not ex.check_real_time({"fast", "skipped"}, stack="s", results=res)
    assert "skipped or failed" in capsys.readouterr().out
    assert not ex.check_real_time(set(), stack="s", results=res)
    assert "missing" in capsys.readouterr().out
    assert not ex.check_real_time({"bogus"}, stack="s", results=res)
    assert "unknown labels" in capsys.readouterr().out
    assert not ex.check_real_time("fast", stack="s", results=res)
    assert "set" in capsys.readouterr().out


def test_stored_results_load_and_check():
    results = ex.load_results()
    assert {"meta", "stacks", "results"} <= set(results)
    stack = "synthetic n=100"
    assert ex.check_real_time(ex.within_budget(results, stack, 10.0), stack=stack)
