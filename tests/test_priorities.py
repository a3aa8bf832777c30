"""Priority tables and managers: Tables 2 and 3 on disk, the navigation/manipulation switch."""

import math

import numpy as np
import pytest
from reference_problems import TABLE2

from lexsdp_teach.datafiles import data_path
from lexsdp_teach.errors import StackError
from lexsdp_teach.priorities import NavigationManipulationManager, load_priority_table

TABLE = {"navigation": {"a": 1, "b": 2}, "manipulation": {"a": 2, "b": 1}}


def test_priority_tables_on_disk():
    table2 = load_priority_table(data_path("table2_priorities.csv"))
    assert table2["navigation"] == TABLE2["navigation"]
    assert table2["manipulation"] == TABLE2["manipulation"]
    table3 = load_priority_table(data_path("table3_priorities.csv"))
    assert table3["simulation_1"] == {
        "obstacle": 1,
        "joint_limits": 1,
        "position": 2,
        "orientation": 3,
    }
    assert table3["simulation_2"] == {
        "obstacle": 1,
        "joint_limits": 1,
        "position": 3,
        "orientation": 2,
    }


def test_manager_latch_hysteresis_and_columns():
    table = {"navigation": {"a": 1, "b": 2}, "manipulation": {"a": 2, "b": 1}}
    distance = iter([2.0, 0.5, 2.0, 0.5])
    latched = NavigationManipulationManager(
        table,
        lambda state: next(distance),
        1.0,
        extra={"c": 3},
        columns={"a": {"navigation": [0], "manipulation": [1, 2]}},
    )
    assert latched.columns()["a"].tolist() == [0]
    modes = [latched(t, None, None) and latched.mode for t in range(4)]
    assert modes == ["navigation", "manipulation", "manipulation", "manipulation"]
    assert latched.columns()["a"].tolist() == [1, 2]
    assert latched.tables["navigation"]["c"] == 3 and len(latched.switches) == 1
    distance = iter([0.5, 1.1, 1.3, 0.9])
    loose = NavigationManipulationManager(
        table, lambda state: next(distance), 1.0, latch=False, hysteresis=0.2
    )
    modes = [loose(t, None, None) and loose.mode for t in range(4)]
    assert modes == ["manipulation", "manipulation", "navigation", "manipulation"]
    loose.reset()
    assert loose.mode == "navigation" and loose.switches == []
    with pytest.raises(StackError, match="manipulation"):
        NavigationManipulationManager({"navigation": {}}, len, 1.0)
    with pytest.raises(StackError, match="switch_distance"):
        NavigationManipulationManager(table, len, 0.0)
    with pytest.raises(StackError, match="switch_distance"):
        NavigationManipulationManager(table, len, True)


@pytest.mark.parametrize("switch_distance", [math.nan, math.inf])
def test_manager_refuses_a_switch_distance_that_is_not_a_positive_number(switch_distance):
    # NaN used to be accepted: the arm then never switched to manipulation
    with pytest.raises(StackError, match="switch_distance must be a positive finite number"):
        NavigationManipulationManager(TABLE, lambda state: 1.0, switch_distance)


def test_manager_refuses_a_distance_that_is_no_function_and_a_nan_distance():
    with pytest.raises(StackError, match="distance must be a function of the State"):
        NavigationManipulationManager(TABLE, 3.0, 0.5)
    with pytest.raises(StackError, match="hysteresis must be a finite number"):
        NavigationManipulationManager(TABLE, len, 0.5, hysteresis=math.nan)
    manager = NavigationManipulationManager(TABLE, lambda state: np.nan, 0.5)
    # a NaN distance used to keep the navigation table for ever, without a word
    with pytest.raises(StackError, match="distance is NaN at t = 2.5 s"):
        manager(2.5, None)
