import numpy as np
import pytest

from lexsdp_teach import linalg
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


def test_rank_svd_is_the_factorisation_lstsq_min_norm_uses():
    rng = np.random.default_rng(3)
    # rows of 1e6 and 1e-6, one row a copy of another: rank 3 of 4 rows, decided on unit rows
    A = rng.normal(size=(4, 5)) * np.array([[1e6], [1.0], [1e-6], [1.0]])
    A[3] = A[1]
    b = rng.normal(size=4)
    found = linalg.rank_svd(A)
    assert found[0] == 3
    U, s, Vt = found[1:]
    np.testing.assert_allclose((U * s) @ Vt, A, rtol=1e-12, atol=1e-9)
    z, rank = linalg.lstsq_min_norm(A, b, factors=found)
    z_own, rank_own = linalg.lstsq_min_norm(A, b)
    assert rank == rank_own == 3
    np.testing.assert_array_equal(z, z_own)
    assert linalg.rank_svd(np.zeros((2, 3))) is None


def test_independent_rows_are_solved_from_one_factorisation():
    rng = np.random.default_rng(4)
    # independent rows of 1e6, 1 and 1e-6: the exact minimum-norm solution, from unit rows
    A = rng.normal(size=(3, 5)) * np.array([[1e6], [1.0], [1e-6]])
    b = rng.normal(size=3) * np.array([1e6, 1.0, 1e-6])
    z, rank = linalg.independent_rows_solve(A, b, linalg.row_norms(A))
    assert rank == 3
    np.testing.assert_allclose(A @ z, b, rtol=1e-9)
    np.testing.assert_allclose(z, linalg.lstsq_min_norm(A, b, cutoff=1e-300)[0], rtol=1e-9)
    # a row repeated: dependent, left to the general path, with the rank decided the same way
    A[2] = A[1]
    z, rank = linalg.independent_rows_solve(A, b, linalg.row_norms(A))
    assert z is None and rank == 2 == linalg.rank_svd(A)[0]


@pytest.mark.parametrize("function", [pinv, rank, null_space])
def test_student_helpers_refuse_nan_naming_the_entry(function):
    # pinv of a NaN matrix used to end in numpy's "SVD did not converge"
    A = np.array([[1.0, 2.0], [3.0, np.inf]])
    with pytest.raises(
        ValueError,
        match=rf"{function.__name__}: A contains NaN or inf \(first at row 1, column 1\)",
    ):
        function(A)
