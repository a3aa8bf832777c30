import numpy as np
import pytest

from lexsdp_teach.linalg import null_space, pinv, rank


def test_pinv_matches_numpy_on_full_rank():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(3, 5))
    np.testing.assert_allclose(pinv(A), np.linalg.pinv(A), atol=1e-12)


def test_cutoff_is_absolute():
    A = np.diag([1.0, 1e-12])
    assert rank(A) == 1
    np.testing.assert_allclose(pinv(A), np.diag([1.0, 0.0]))
    # a tiny matrix is still inverted where its singular values exceed the cutoff
    np.testing.assert_allclose(pinv(1e-6 * np.eye(2)), 1e6 * np.eye(2))


def test_damped_inverse():
    s, lam = 0.01, 0.1
    assert pinv(np.array([[s]]), damping=lam)[0, 0] == pytest.approx(s / (s**2 + lam**2))


def test_null_space_and_projector():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(2, 5))
    N = null_space(A)
    assert N.shape == (5, 3)
    np.testing.assert_allclose(A @ N, 0, atol=1e-12)
    np.testing.assert_allclose(N.T @ N, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(N @ N.T, np.eye(5) - np.linalg.pinv(A) @ A, atol=1e-12)
    assert null_space(np.zeros((0, 4))).shape == (4, 4)
    assert pinv(np.zeros((0, 3))).shape == (3, 0)
