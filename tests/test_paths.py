"""Trapezoidal (uniformly accelerated) reference paths of Appendix B."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from lexsdp_teach.errors import TaskError
from lexsdp_teach.paths import TrapezoidalPath
from lexsdp_teach.robots import load_planar4_scenario


def _appendix_b_path():
    path = load_planar4_scenario()["path"]
    return TrapezoidalPath(path["points"], path["v_max"], path["a_max"]), path


def test_appendix_b_duration_and_end_points():
    path, data = _appendix_b_path()
    # L = 1.3 >= v^2/a = 0.5: trapezoid, T = L/v + v/a = 26 + 10 s.
    assert path.duration == pytest.approx(36.0)
    start, end = path.sample(0.0), path.sample(path.duration)
    np.testing.assert_allclose(start[0], [1.2, 0.8])
    np.testing.assert_allclose(end[0], [1.2, -0.5])
    np.testing.assert_allclose(start[1], 0.0)
    np.testing.assert_allclose(end[1], 0.0)
    times, position, velocity, acceleration = path.sample_grid(data["dt"])
    assert times.shape == (361,) and position.shape == (361, 2)
    assert np.max(np.linalg.norm(velocity, axis=1)) == pytest.approx(0.05)


def test_triangular_profile_when_segment_is_short():
    path = TrapezoidalPath([[0.0, 0.0], [0.1, 0.0]], v_max=1.0, a_max=0.5)
    assert path.duration == pytest.approx(2 * np.sqrt(0.1 / 0.5))
    _, peak, _ = path.sample(path.duration / 2)
    assert np.linalg.norm(peak) == pytest.approx(np.sqrt(0.1 * 0.5))


point_lists = st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=2, max_size=5)


@given(points=point_lists, v_max=st.floats(0.05, 2.0), a_max=st.floats(0.05, 2.0))
@example(points=[(0.0, 0.0), (0.0, 7.4e-160)], v_max=1.0, a_max=1.0)  # its square underflows
@settings(max_examples=30, deadline=None)
def test_profile_bounds_continuity_and_way_points(points, v_max, a_max):
    path = TrapezoidalPath(points, v_max, a_max)
    lengths = np.linalg.norm(np.diff(np.array(points), axis=0), axis=1)
    expected = np.where(
        lengths >= v_max**2 / a_max, lengths / v_max + v_max / a_max, 2 * np.sqrt(lengths / a_max)
    )
    assert path.duration == pytest.approx(expected.sum())
    for k, point in enumerate(points):
        position, velocity, _ = path.sample(path.segment_starts[k])
        np.testing.assert_allclose(position, point, atol=1e-9)
        np.testing.assert_allclose(velocity, 0.0, atol=1e-9)
    times = np.linspace(-1.0, path.duration + 1.0, 2001)
    position, velocity, acceleration = path.sample(times)
    assert np.all(np.linalg.norm(velocity, axis=1) <= v_max * (1 + 1e-9))
    assert np.all(np.linalg.norm(acceleration, axis=1) <= a_max * (1 + 1e-9))
    step = times[1] - times[0]
    jumps = np.linalg.norm(np.diff(position, axis=0), axis=1)
    assert np.all(jumps <= v_max * step * (1 + 1e-6) + 1e-12)


def test_velocity_and_acceleration_are_derivatives():
    path = TrapezoidalPath([[0.0, 0.0], [1.0, 1.0], [1.0, 3.0]], v_max=0.4, a_max=0.3)
    times = np.linspace(0.05, path.duration - 0.05, 97)
    h = 1e-6
    position_plus, velocity_plus, _ = path.sample(times + h)
    position_minus, velocity_minus, _ = path.sample(times - h)
    _, velocity, acceleration = path.sample(times)
    np.testing.assert_allclose((position_plus - position_minus) / (2 * h), velocity, atol=1e-6)
    smooth = np.all(
        np.abs((velocity_plus - velocity_minus) / (2 * h) - acceleration) < 1e-6, axis=1
    )
    assert smooth.mean() > 0.9  # only samples on an acceleration switch differ


@pytest.mark.parametrize(
    "points, v_max, a_max, message",
    [
        ([[0.0, 0.0]], 1.0, 1.0, "at least two points"),
        ([], 1.0, 1.0, "at least two points"),
        ([[0.0, np.nan], [1.0, 1.0]], 1.0, 1.0, "NaN"),
        ([[0.0, 0.0], [1.0, 1.0]], 0.0, 1.0, "v_max"),
        ([[0.0, 0.0], [1.0, 1.0]], 1.0, -2.0, "a_max"),
        ([[0.0, 0.0], [1.0, 1.0]], np.nan, 1.0, "v_max"),
    ],
)
def test_bad_paths_raise(points, v_max, a_max, message):
    with pytest.raises(TaskError, match=message):
        TrapezoidalPath(points, v_max, a_max)


def test_nan_time_and_bad_grid_step_raise():
    path = TrapezoidalPath([[0.0], [1.0]], 1.0, 1.0)
    with pytest.raises(TaskError, match="NaN"):
        path.sample(np.nan)
    with pytest.raises(TaskError, match="dt"):
        path.sample_grid(0.0)
