"""Rotations: RPY angles, the RPY-rate map and the SO(3) exponential and logarithm."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lexsdp_teach.rotations import (
    rot_x,
    rot_y,
    rot_z,
    rpy,
    rpy_rate_matrix,
    rpy_to_matrix,
    so3_exp,
    so3_log,
)

STEP = 1e-6


@given(st.tuples(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1)))
@settings(max_examples=40, deadline=None)
def test_rpy_round_trip(angles):
    rotation = rpy_to_matrix(angles)
    np.testing.assert_allclose(rotation, rot_z(angles[2]) @ rot_y(angles[1]) @ rot_x(angles[0]))
    np.testing.assert_allclose(rpy(rotation), angles, atol=1e-9)


def test_rpy_at_gimbal_lock_reproduces_rotation():
    for pitch in (np.pi / 2, -np.pi / 2):
        rotation = rpy_to_matrix([0.4, pitch, 0.0])
        np.testing.assert_allclose(rpy_to_matrix(rpy(rotation)), rotation, atol=1e-9)


def test_rpy_rate_matrix_maps_rates_to_world_angular_velocity():
    rng = np.random.default_rng(20240616)
    for _ in range(5):
        angles = rng.uniform(-1.2, 1.2, 3)
        rates = rng.normal(size=3)
        rot_plus = rpy_to_matrix(angles + STEP * rates)
        rot_minus = rpy_to_matrix(angles - STEP * rates)
        omega = so3_log(rot_plus @ rot_minus.T) / (2 * STEP)
        np.testing.assert_allclose(rpy_rate_matrix(angles) @ rates, omega, atol=1e-8)


@given(st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2)))
@settings(max_examples=40, deadline=None)
def test_so3_exp_log_round_trip(vector):
    vector = np.array(vector)
    if np.linalg.norm(vector) > np.pi - 1e-3:
        vector = vector / np.linalg.norm(vector) * (np.pi - 1e-3)
    rotation = so3_exp(vector)
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(so3_log(rotation), vector, atol=1e-8)


def test_so3_log_near_pi():
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    rotation = so3_exp(np.pi * axis)
    np.testing.assert_allclose(so3_exp(so3_log(rotation)), rotation, atol=1e-9)


@pytest.mark.parametrize(
    "matrix, why",
    [
        (np.ones((3, 3)), "differs from I by up to 3"),
        (2.0 * np.eye(3), "det R = 8"),
        (np.diag([1.0, 1.0, -1.0]), "det R = -1"),  # a reflection
        (np.round(rpy_to_matrix([0.3, 0.2, 0.1]), 4), "differs from I by up to 9e-05"),
        (np.full((3, 3), np.nan), "NaN or inf"),
        (np.eye(2), "must be a (3, 3) rotation matrix or a (4, 4) transform"),
    ],
)
def test_rpy_and_so3_log_refuse_what_is_not_a_rotation(matrix, why):
    # they used to return angles for any 3x3 array: rpy(ones) gave (0.79, -0.62, 0.79)
    for function in (rpy, so3_log):
        with pytest.raises(ValueError, match=why.replace("(", r"\(").replace(")", r"\)")):
            function(matrix)


def test_rotations_with_round_off_and_transforms_are_accepted():
    R = rot_z(0.4) @ rot_y(-0.3) @ rot_x(1.1)
    noisy = R + 1e-9 * np.random.default_rng(0).normal(size=(3, 3))
    np.testing.assert_allclose(rpy(noisy), [1.1, -0.3, 0.4], atol=1e-8)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [1.0, 2.0, 3.0]
    np.testing.assert_allclose(so3_log(T), so3_log(R), atol=0)


def test_so3_exp_refuses_a_vector_that_is_not_three_finite_numbers():
    with pytest.raises(ValueError, match="contains NaN or inf"):
        so3_exp([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="3 numbers, got 2"):
        so3_exp([0.1, 0.2])
