"""The checkers of notebook 06 call the student's function on stacks they make, accept right
answers, name typical mistakes, refuse the package's own implementation and never print the
expected value."""

import re

import numpy as np
from stored_stubs import assert_stubs_say_only_no_answer_yet

from lexsdp_teach import linalg, solve
from lexsdp_teach.exercises import nb06_lexicographic_sdp as ex


def lock_or_keep(C, d, x, tol):
    violation = C @ x - d
    return [k for k, v in enumerate(violation) if v > tol], [
        k for k, v in enumerate(violation) if v <= tol
    ]


def free_directions(E):
    if E.shape[0] == 0:
        return E.shape[1]
    s = np.linalg.svd(E, compute_uv=False)
    return E.shape[1] - int(np.sum(s > max(E.shape) * np.finfo(float).eps * s.max()))


def hard_rows(C, d, r_i):
    return np.hstack([C, np.zeros((C.shape[0], r_i + 1))]), d


def _lstsq_cut(A, b, reference_norm):
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    keep = s > 1e-12 * max(reference_norm, 1e-300)
    return Vt[keep].T @ ((U[:, keep].T @ b) / s[keep])


def two_levels(E1, g1, E2, g2):
    x1 = _lstsq_cut(E1, g1, np.linalg.norm(E1, 2))
    _, s, Vt = np.linalg.svd(E1)
    N = Vt[int(np.sum(s > 1e-12 * s.max())) :].T
    return x1 + N @ _lstsq_cut(E2 @ N, g2 - E2 @ x1, np.linalg.norm(E2, 2))


def _out(capsys):
    return capsys.readouterr().out


def test_right_answers_accepted(capsys):
    assert ex.check_lock_or_keep(lock_or_keep)
    assert ex.check_free_directions(free_directions)
    assert ex.check_hard_rows(hard_rows)
    assert ex.check_two_levels(two_levels)
    assert _out(capsys).count("Correct") == 4


def test_lock_or_keep_accepts_sets_arrays_and_masks(capsys):
    def as_sets(C, d, x, tol):
        locked, kept = lock_or_keep(C, d, x, tol)
        return set(locked), set(kept)

    def as_masks(C, d, x, tol):
        violated = C @ x - d > tol
        return violated, ~violated

    def as_arrays(C, d, x, tol):
        return tuple(np.array(v, dtype=int) for v in lock_or_keep(C, d, x, tol))

    for answer in (as_sets, as_masks, as_arrays):
        assert ex.check_lock_or_keep(answer), answer.__name__
    assert _out(capsys).count("Correct") == 3


def test_stubs_say_no_answer_yet(capsys):
    def stub(*args):
        return None

    for check in (
        ex.check_lock_or_keep,
        ex.check_free_directions,
        ex.check_hard_rows,
        ex.check_two_levels,
    ):
        assert not check(stub)
        assert not check(None)
    out = _out(capsys)
    assert out.count("no answer yet") == 8


def test_lock_or_keep_mistakes(capsys):
    def strict(C, d, x, tol):
        v = C @ x - d
        return [k for k in range(len(v)) if v[k] >= 0], [k for k in range(len(v)) if v[k] < 0]

    def zero_tol(C, d, x, tol):
        return lock_or_keep(C, d, x, 0.0)

    def swapped(C, d, x, tol):
        return lock_or_keep(C, d, x, tol)[::-1]

    assert not ex.check_lock_or_keep(strict)
    assert "exactly on their boundary were locked" in _out(capsys)
    assert not ex.check_lock_or_keep(zero_tol)
    assert "less than tol" in _out(capsys)
    assert not ex.check_lock_or_keep(swapped)
    assert "swapped" in _out(capsys)


def test_free_directions_mistakes(capsys):
    def rows(E):
        return E.shape[1] - E.shape[0]

    def absolute(E):
        return E.shape[1] - (
            int(np.sum(np.linalg.svd(E, compute_uv=False) > 1e-9)) if E.size else 0
        )

    def exact_zero(E):
        return E.shape[1] - (int(np.sum(np.linalg.svd(E, compute_uv=False) > 0)) if E.size else 0)

    assert not ex.check_free_directions(rows)
    assert "counted rows" in _out(capsys)
    assert not ex.check_free_directions(absolute)
    assert "absolute cutoff" in _out(capsys)
    assert not ex.check_free_directions(exact_zero)
    assert "round-off singular value" in _out(capsys)


