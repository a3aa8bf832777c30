"""Shared test configuration: a non-interactive plotting backend, and the long closed-loop
runs that several test modules read (run once per session)."""

import os

import matplotlib
import pytest
from hypothesis import settings

# CI runs the property tests on the same examples every time, so that a red CI names a change,
# not a draw; a developer's run explores new examples (HYPOTHESIS_PROFILE=ci to reproduce CI).
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI") or os.environ.get("HYPOTHESIS_PROFILE") == "ci":
    settings.load_profile("ci")

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def planar_runs():
    """The two 4-link simulations of Table 3: ``(scenarios, results)`` keyed 1 and 2."""
    from lexsdp_teach.scenarios import planar4_scenario

    scenarios = {s: planar4_scenario(s) for s in (1, 2)}
    return scenarios, {s: scenarios[s].run(progress=False) for s in (1, 2)}


@pytest.fixture(scope="session")
def mission():
    """The UAM mission, ``(scenario, result)``."""
    from lexsdp_teach.scenarios import uam_mission

    scenario = uam_mission()
    return scenario, scenario.run(progress=False, jdot="fd")
