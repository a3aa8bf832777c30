import numpy as np
import pytest
from reference_problems import uam_like_stack

from lexsdp_teach import solve

pytest.importorskip("sdpap")


def test_sdpa_agrees_and_is_quiet(capfd):
    tasks = uam_like_stack(np.random.default_rng(8))
    ref = solve(tasks, method="lexqp", bounds=(-2.0, 2.0))
    sol = solve(tasks, method="lexsdp", backend="sdpa", bounds=(-2.0, 2.0))
    np.testing.assert_allclose(sol.x, ref.x, atol=1e-6)
    out, err = capfd.readouterr()
    assert out == "" and err == ""
    assert {lv.status for lv in sol.levels} <= {"solved", "certified", "analytic", "determined"}