def test_hard_rows_mistakes(capsys):
    assert not ex.check_hard_rows(lambda C, d, r_i: (C, d))
    assert "pads with zeros" in _out(capsys)
    assert not ex.check_hard_rows(lambda C, d, r_i: (np.hstack([C, np.zeros((len(d), r_i))]), d))
    assert "no column for gamma" in _out(capsys)
    assert not ex.check_hard_rows(
        lambda C, d, r_i: (np.hstack([C, -np.ones((len(d), r_i + 1))]), d)
    )
    assert "carry no slack" in _out(capsys)
    assert not ex.check_hard_rows(lambda C, d, r_i: (-hard_rows(C, d, r_i)[0], d))
    assert "wrong sign" in _out(capsys)


def test_two_levels_mistakes(capsys):
    def naive(E1, g1, E2, g2):  # numpy's pinv on the reduced row: inverts round-off
        x1 = np.linalg.pinv(E1) @ g1
        _, s, Vt = np.linalg.svd(E1)
        N = Vt[int(np.sum(s > 1e-12 * s.max())) :].T
        return x1 + N @ np.linalg.pinv(E2 @ N) @ (g2 - E2 @ x1)

    def weighted(E1, g1, E2, g2):
        A = np.vstack([1e2 * E1, E2])
        return np.linalg.lstsq(A, np.concatenate([1e2 * g1, g2]), rcond=None)[0]

    def level1_only(E1, g1, E2, g2):
        return np.linalg.pinv(E1) @ g1

    assert not ex.check_two_levels(naive)
    assert "enormous" in _out(capsys)
    assert not ex.check_two_levels(weighted)
    assert "level 1 worse" in _out(capsys)
    assert not ex.check_two_levels(level1_only)
    assert "level 2 is not" in _out(capsys)


def test_copied_numbers_rejected(capsys):
    # the notebook's repeated-row stack has x = (0.5, 0.5); a function that returns it is not a
    # solution of the other stacks
    assert not ex.check_two_levels(lambda E1, g1, E2, g2: np.array([0.5, 0.5]))
    assert not ex.check_free_directions(lambda E: 1)
    assert not ex.check_hard_rows(lambda C, d, r_i: (np.zeros((2, 5)), np.zeros(2)))
    assert "Not yet" in _out(capsys)


def test_package_calls_rejected(capsys):
    from lexsdp_teach import Task

    def via_solve(E1, g1, E2, g2):
        tasks = [Task.equality("a", E1, g1, priority=1), Task.equality("b", E2, g2, priority=2)]
        return solve(tasks, method="lexqp", eliminate=False).x

    assert not ex.check_two_levels(via_solve)
    assert not ex.check_free_directions(lambda E: E.shape[1] - linalg.rank(E))
    assert _out(capsys).count("the exercise asks for your own") == 2


def test_every_rank_helper_of_linalg_is_rejected(capsys):
    """rank_svd decides the rank on unit rows, which passes every case of exercise 2."""

    def via_rank_svd(E):
        return E.shape[1] if E.shape[0] == 0 else E.shape[1] - linalg.rank_svd(E)[0]

    assert not ex.check_free_directions(via_rank_svd)
    assert "rank_svd" in _out(capsys)


def test_feedback_never_prints_the_expected_value(capsys):
    def off_by_one(E):
        return free_directions(E) + 1

    def wrong_costs(E1, g1, E2, g2):
        return two_levels(E1, g1, E2, g2) + 0.1

    ex.check_free_directions(off_by_one)
    ex.check_two_levels(wrong_costs)
    ex.check_hard_rows(lambda C, d, r_i: (hard_rows(C, d, r_i)[0], d + 1))
    out = _out(capsys)
    # no computed number appears: only shapes and small counts of the generated inputs
    assert not re.search(r"\d\.\d", out), out


def test_stored_stubs_say_only_no_answer_yet(capsys):
    checks = [
        ex.check_lock_or_keep,
        ex.check_free_directions,
        ex.check_hard_rows,
        ex.check_two_levels,
    ]
    assert_stubs_say_only_no_answer_yet("06_lexicographic_sdp.ipynb", checks, capsys)
