import numpy as np
import pytest

from lexsdp_teach import QPData, qp_to_sdp


def test_qp_data_hessian_and_objective():
    rng = np.random.default_rng(0)
    L, m = rng.normal(size=(3, 2)), rng.normal(size=3)
    qp = QPData(
        L=L, m=m, C=np.zeros((0, 2)), d=np.zeros(0), E=np.zeros((0, 2)), g=np.zeros(0), n_x=2
    )
    y = rng.normal(size=2)
    assert qp.objective(y) == pytest.approx(0.5 * y @ qp.H @ y + qp.f @ y + m @ m)
    np.testing.assert_allclose(qp.H, 2 * L.T @ L)
    assert "n_y=2" in repr(qp)


def test_sdp_from_qp_sizes():
    qp = QPData(
        L=np.eye(2),
        m=np.ones(2),
        C=np.ones((3, 2)),
        d=np.zeros(3),
        E=np.ones((1, 2)),
        g=np.ones(1),
        n_x=2,
    )
    sdp = qp_to_sdp(qp)
    assert sdp.n_var == 3 and sdp.block_sizes == (3, 1, 1, 1) and sdp.size == 6
    assert sdp.E.shape == (1, 3) and sdp.c.tolist() == [0.0, 0.0, 1.0]
    assert len(sdp.F_matrices()) == 4
