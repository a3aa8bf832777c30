"""The checkers of notebook 04 call the student's function on levels they draw, accept right
answers, name typical mistakes, refuse the package's own implementation and never print the
expected value."""

import re

import numpy as np
from scipy.optimize import minimize_scalar
from stored_stubs import assert_stubs_say_only_no_answer_yet

from lexsdp_teach import Task, build_level_qp, solve
from lexsdp_teach.exercises import nb04_slack_example as ex


def level_cost(x, a, b, C, d, rho):
    return (a * x - b) ** 2 + rho * np.sum(np.maximum(C * x - d, 0.0) ** 2)


def level_optimum(a, b, C, d, u, rho, weight=1.0):
    # convex in x: a bounded scalar search on [u - 100, u], then polish on the exact pieces
    res = minimize_scalar(
        lambda x: level_cost(x, a, b, C, d, weight * rho),
        bounds=(-1e3, u),
        method="bounded",
        options={"xatol": 1e-12},
    )
    x = res.x
    active = C * x - d > 0
    # the stationary point of the quadratic piece that holds at x
    num = a * b + weight * rho * np.sum(C[active] * d[active])
    den = a * a + weight * rho * np.sum(C[active] ** 2)
    x = min(num / den, u)
    return np.concatenate([[x], np.maximum(C * x - d, 0.0)])


def qp_113(a, b, C, d, u, rho):
    m = len(C)
    H = np.diag([2 * a * a] + [2 * rho] * m)
    f = np.concatenate([[-2 * a * b], np.zeros(m)])
    A = np.vstack([np.eye(1, m + 1), np.column_stack([C, -np.eye(m)])])
    return H, f, A, np.concatenate([[u], d])


def rho_threshold(u, c):
    return (2 - 0.5 * u) / (2 * (2 * u - 5 - c))


def _out(capsys):
    return capsys.readouterr().out


def test_right_answers_accepted(capsys):
    assert ex.check_level_optimum(level_optimum)
    assert ex.check_qp_113(qp_113)
    assert ex.check_rho_threshold(rho_threshold)
    assert _out(capsys).count("Correct") == 3


def test_threshold_formula_agrees_with_the_package():
    u, c = 3.3, -0.2
    rho = rho_threshold(u, c)

    def x_star(r):
        tasks = [
            Task.inequality("hard", [1.0], u, priority=1),
            Task.equality("eq", [0.5], 2.0, priority=2),
            Task.inequality("w1", [-1.0], -5.0, priority=2),
            Task.inequality("w2", [1.0], c, priority=2),
        ]
        return solve(tasks, method="lexqp", slack_weight=r).x[0]

    assert np.isclose(x_star(0.99 * rho), u, atol=1e-7) and x_star(1.01 * rho) < u - 1e-5


def test_stubs_say_no_answer_yet(capsys):
    for check in (ex.check_level_optimum, ex.check_qp_113, ex.check_rho_threshold):
        assert not check(lambda *args: None)
        assert not check(None)
    out = _out(capsys)
    assert out.count("no answer yet") == 6


def test_level_optimum_mistakes(capsys):
    def ignore_hard(a, b, C, d, u, rho):
        return level_optimum(a, b, C, d, u + 100.0, rho)

    def rho_ignored(a, b, C, d, u, rho):
        return level_optimum(a, b, C, d, u, 1.0)

    def half_weight(a, b, C, d, u, rho):
        return level_optimum(a, b, C, d, u, rho, weight=0.5)

    def negative_slacks(a, b, C, d, u, rho):
        y = level_optimum(a, b, C, d, u, rho)
        x = y[0]
        return np.concatenate([[x], C * x - d])

    def equality_only(a, b, C, d, u, rho):
        x = min(b / a, u)
        return np.concatenate([[x], np.maximum(C * x - d, 0.0)])

    assert not ex.check_level_optimum(ignore_hard)
    assert "hard bound" in _out(capsys)
    assert not ex.check_level_optimum(rho_ignored)
    assert "rho is not used" in _out(capsys)
    assert not ex.check_level_optimum(half_weight)
    assert "rho / 2" in _out(capsys)
    assert not ex.check_level_optimum(negative_slacks)
    assert "negative" in _out(capsys)
    assert not ex.check_level_optimum(equality_only)
    assert "equality task alone" in _out(capsys)


