"""The certificate of a level's point: a soft row on its boundary does not hold the point there."""

import numpy as np
import pytest

from lexsdp_teach import Task, solve


def _line_over_half_planes():
    # level 1: x1 + x2 = 1; level 2: x1 >= 2, x2 >= 0, x1 <= 3, all soft. On the line the
    # violations are (2 - x1) and (x1 - 1): the optimum is x = (1.5, -0.5), cost 0.5. The point
    # (1, 0) sits on the boundary of x2 >= 0 with cost 1: moving along the line crosses that
    # boundary, and its slack grows only quadratically, so the cost still falls.
    return [
        Task.equality("line", [[1.0, 1.0]], [1.0], priority=1),
        Task.inequality("x1 >= 2", [[-1.0, 0.0]], [-2.0], priority=2),
        Task.inequality("x2 >= 0", [[0.0, -1.0]], [0.0], priority=2),
        Task.inequality("x1 <= 3", [[1.0, 0.0]], [3.0], priority=2),
    ]


@pytest.mark.parametrize("method", ["lexqp", "lexsdp"])
@pytest.mark.parametrize(
    "options", [{}, {"shortcut": False}, {"eliminate": False}, {"backend": "cvxpy"}]
)
def test_a_boundary_row_of_the_level_is_not_a_constraint(method, options):
    sol = solve(_line_over_half_planes(), method=method, **options)
    np.testing.assert_allclose(sol.x, [1.5, -0.5], atol=1e-6)
    np.testing.assert_allclose(sol.costs, [0.0, 0.5], atol=1e-9)
    assert sol.level(2).certificate.ok


def test_a_point_held_on_a_soft_boundary_is_refused():
    # the certificate also takes the steps that cross the level's own boundary rows, whoever
    # produced the point
    from lexsdp_teach.certify import certify_level
    from lexsdp_teach.problems import LevelProblem

    sol = solve(_line_over_half_planes(), method="lexqp", keep_problems=True)
    problem = sol.level(2).problem
    assert isinstance(problem, LevelProblem)
    x_wrong = np.array([1.0, 0.0])
    z = np.linalg.lstsq(problem.N, x_wrong - problem.x0, rcond=None)[0]
    for guessed in (False, True):
        cert = certify_level(problem, z, guessed=guessed)
        assert not cert.ok and cert.reason
