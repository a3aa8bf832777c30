"""Tests of the notebook 11 checkers: right answers pass, typical mistakes get named, copied
answers are refused, and no expected value is printed."""

import numpy as np
import pytest
from stored_stubs import assert_stubs_say_only_no_answer_yet

from lexsdp_teach.exercises import nb11_performance as ex


@pytest.fixture
def fixed_draws(monkeypatch):
    """Make the checkers' draws reproducible, so that the test knows the expected values."""
    monkeypatch.setattr(ex, "_rng", lambda k: np.random.default_rng(200 + k))
    return lambda k: np.random.default_rng(200 + k)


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
    assert not ex.check_merge_copies(lambda C, d: good_merge(np.eye(3), np.ones(3)))  # copied
    assert "Not yet" in capsys.readouterr().out
    assert not ex.check_merge_copies(lambda C, d: None)
    out = capsys.readouterr().out
    assert "no answer yet" in out and "distinct" not in out


def test_epigraph_sizes(capsys, fixed_draws):
    def sizes(r_e, r_i):
        m = 1 + r_e + r_i
        return m, m * (m + 1) // 2, r_e + r_i

    assert ex.check_epigraph_sizes(sizes)
    assert "Correct" in capsys.readouterr().out
    wrong = [
        (lambda r_e, r_i: (r_e + r_i, 0, 0), "gamma"),
        (lambda r_e, r_i: (1 + r_e + r_i, (1 + r_e + r_i) ** 2, r_e + r_i), "upper triangle"),
        (lambda r_e, r_i: (1 + r_e + r_i, (1 + r_e + r_i) * (2 + r_e + r_i) // 2, 1), "arrow"),
        (lambda r_e, r_i: (7, 28, 6), "Not yet"),
    ]  # the numbers of one case, copied
    rng = fixed_draws(2)
    cases = [(int(rng.integers(1, 40)), 0), (0, int(rng.integers(1, 40)))]
    for func, message in wrong:
        assert not ex.check_epigraph_sizes(func)
        out = capsys.readouterr().out
        assert message in out
        for r_e, r_i in cases:  # the expected sizes are not printed
            m = 1 + r_e + r_i
            assert f"expected {m}" not in out and f" {m * (m + 1) // 2}" not in out
    assert not ex.check_epigraph_sizes(lambda r_e, r_i: None)
    assert "no answer yet" in capsys.readouterr().out


def fits(samples_ms, dt, kinematics_ms):
    return {
        k
        for k, t in samples_ms.items()
        if np.percentile(np.asarray(t) + kinematics_ms, 90) <= 1e3 * dt
    }


def test_fits_budget(capsys, fixed_draws):
    assert ex.check_fits_budget(fits)
    assert "Correct" in capsys.readouterr().out

    def by(statistic, kin=True, scale=1e3):
        return lambda s, dt, k: {
            label
            for label, t in s.items()
            if statistic(np.asarray(t) + (k if kin else 0.0)) <= scale * dt
        }

    cases = [
        (by(np.median), "median"),
        (by(np.mean), "mean"),
        (by(np.max), "slowest step"),
        (by(lambda t: np.percentile(t, 90), kin=False), "kinematics are missing"),
        (by(lambda t: np.percentile(t, 90), scale=1.0), "units"),
        (lambda s, dt, k: set(list(s)[:2]), "Not yet"),
    ]  # a set copied from elsewhere
    samples, dt, kinematics = ex._budget_case(fixed_draws(3))
    right = fits(samples, dt, kinematics)
    for func, message in cases:
        assert not ex.check_fits_budget(func)
        out = capsys.readouterr().out
        assert message in out
        assert not any(label in out for label in right), "the feedback names an answer"
    assert not ex.check_fits_budget(lambda s, dt, k: {"bogus"})
    assert "not keys" in capsys.readouterr().out
    assert not ex.check_fits_budget(lambda s, dt, k: "all")
    assert "set" in capsys.readouterr().out
    assert not ex.check_fits_budget(lambda s, dt, k: [np.asarray(t) for t in s.values()])
    assert "set" in capsys.readouterr().out  # arrays are no labels: told, not a TypeError
    assert not ex.check_fits_budget(None)
    assert "no answer yet" in capsys.readouterr().out


def test_budget_cases_separate_the_rules():
    """Each wrong rule must give another set than the 90th percentile on every drawn case."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        samples, dt, kin = ex._budget_case(rng)
        p90 = ex._fits(samples, 1e3 * dt, kin, lambda t: np.percentile(t, 90))
        for statistic in (np.median, np.mean, np.max):
            assert ex._fits(samples, 1e3 * dt, kin, statistic) != p90
        assert ex._fits(samples, 1e3 * dt, 0.0, lambda t: np.percentile(t, 90)) != p90


def test_stored_results_load():
    results = ex.load_results()
    assert {"meta", "stacks", "results"} <= set(results)
    assert all("label" in r and "stack" in r for r in results["results"])


def test_stored_stubs_say_only_no_answer_yet(capsys):
    checks = [ex.check_merge_copies, ex.check_epigraph_sizes, ex.check_fits_budget]
    assert_stubs_say_only_no_answer_yet("11_performance.ipynb", checks, capsys)
