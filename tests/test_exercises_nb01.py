"""Checkers of notebook 01: right answers pass, typical wrong ones fail with a useful message,
the package's own Jacobians are refused and no message gives the answer away."""

from __future__ import annotations

import numpy as np
import pytest
from stored_stubs import shown

from lexsdp_teach.exercises import nb01_task_jacobian as ex
from lexsdp_teach.robots.planar import PlanarArm


def jacobian3(q, lengths):
    """The 3-link planar Jacobian written out, independent of the package's robot model."""
    q = np.asarray(q, dtype=float)
    angles = np.cumsum(q)
    J = np.zeros((3, 3))
    for k in range(3):
        J[0, k] = -sum(lengths[i] * np.sin(angles[i]) for i in range(k, 3))
        J[1, k] = sum(lengths[i] * np.cos(angles[i]) for i in range(k, 3))
        J[2, k] = 1.0
    return J


def test_dimensions(capsys):
    assert ex.check_dimensions((6, 7, 3))
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_dimensions((3, 7, 3))
    assert "planar case" in capsys.readouterr().out
    assert not ex.check_dimensions((6, 7, 6))
    assert "whole pose" in capsys.readouterr().out
    assert not ex.check_dimensions((6, 6, 3))
    assert "number of joints" in capsys.readouterr().out
    assert not ex.check_dimensions(None)
    assert "no answer" in capsys.readouterr().out


def test_dimensions_feedback_never_names_the_numbers(capsys):
    ex.check_dimensions((3, 7, 6))
    out = capsys.readouterr().out
    assert "Not yet" in out and "6" not in out.replace("r = 6", "")


def test_jacobian3_right(capsys):
    assert ex.check_jacobian3(jacobian3)
    assert "Correct" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (lambda q, lengths: jacobian3(q, lengths).T, "transpose"),
        (lambda q, lengths: jacobian3(q, lengths)[:2], "rotation row"),
        (lambda q, lengths: -jacobian3(q, lengths) + np.outer([0, 0, 2], [1, 1, 1]), "wrong sign"),
        (lambda q, lengths: jacobian3(q, lengths) - np.outer([0, 0, 1], [0, 0, 1]), "its own rate"),
        (lambda q, lengths: jacobian3(q, lengths)[:, [0, 1, 1]], "joint(s) 3"),
        (lambda q, lengths: jacobian3([0.3, -0.7, 1.1], lengths), "are wrong"),  # copied
        (lambda q, lengths: np.zeros((2, 2)), "expected (3, 3)"),
        (lambda q, lengths: None, "None"),
    ],
)
def test_jacobian3_wrong(answer, expected, capsys):
    assert not ex.check_jacobian3(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_jacobian3_refuses_the_package(capsys):
    assert not ex.check_jacobian3(lambda q, lengths: PlanarArm(lengths).planar_jacobian(q))
    out = capsys.readouterr().out
    assert "package's" in out and "your own" in out


def test_jacobian3_feedback_never_shows_the_expected_matrix(capsys):
    ex.check_jacobian3(lambda q, lengths: jacobian3(q, lengths) * 1.01)
    out = capsys.readouterr().out
    assert "Not yet" in out and "[[" not in out and "[1, 1, 1]" not in out


def manipulability(q, lengths):
    Jv = jacobian3(q, lengths)[:2]
    return np.sqrt(np.linalg.det(Jv @ Jv.T))


def test_manipulability(capsys):
    assert ex.check_manipulability(manipulability)
    assert "Correct" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: manipulability(q, lengths) ** 2)
    assert "without the square root" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: abs(np.linalg.det(jacobian3(q, lengths))))
    assert "full 3 x 3 Jacobian" in capsys.readouterr().out

    def wrong_product(q, lengths):
        Jv = jacobian3(q, lengths)[:2]
        return np.sqrt(abs(np.linalg.det(Jv.T @ Jv)))

    assert not ex.check_manipulability(wrong_product)
    assert "J_v J_v^T (2 x 2)" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: [1.0, 2.0])
    assert "one scalar" in capsys.readouterr().out
    assert not ex.check_manipulability(lambda q, lengths: 0.713)  # a copied number
    out = capsys.readouterr().out
    assert "Not yet" in out


def test_manipulability_refuses_the_package_and_hides_the_value(capsys):
    def package(q, lengths):
        Jv = PlanarArm(lengths).planar_jacobian(q)[:2]
        return np.sqrt(np.linalg.det(Jv @ Jv.T))

    assert not ex.check_manipulability(package)
    assert "package's" in capsys.readouterr().out
    ex.check_manipulability(lambda q, lengths: 1.05 * manipulability(q, lengths))
    out = capsys.readouterr().out
    assert "Not yet" in out and "you return" not in out


def test_why_not_det(capsys):
    assert ex.check_why_not_det("c")
    assert "Correct" in capsys.readouterr().out
    for wrong in ("a", "b", "d"):
        assert not ex.check_why_not_det(wrong)
        out = capsys.readouterr().out
        assert "Not yet" in out and "(c)" not in out and "'c'" not in out
    assert not ex.check_why_not_det("z")
    assert "not one of the choices" in capsys.readouterr().out
    assert not ex.check_why_not_det(None)
    assert "no answer" in capsys.readouterr().out


