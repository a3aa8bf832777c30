"""QP -> SDP: the epigraph and diagonal LMIs (lmi.py) and the SDP data (problems.py)."""

import numpy as np
import pytest
from reference_problems import slack_example

from lexsdp_teach import build_level_qp, build_level_sdp, qp_to_sdp, solve
from lexsdp_teach.lmi import smat, svec


def test_svec_layout_and_inner_product():
    X = np.array([[1.0, 2.0, 4.0], [2.0, 3.0, 5.0], [4.0, 5.0, 6.0]])
    r2 = np.sqrt(2.0)
    np.testing.assert_allclose(svec(X), [1.0, 2 * r2, 3.0, 4 * r2, 5 * r2, 6.0])
    np.testing.assert_allclose(smat(svec(X)), X)
    rng = np.random.default_rng(0)
    A = rng.normal(size=(4, 4))
    B = rng.normal(size=(4, 4))
    A, B = A + A.T, B + B.T
    assert svec(A) @ svec(B) == pytest.approx(np.trace(A @ B))


def test_F_matrices_of_the_slack_example_level():
    sol = solve(slack_example(1), method="lexsdp", keep_problems=True, eliminate=False)
    sdp = build_level_sdp(sol.level(2).problem)
    # unknowns [x, w1, w2, gamma]; epigraph residual r = [0.5 x - 2, w1, w2]
    assert sdp.n_var == 4 and sdp.block_sizes == (4, 1, 1, 1)
    Fs = sdp.F_matrices()
    assert len(Fs) == 5 and all(np.allclose(F, F.T) for F in Fs)
    np.testing.assert_allclose(Fs[4][0, 0], -1.0)  # gamma enters -M at (0, 0)
    np.testing.assert_allclose(Fs[1][0, 1], -0.5)  # x enters the residual with J = 0.5
    # At the optimum [3, 2, 0, gamma*] the LMI is negative semidefinite, with gamma* the cost
    zt = np.array([3.0, 2.0, 0.0, (0.5 * 3 - 2) ** 2 + 4.0])
    assert np.max(np.linalg.eigvalsh(sdp.F_of(zt))) <= 1e-9
    # ... and any smaller gamma violates it (Schur complement)
    zt[3] -= 1e-3
    assert np.max(np.linalg.eigvalsh(sdp.F_of(zt))) > 0


def test_schur_equivalence_on_random_points():
    rng = np.random.default_rng(2)
    sol = solve(slack_example(2), method="lexsdp", keep_problems=True, eliminate=False)
    problem = sol.level(2).problem
    qp = build_level_qp(problem)
    sdp = qp_to_sdp(qp, n_w=problem.r_i, n_slack_rows=problem.r_i)
    for _ in range(50):
        y = rng.normal(size=qp.n_y) * 3
        gamma = rng.uniform(0, 60)
        lmi_holds = np.max(np.linalg.eigvalsh(sdp.F_of(np.append(y, gamma)))) <= 1e-9
        qp_holds = qp.objective(y) <= gamma and np.all(qp.C @ y <= qp.d)
        assert lmi_holds == qp_holds


def test_structured_and_dense_forms_agree():
    rng = np.random.default_rng(1)
    sol = solve(slack_example(1), method="lexsdp", keep_problems=True)
    sdp = build_level_sdp(sol.level(2).problem)
    zt = rng.normal(size=sdp.n_var)
    F = sdp.F_of(zt)
    p = sdp.R.shape[0]
    r = sdp.R @ zt - sdp.s
    M = np.block([[np.array([[sdp.c @ zt]]), r[None, :]], [r[:, None], np.eye(p)]])
    np.testing.assert_allclose(F[: p + 1, : p + 1], -M)
    np.testing.assert_allclose(np.diag(F[p + 1 :, p + 1 :]), sdp.G @ zt - sdp.h)
    assert sdp.size == F.shape[0]
