"""The kinematic State: its caches against uncached kinematics, cross products, the loop's State."""

import numpy as np
import pytest
from robot_states import ARM, KINTON, kinton_state, planar_state

from lexsdp_teach.errors import TaskError
from lexsdp_teach.state import State, cross

RNG = np.random.default_rng(11)


def test_state_caches_equal_uncached_kinematics():
    for robot, make in ((ARM, planar_state), (KINTON, kinton_state)):
        state = make(RNG)
        queries = [
            (f, p) for f in range(len(robot.frame_names)) for p in (None, (0.01, -0.02, 0.03))
        ]
        for frame, point in queries + queries[::-1]:  # the second pass reads the caches
            fresh = State(robot, state.q, state.qd)
            np.testing.assert_array_equal(
                state.jacobian(frame, point), fresh.jacobian(frame, point)
            )
            np.testing.assert_array_equal(
                state.jacobian_dot(frame, point), fresh.jacobian_dot(frame, point)
            )
            np.testing.assert_array_equal(
                state.position(frame, point), fresh.position(frame, point)
            )
            np.testing.assert_allclose(
                state.drift(frame, point),
                fresh.jacobian_dot(frame, point) @ state.qd,
                rtol=1e-12,
                atol=1e-12,
            )
            np.testing.assert_allclose(
                state.velocity(frame, point),
                fresh.jacobian(frame, point)[:3] @ state.qd,
                atol=1e-12,
            )
    state = kinton_state(RNG)
    np.testing.assert_allclose(
        state.cog_jacobian() @ state.qd,
        sum(
            w * state.velocity(f, c)
            for w, f, c in zip(
                KINTON.link_masses / KINTON.arm_mass,
                KINTON.com_frames,
                KINTON.link_coms,
                strict=True,
            )
        ),
        atol=1e-12,
    )
    np.testing.assert_allclose(
        state.cog_drift(), state.cog_jacobian_dot() @ state.qd, rtol=1e-12, atol=1e-12
    )
    np.testing.assert_allclose(
        state.cog_offset_drift(),
        state.cog_offset_jacobian_dot() @ state.qd,
        rtol=1e-12,
        atol=1e-12,
    )
    assert state.q.flags.writeable is False
    with pytest.raises(TaskError, match="no link masses"):
        planar_state(RNG).cog()


def test_cross_matches_numpy():
    a, b = RNG.normal(size=(7, 3)), RNG.normal(size=(7, 3))
    np.testing.assert_allclose(cross(a, b), np.cross(a, b), atol=1e-15)
    np.testing.assert_allclose(cross(a[:, None], b[None, :4]), np.cross(a[:, None], b[None, :4]))


def test_the_loops_next_state_is_the_checked_one():
    q, qd = RNG.normal(size=10), RNG.normal(size=10)
    fast, checked = State._next(KINTON, q.copy(), qd.copy()), State(KINTON, q, qd)
    np.testing.assert_array_equal(fast.jacobian_dot(), checked.jacobian_dot())
    np.testing.assert_array_equal(fast.frames, checked.frames)
    assert fast.q.flags.writeable is False
    with pytest.raises(TaskError, match="NaN or inf"):  # the public check, on a bad step
        State._next(KINTON, np.full(10, np.nan), qd.copy())