def is_singular(q, lengths):
    return bool(np.linalg.svd(jacobian3(q, lengths)[:2], compute_uv=False)[-1] < 1e-9)


def test_is_singular_right(capsys):
    assert ex.check_is_singular(is_singular)
    assert "Correct" in capsys.readouterr().out
    assert ex.check_is_singular(
        lambda q, L: np.linalg.matrix_rank(jacobian3(q, L)[:2], tol=1e-9) < 2
    )


@pytest.mark.parametrize(
    ("answer", "expected"),
    [
        (
            lambda q, L: bool(np.linalg.det(jacobian3(q, L)[:2] @ jacobian3(q, L)[:2].T) == 0.0),
            "regular",
        ),
        (lambda q, L: bool(abs(np.linalg.det(jacobian3(q, L))) < 1e-9), "full 3 x 3"),
        (
            lambda q, L: bool(np.linalg.svd(jacobian3(q, L)[:2], compute_uv=False)[-1] < 0.03),
            "too loose",
        ),
        (lambda q, L: np.linalg.svd(jacobian3(q, L)[:2], compute_uv=False)[-1], "not True"),
        (lambda q, L: [True, True, False, False, True, False], "not True"),  # a copied list
    ],
)
def test_is_singular_wrong(answer, expected, capsys):
    assert not ex.check_is_singular(answer)
    out = capsys.readouterr().out
    assert "Not yet" in out and expected in out


def test_is_singular_refuses_the_package(capsys):
    def package(q, lengths):
        s = np.linalg.svd(PlanarArm(lengths).planar_jacobian(q)[:2], compute_uv=False)
        return bool(s[-1] < 1e-9)

    assert not ex.check_is_singular(package)
    assert "package's" in capsys.readouterr().out


def test_no_reference_number_in_any_feedback(monkeypatch, capsys):
    """Record every reference Jacobian the checkers compute; none of its entries is printed
    (unless it happens to equal an input the message names)."""
    seen, inputs = [], set()
    original = ex._jacobian3

    def recording(q, lengths):
        J = original(q, lengths)
        seen.append(J)
        inputs.update(f"{abs(v):.3f}" for v in np.concatenate([q, lengths]))
        return J

    monkeypatch.setattr(ex, "_jacobian3", recording)
    ex.check_jacobian3(lambda q, L: jacobian3(q, L) * 1.01)
    ex.check_jacobian3(lambda q, L: jacobian3(q, L)[:, [0, 1, 1]])
    ex.check_manipulability(lambda q, L: manipulability(q, L) * 1.2)
    out = capsys.readouterr().out
    assert seen and out.count("Not yet") == 3
    for J in seen:
        Jv = J[:2]
        for v in list(J.ravel()) + [np.sqrt(np.linalg.det(Jv @ Jv.T))]:
            if abs(v - round(v)) > 1e-3 and f"{abs(v):.3f}" not in inputs:
                assert not shown(f"{v:.3f}", out) and not shown(f"{v:.4f}", out)


def test_the_checkers_own_reference_is_refused(capsys):
    """The module's private Jacobian computes every answer: it is refused like the package's."""
    assert not ex.check_jacobian3(ex._jacobian3)
    assert "_jacobian3" in capsys.readouterr().out

    def manipulability_from_reference(q, lengths):
        Jv = ex._jacobian3(q, lengths)[:2]
        return np.sqrt(np.linalg.det(Jv @ Jv.T))

    assert not ex.check_manipulability(manipulability_from_reference)
    assert "_jacobian3" in capsys.readouterr().out
    assert not ex.check_is_singular(
        lambda q, L: np.linalg.svd(ex._jacobian3(q, L)[:2], compute_uv=False)[-1] < 1e-9
    )
    assert "_jacobian3" in capsys.readouterr().out


def test_is_singular_on_the_manipulability_names_its_round_off(capsys):
    """sqrt(det(J_v J_v^T)) carries a round-off of about 1e-8, so a 1e-9 test on it calls
    lined-up arms regular; the hint says why."""

    def by_manipulability(q, lengths):
        Jv = jacobian3(q, lengths)[:2]
        return bool(np.sqrt(abs(np.linalg.det(Jv @ Jv.T))) < 1e-12)

    assert not ex.check_is_singular(by_manipulability)
    out = capsys.readouterr().out
    assert "regular" in out and "sqrt(det(J_v J_v^T))" in out


def test_jacobian3_by_finite_differences_is_refused(capsys):
    def tip_pose(q, lengths):
        angles = np.cumsum(q)
        return np.array(
            [np.sum(lengths * np.cos(angles)), np.sum(lengths * np.sin(angles)), angles[-1]]
        )

    def by_differences(q, lengths, h=1e-6):
        return np.column_stack(
            [
                (tip_pose(q + h * e, lengths) - tip_pose(q - h * e, lengths)) / (2 * h)
                for e in np.eye(3)
            ]
        )

    assert not ex.check_jacobian3(by_differences)
    assert "finite differences" in capsys.readouterr().out
