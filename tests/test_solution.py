import numpy as np
import pytest

from lexsdp_teach import Task, solve

STACK = [
    Task.inequality("limit", [1.0, 0.0], [1.0], priority=1),
    Task.equality("track", [1.0, 1.0], [3.0], priority=2),
    Task.equality("rest", np.eye(2), np.zeros(2), priority=3),
]


def test_solution_records():
    sol = solve(STACK, method="lexqp")
    np.testing.assert_allclose(sol.x, [1.0, 2.0], atol=1e-8)
    assert [lv.priority for lv in sol.levels] == [1, 2, 3]
    assert sol.level(2).residuals["track"] == pytest.approx([0.0], abs=1e-8)
    assert sol.residual("limit") == pytest.approx([0.0], abs=1e-8)
    assert sol.level(1).kept_rows["limit"].tolist() == [0]
    assert sol.level(1).locked_rows["limit"].tolist() == []
    assert sol.level(1).status in ("solved", "analytic") and sol.level(3).dof_after == 0
    assert sol.level(1).certificate.ok and sol.level(1).attempts
    assert sol.solve_time > 0 and all(lv.solve_time >= 0 for lv in sol.levels)
    text = sol.summary()
    assert "priority 2: track" in text
    with pytest.raises(KeyError):
        sol.level(9)
    with pytest.raises(KeyError):
        sol.residual("nope")
