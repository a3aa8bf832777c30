"""Checkers of notebook 02: right answers pass, typical wrong ones fail with a useful message."""

from __future__ import annotations

import numpy as np
import pytest
from stored_stubs import shown

from lexsdp_teach import Task, solve
from lexsdp_teach.exercises import nb02_least_squares as ex
from lexsdp_teach.linalg import null_space, pinv


def svd_pinv(A, cutoff=1e-9, damping=0.0):
    U, s, Vt = np.linalg.svd(np.atleast_2d(A), full_matrices=False)
    inv = np.where(s > cutoff, s / (s**2 + damping**2), 0.0)
    return (Vt.T * inv) @ U.T


def hierarchy(pairs, damping=0.0, damp_projector=False):
    n = pairs[0][0].shape[1]
    x, P = np.zeros(n), np.eye(n)
    for J, s in pairs:
        A = J @ P
        x = x + svd_pinv(A, damping=damping) @ (s - J @ x)
        P = P - svd_pinv(A, damping=damping if damp_projector else 0.0) @ A
    return x


def test_pinv_right(capsys):
    assert ex.check_pinv(svd_pinv)
    assert "Correct" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda A, c: np.linalg.pinv(A, rcond=c), "relative cutoff"),
        (lambda A, c: np.linalg.pinv(A), "relative cutoff"),
        (lambda A, c: np.linalg.inv(A.T @ A) @ A.T, "left inverse"),
        (lambda A, c: svd_pinv(A, c).T, "as many rows as A has columns"),
        (lambda A, c: svd_pinv(A, 1e-9), "cutoff argument used"),
        (lambda A, c: svd_pinv(A, 1e-5), "above the cutoff"),
        (lambda A, c: None, "None"),
        (lambda A, c: A.T, "you returned A^T"),
    ],
)
def test_pinv_wrong(answer, expected, capsys):
    assert not ex.check_pinv(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_null_projector(capsys):
    assert ex.check_null_projector(lambda A: np.eye(A.shape[1]) - svd_pinv(A) @ A)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_null_projector(lambda A: A @ svd_pinv(A))
    assert "range projector" in capsys.readouterr().out
    assert not ex.check_null_projector(lambda A: svd_pinv(A) @ A)
    assert "row space" in capsys.readouterr().out
    assert not ex.check_null_projector(lambda A: np.eye(A.shape[1]) - A.T @ A)
    assert "A^T where A^+" in capsys.readouterr().out


def test_n_level_right(capsys):
    assert ex.check_n_level(hierarchy)
    assert "Correct" in capsys.readouterr().out


def test_n_level_matches_package():
    rng = np.random.default_rng(3)
    pairs = [(rng.normal(size=(2, 5)), rng.normal(size=2)) for _ in range(3)]
    tasks = [Task.equality(f"t{i}", J, s, priority=i + 1) for i, (J, s) in enumerate(pairs)]
    assert np.allclose(hierarchy(pairs), solve(tasks, method="ls").x)
    assert np.allclose(hierarchy(pairs, damping=0.2), solve(tasks, method="ls", damping=0.2).x)


def test_n_level_wrong(capsys):
    assert not ex.check_n_level(lambda pairs: hierarchy(pairs[::-1]))
    assert "from the last to the first" in capsys.readouterr().out

    def projector_once(pairs):
        n = pairs[0][0].shape[1]
        x, P = np.zeros(n), np.eye(n)
        for i, (J, s) in enumerate(pairs):
            A = J @ P
            x = x + svd_pinv(A) @ (s - J @ x)
            if i == 0:
                P = P - svd_pinv(A) @ A
        return x

    assert not ex.check_n_level(projector_once)
    assert "update the projector" in capsys.readouterr().out

    def flat(pairs):
        return sum(svd_pinv(J) @ s for J, s in pairs)

    assert not ex.check_n_level(flat)
    assert "lower level disturbed it" in capsys.readouterr().out
    assert not ex.check_n_level(lambda pairs: np.zeros(2))
    assert "shape" in capsys.readouterr().out


def test_damped_hierarchy(capsys):
    assert ex.check_damped_hierarchy(hierarchy)
    assert "Correct" in capsys.readouterr().out

    def without_cutoff(pairs, damping):
        """Damped steps s / (s^2 + lambda^2) with no cutoff at all: right for lambda > 0."""
        n = pairs[0][0].shape[1]
        x, P = np.zeros(n), np.eye(n)
        for J, s in pairs:
            A = J @ P
            U, sv, Vt = np.linalg.svd(A, full_matrices=False)
            x = x + (Vt.T * (sv / (sv**2 + damping**2))) @ U.T @ (s - J @ x)
            P = P - svd_pinv(A) @ A
        return x

    assert ex.check_damped_hierarchy(without_cutoff)
    capsys.readouterr()

    def normal_equations(pairs, damping):
        n = pairs[0][0].shape[1]
        x, P = np.zeros(n), np.eye(n)
        for J, s in pairs:
            A = J @ P
            x = x + np.linalg.solve(A.T @ A + damping**2 * np.eye(n), A.T @ (s - J @ x))
            P = P - svd_pinv(A) @ A
        return x

    assert ex.check_damped_hierarchy(normal_equations)
    capsys.readouterr()
    assert not ex.check_damped_hierarchy(lambda p, lam: hierarchy(p, lam, damp_projector=True))
    assert "damped the projector" in capsys.readouterr().out
    assert not ex.check_damped_hierarchy(lambda p, lam: hierarchy(p))
    assert "undamped" in capsys.readouterr().out
    assert not ex.check_damped_hierarchy(lambda p, lam: hierarchy(p, np.sqrt(lam)))
    assert "lambda^2" in capsys.readouterr().out
    assert not ex.check_damped_hierarchy(lambda p, lam: np.zeros(p[0][0].shape[1]))
    out = capsys.readouterr().out
    assert "not the damped hierarchy" in out


def test_hierarchies_refuse_the_package(capsys):
    def package(pairs, damping=0.0):
        tasks = [Task.equality(f"t{i}", J, s, priority=i + 1) for i, (J, s) in enumerate(pairs)]
        return solve(tasks, method="ls", damping=damping).x

    assert not ex.check_n_level(package)
    assert "package's" in capsys.readouterr().out
    assert not ex.check_damped_hierarchy(package)
    assert "package's" in capsys.readouterr().out


def test_pinv_and_projector_refuse_the_package(capsys):
    assert not ex.check_pinv(lambda A, c: pinv(A, c))
    assert "package's" in capsys.readouterr().out
    assert not ex.check_null_projector(lambda A: null_space(A) @ null_space(A).T)
    assert "package's" in capsys.readouterr().out


def test_feedback_never_prints_the_reference(capsys):
    assert not ex.check_n_level(lambda pairs: hierarchy(pairs) * 0.9)
    out = capsys.readouterr().out
    assert "Not yet" in out and "[" not in out.split("\n", 1)[1]
    assert not ex.check_damped_hierarchy(lambda p, lam: hierarchy(p, lam) + 0.01)
    out = capsys.readouterr().out
    assert "Not yet" in out and "[" not in out.split("\n", 1)[1]


def test_no_reference_number_in_any_feedback(monkeypatch, capsys):
    """Record every reference q_dot the checkers compute; none of its entries is printed."""
    seen, inputs = [], set()
    original = ex._reference_n_level

    def recording(pairs, damping=0.0, *args, **kwargs):
        x = original(pairs, damping, *args, **kwargs)
        seen.append(x)
        inputs.add(f"{damping:.3f}")
        return x

    monkeypatch.setattr(ex, "_reference_n_level", recording)
    ex.check_n_level(lambda pairs: hierarchy(pairs) * 1.1)
    ex.check_damped_hierarchy(lambda p, lam: hierarchy(p, lam) * 1.1)
    out = capsys.readouterr().out
    assert seen and out.count("Not yet") == 2
    for v in np.concatenate(seen):
        if abs(v - round(v)) > 1e-3 and f"{abs(v):.3f}" not in inputs:
            assert not shown(f"{v:.3f}", out) and not shown(f"{v:.4f}", out)


def test_the_checkers_own_reference_is_refused(capsys):
    assert not ex.check_n_level(ex._reference_n_level)
    assert "_reference_n_level" in capsys.readouterr().out
    assert not ex.check_damped_hierarchy(lambda p, lam: ex._reference_n_level(p, lam))
    assert "_reference_n_level" in capsys.readouterr().out


def test_n_level_right_on_every_draw(capsys):
    """The stacks are drawn anew at each call (one of them repeats a row of level 1 at level 3):
    the hierarchy passes every time, in the thesis's form P_i = P_(i-1) P'_i as well."""

    def thesis_form(pairs):
        n = pairs[0][0].shape[1]
        x, P = np.zeros(n), np.eye(n)
        for J, s in pairs:
            A = J @ P
            x = x + P @ svd_pinv(A) @ (s - J @ x)
            P = P @ (np.eye(n) - svd_pinv(A) @ A)
        return x

    for _ in range(10):
        assert ex.check_n_level(hierarchy)
        assert ex.check_n_level(thesis_form)
    assert "Not yet" not in capsys.readouterr().out


def test_n_level_names_the_missing_correction_and_the_relative_cutoff(capsys):
    def uncorrected(pairs):
        n = pairs[0][0].shape[1]
        x, P = np.zeros(n), np.eye(n)
        for J, s in pairs:
            A = J @ P
            x = x + svd_pinv(A) @ s
            P = P - svd_pinv(A) @ A
        return x

    assert not ex.check_n_level(uncorrected)
    assert "sigma_i - J_i q_(i-1)" in capsys.readouterr().out

    def relative_cutoff(pairs):
        n = pairs[0][0].shape[1]
        x, P = np.zeros(n), np.eye(n)
        for J, s in pairs:
            A = J @ P
            x = x + np.linalg.pinv(A) @ (s - J @ x)
            P = P - np.linalg.pinv(A) @ A
        return x

    for _ in range(3):
        assert not ex.check_n_level(relative_cutoff)
        out = capsys.readouterr().out
        assert "round-off" in out and "absolute cutoff" in out