def test_qp_113_mistakes(capsys):
    def printed_f(*args):
        H, f, A, b = qp_113(*args)
        return H, -f, A, b

    def printed_b(*args):
        H, f, A, b = qp_113(*args)
        return H, f, A, -b

    def thesis_h(a, b, C, d, u, rho):
        H, f, A, bv = qp_113(a, b, C, d, u, rho)
        return np.diag([2 * a * a] + [rho] * len(C)), f, A, bv

    def slack_sign(*args):
        H, f, A, b = qp_113(*args)
        A = A.copy()
        A[:, 1:] *= -1
        return H, f, A, b

    def reordered(*args):  # any order and positive scaling is right
        H, f, A, b = qp_113(*args)
        return H, f, 2 * A[::-1], 2 * b[::-1]

    assert not ex.check_qp_113(printed_f)
    assert "(114)" in _out(capsys)
    assert not ex.check_qp_113(printed_b)
    assert "bvec has the wrong sign" in _out(capsys)
    assert not ex.check_qp_113(thesis_h)
    assert "rho / 2" in _out(capsys)
    assert not ex.check_qp_113(slack_sign)
    assert "slack columns" in _out(capsys)
    assert ex.check_qp_113(reordered)


def test_optimum_as_a_pair_x_w_accepted(capsys):
    def as_pair(*args):
        y = np.asarray(level_optimum(*args), dtype=float)
        return y[0], y[1:]

    assert ex.check_level_optimum(as_pair)
    assert "Correct" in _out(capsys)


def test_qp_113_column_vectors_accepted(capsys):
    def as_columns(*args):
        H, f, A, bvec = qp_113(*args)
        return H, np.reshape(f, (-1, 1)), A, np.reshape(bvec, (-1, 1))

    assert ex.check_qp_113(as_columns)
    assert "Correct" in _out(capsys)


def test_qp_113_extra_sign_rows_and_wrong_hessian_named(capsys):
    def with_w_nonnegative(a, b, C, d, u, rho):
        H, f, A, bvec = qp_113(a, b, C, d, u, rho)
        m = len(C)
        A = np.vstack([A, np.column_stack([np.zeros(m), -np.eye(m)])])
        return H, f, A, np.concatenate([bvec, np.zeros(m)])

    def hessian_without_the_two(a, b, C, d, u, rho):
        H, f, A, bvec = qp_113(a, b, C, d, u, rho)
        H = H.copy()
        H[0, 0] = a * a
        return H, f, A, bvec

    assert not ex.check_qp_113(with_w_nonnegative)
    out = _out(capsys)
    assert "no rows w >= 0" in out and "joints" not in out
    assert not ex.check_qp_113(hessian_without_the_two)
    out = _out(capsys)
    assert "not the Hessian" in out and "diag(" not in out


def test_rho_threshold_mistakes(capsys):
    assert not ex.check_rho_threshold(lambda u, c: 2 * rho_threshold(u, c))
    assert "factor 2" in _out(capsys)
    assert not ex.check_rho_threshold(lambda u, c: -rho_threshold(u, c))
    assert "not positive" in _out(capsys)


def test_copied_numbers_rejected(capsys):
    # the notebook's variant 2 (u = 3, c = 0) has rho = 0.25 and x* = 2.8 at rho = 1/2
    assert not ex.check_rho_threshold(lambda u, c: 0.25)
    assert not ex.check_level_optimum(lambda a, b, C, d, u, rho: [28 / 9, 5 - 28 / 9, 28 / 9 - 1])
    assert "Not yet" in _out(capsys)


def test_package_calls_rejected(capsys):
    def via_solve(a, b, C, d, u, rho):
        tasks = [
            Task.inequality("hard", [1.0], u, priority=1),
            Task.equality("eq", [a], b, priority=2),
        ] + [Task.inequality(f"r{k}", [C[k]], d[k], priority=2) for k in range(len(C))]
        s = solve(tasks, method="lexqp", slack_weight=rho)
        return np.concatenate([s.x, [s.levels[1].slacks[f"r{k}"][0] for k in range(len(C))]])

    def via_build(a, b, C, d, u, rho):
        tasks = [
            Task.inequality("hard", [1.0], u, priority=1),
            Task.equality("eq", [a], b, priority=2),
        ] + [Task.inequality(f"r{k}", [C[k]], d[k], priority=2) for k in range(len(C))]
        s = solve(tasks, method="lexqp", slack_weight=rho, keep_problems=True, eliminate=False)
        qp = build_level_qp(s.levels[1].problem)
        return qp.H, qp.f, qp.C, qp.d

    assert not ex.check_level_optimum(via_solve)
    assert not ex.check_qp_113(via_build)
    assert _out(capsys).count("the exercise asks for your own") == 2


def test_feedback_never_prints_the_expected_value(capsys):
    ex.check_level_optimum(
        lambda *args: level_optimum(*args) + np.r_[0.3, np.zeros(10)][: len(args[2]) + 1]
    )
    ex.check_qp_113(lambda *args: (qp_113(*args)[0] * 3, *qp_113(*args)[1:]))
    ex.check_rho_threshold(lambda u, c: rho_threshold(u, c) + 0.1)
    out = _out(capsys)
    assert not re.search(r"\d\.\d", out), out


def test_stored_stubs_say_only_no_answer_yet(capsys):
    checks = [ex.check_level_optimum, ex.check_qp_113, ex.check_rho_threshold]
    assert_stubs_say_only_no_answer_yet("04_slack_example.ipynb", checks, capsys)
