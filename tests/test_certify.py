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


def test_a_row_of_round_off_does_not_refuse_the_level():
    """At a singular configuration a Jacobian row is cos(pi/2) = 6e-17 times its entries: the
    rows of the arm's CoG offset at the UAM's arm joint 2 on 90 degrees, with a residual of
    0.104 no joint moves. The best step of the cost's model along it is 1e15 long, through the
    box; only its part inside the box counts (the decrement at t is D t (2 - t)), so the level
    is certified, and every configuration agrees. Before: SolverError at level 4, whatever
    the backend."""
    from lexsdp_teach.robot_tasks import build_all
    from lexsdp_teach.scenarios import uam_mission
    from lexsdp_teach.state import State

    scenario = uam_mission()
    q = np.zeros(scenario.robot.n)
    q[5] = np.pi / 2
    state = State(scenario.robot, q, np.zeros(scenario.robot.n))
    tasks = build_all(scenario.tasks, state, 0.0, list(range(1, 8)), dt=scenario.dt)
    cog = next(t for t in tasks if t.name == "arm_cog")
    assert 0 < np.abs(cog.J[1]).max() < 1e-15  # the row of round-off
    sols = [
        solve(tasks, bounds=scenario.bounds, **options)
        for options in ({}, {"backend": "daqp"}, {"method": "lexsdp"})
    ]
    for sol in sols:
        assert all(lv.certificate is None or lv.certificate.ok for lv in sol.levels)
        np.testing.assert_allclose(sol.costs, sols[0].costs, rtol=1e-7, atol=1e-9)
    assert sols[0].level(4).cost == pytest.approx(cog.rhs[1] ** 2, rel=1e-9)
