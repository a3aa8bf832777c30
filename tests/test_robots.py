"""Robot models: Jacobians vs finite differences, Table 1 vs an independent FK."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lexsdp_teach.errors import TaskError
from lexsdp_teach.robots import (
    DHChain,
    Kinton,
    PlanarArm,
    Robot,
    dh_transform,
    inverse_kinematics_planar,
    two_link_fk,
    two_link_jacobian,
)
from lexsdp_teach.robots.base import ChainLink, data_file
from lexsdp_teach.robots.dh import parse_dh_entry, read_dh_csv
from lexsdp_teach.robots.kinton import KINTON_FRAMES
from lexsdp_teach.rotations import (
    rot_x,
    rot_z,
    so3_log,
    transform,
)
from lexsdp_teach.state import State

STEP = 1e-6
RNG_SEED = 20240611
TABLE1 = read_dh_csv(data_file("table1_dh.csv"))


def _kinton():
    return Kinton.from_data()


def _robots():
    return {
        "planar2": PlanarArm([0.8, 0.5], name="planar2"),
        "planar4": PlanarArm.from_scenario(),
        "table1_modified": DHChain(TABLE1, "modified", name="table1_modified"),
        "table1_standard": DHChain(TABLE1, "standard", name="table1_standard"),
        "kinton": _kinton(),
    }


ROBOTS = _robots()


def _fd_position_jacobian(robot, q, frame, point):
    jac = np.zeros((3, robot.n))
    for j in range(robot.n):
        shift = np.zeros(robot.n)
        shift[j] = STEP
        jac[:, j] = (
            robot.position(q + shift, frame, point) - robot.position(q - shift, frame, point)
        ) / (2 * STEP)
    return jac


def _fd_angular_jacobian(robot, q, frame):
    # omega dt = log(R(q + h e_j) R(q - h e_j)^T) / 2h, the world-frame angular velocity.
    jac = np.zeros((3, robot.n))
    for j in range(robot.n):
        shift = np.zeros(robot.n)
        shift[j] = STEP
        rot_plus = robot.pose(q + shift, frame)[:3, :3]
        rot_minus = robot.pose(q - shift, frame)[:3, :3]
        jac[:, j] = so3_log(rot_plus @ rot_minus.T) / (2 * STEP)
    return jac


@pytest.mark.parametrize("robot_name", list(ROBOTS))
def test_jacobian_matches_finite_differences_on_every_frame(robot_name):
    robot = ROBOTS[robot_name]
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, robot.n)
        point = rng.uniform(-0.2, 0.2, 3)
        for frame in range(len(robot.frame_names)):
            jac = robot.jacobian(q, frame, point)
            assert jac.shape == (6, robot.n)
            np.testing.assert_allclose(
                jac[:3], _fd_position_jacobian(robot, q, frame, point), atol=1e-7
            )
            np.testing.assert_allclose(jac[3:], _fd_angular_jacobian(robot, q, frame), atol=1e-7)


@pytest.mark.parametrize("robot_name", list(ROBOTS))
def test_jacobian_dot_matches_finite_differences_along_qd(robot_name):
    robot = ROBOTS[robot_name]
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, robot.n)
        qd = rng.normal(size=robot.n)
        point = rng.uniform(-0.2, 0.2, 3)
        for frame in (1, len(robot.frame_names) // 2, -1):
            analytic = robot.jacobian_dot(q, qd, frame, point)
            numeric = (
                robot.jacobian(q + STEP * qd, frame, point)
                - robot.jacobian(q - STEP * qd, frame, point)
            ) / (2 * STEP)
            np.testing.assert_allclose(analytic, numeric, atol=1e-7)


def test_frame_accepts_names_and_negative_indices():
    robot = ROBOTS["kinton"]
    q = np.linspace(-1, 1, robot.n)
    np.testing.assert_allclose(robot.pose(q, "ee"), robot.pose(q, -1))
    np.testing.assert_allclose(robot.pose(q, "platform"), robot.pose(q, 1))
    np.testing.assert_allclose(robot.jacobian(q, "link3"), robot.jacobian(q, 5))
    assert robot.frames(q).shape == (len(robot.frame_names), 4, 4)
    with pytest.raises(ValueError, match="unknown frame"):
        robot.pose(q, "elbow")
    with pytest.raises(ValueError, match="index"):
        robot.pose(q, 42)


@given(
    q1=st.floats(-np.pi, np.pi),
    q2=st.floats(-np.pi, np.pi),
    l1=st.floats(0.1, 2.0),
    l2=st.floats(0.1, 2.0),
)
@settings(max_examples=30, deadline=None)
def test_two_link_formulas_equal_the_general_planar_arm(q1, q2, l1, l2):
    arm = PlanarArm([l1, l2])
    q = np.array([q1, q2])
    np.testing.assert_allclose(two_link_jacobian(q, l1, l2), arm.planar_jacobian(q), atol=1e-12)
    transform = two_link_fk(q, l1, l2)
    pose = arm.pose(q)
    np.testing.assert_allclose(transform[:2, 2], pose[:2, 3], atol=1e-12)
    np.testing.assert_allclose(transform[:2, :2], pose[:2, :2], atol=1e-12)


def test_planar_helpers_shapes_and_joint_positions():
    arm = ROBOTS["planar4"]
    q = np.array([0.3, 0.4, 0.5, -0.2])
    points = arm.joint_positions(q)
    assert points.shape == (5, 2)
    angles = np.cumsum(q)
    expected = np.vstack(
        [
            [0, 0],
            np.cumsum(
                arm.lengths[:, None] * np.column_stack([np.cos(angles), np.sin(angles)]), axis=0
            ),
        ]
    )
    np.testing.assert_allclose(points, expected, atol=1e-12)
    assert arm.planar_jacobian(q).shape == (3, 4)
    assert arm.planar_jacobian_dot(q, np.ones(4)).shape == (3, 4)
    np.testing.assert_allclose(arm.planar_jacobian(q)[2], np.ones(4))


def test_appendix_b_arm_from_data():
    arm = ROBOTS["planar4"]
    np.testing.assert_allclose(arm.lengths, [0.5, 0.433, 0.35, 0.22])
    np.testing.assert_allclose(np.rad2deg(arm.joint_limits[1:3]), [[0.1, 180], [0.1, 180]])
    assert np.all(np.isinf(arm.joint_limits[[0, 3]]))


def test_start_pose_inverse_kinematics():
    arm = ROBOTS["planar4"]
    low, high = arm.joint_limits[1:3, 0], arm.joint_limits[1:3, 1]
    # Reachable angle: the full pose (position and 60 deg) is met exactly.
    q, info = inverse_kinematics_planar(
        arm, [1.2, 0.8], np.deg2rad(60), [0.3, 0.5, 0.5, 0.5], return_info=True
    )
    assert info["reached"]
    np.testing.assert_allclose(arm.position(q)[:2], [1.2, 0.8], atol=1e-8)
    assert np.isclose(np.cos(np.sum(q) - np.deg2rad(60)), 1.0)
    assert np.all(q[1:3] >= low - 1e-12) and np.all(q[1:3] <= high + 1e-12)
    # The Appendix B start pose (90 deg) is out of reach by 0.05 m: position is kept exactly,
    # the angle is the closest reachable one (about 74.2 deg), joints 2 and 3 stay in limits.
    q, info = inverse_kinematics_planar(
        arm, [1.2, 0.8], np.pi / 2, [0.3, 0.5, 0.5, 0.5], return_info=True
    )
    assert not info["reached"]
    np.testing.assert_allclose(arm.position(q)[:2], [1.2, 0.8], atol=1e-8)
    assert np.all(q[1:3] >= low - 1e-12) and np.all(q[1:3] <= high + 1e-12)
    reach_123 = np.sum(arm.lengths[:3])
    wrist = np.array([1.2, 0.8]) - arm.lengths[3] * np.array([0.0, 1.0])
    assert np.linalg.norm(wrist) > reach_123
    assert abs(np.rad2deg(np.sum(q)) - 74.22) < 0.1


# ---------------------------------------------------------------- Table 1 / Kinton


def _rz(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _rx(alpha):
    c, s = np.cos(alpha), np.sin(alpha)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _translate(x=0.0, y=0.0, z=0.0):
    matrix = np.eye(4)
    matrix[:3, 3] = [x, y, z]
    return matrix


TABLE1_PRINTED = [  # (theta offset, d, alpha, a) written out from the thesis's Table 1
    (0.0, 0.0, 0.0, 0.0),
    (-np.pi / 2, 0.0, -np.pi / 2, 0.0),
    (-np.pi / 2, 0.0, -np.pi / 2, 0.0),
    (0.0, 0.0, 0.0, 0.065),
    (np.pi / 2, 0.065, 0.0, 0.065),
    (0.0, 0.0, np.pi / 2, 0.0),
]


def _craig_fk(q_arm):
    pose = np.eye(4)
    for q_i, (offset, d, alpha, a) in zip(q_arm, TABLE1_PRINTED, strict=True):
        pose = pose @ _rx(alpha) @ _translate(x=a) @ _rz(q_i + offset) @ _translate(z=d)
    return pose


def test_table1_csv_is_read_as_printed():
    np.testing.assert_allclose(TABLE1, np.array(TABLE1_PRINTED), atol=1e-15)
    assert parse_dh_entry("q2-pi/2", "q2") == pytest.approx(-np.pi / 2)
    assert parse_dh_entry("3pi/4") == pytest.approx(0.75 * np.pi)
    with pytest.raises(ValueError, match="cannot read"):
        parse_dh_entry("sqrt(2)")


def test_kinton_arm_forward_kinematics_against_independent_product():
    robot = _kinton()
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(5):
        q = rng.uniform(-2.5, 2.5, 10)
        x, y, z, yaw = q[:4]
        platform = _translate(x, y, z) @ _rz(yaw)
        np.testing.assert_allclose(robot.pose(q, "platform"), platform, atol=1e-12)
        link6 = platform @ robot.mount @ _craig_fk(q[4:])
        np.testing.assert_allclose(robot.pose(q, "link6"), link6, atol=1e-12)
        np.testing.assert_allclose(robot.pose(q, "ee"), link6 @ robot.tool, atol=1e-12)
        np.testing.assert_allclose(robot.platform_position(q), [x, y, z])


def test_dh_transform_conventions():
    theta, d, alpha, a = 0.3, 0.2, -0.7, 0.4
    np.testing.assert_allclose(
        dh_transform(theta, d, alpha, a, "standard"),
        _rz(theta) @ _translate(z=d) @ _translate(x=a) @ _rx(alpha),
    )
    np.testing.assert_allclose(
        dh_transform(theta, d, alpha, a, "modified"),
        _rx(alpha) @ _translate(x=a) @ _rz(theta) @ _translate(z=d),
    )
    with pytest.raises(ValueError, match="convention"):
        dh_transform(theta, d, alpha, a, "craig")


def test_table1_rank_standard_is_deficient_modified_is_full():
    standard = ROBOTS["table1_standard"]
    modified = ROBOTS["table1_modified"]
    rng = np.random.default_rng(RNG_SEED + 3)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 6)
        assert np.linalg.matrix_rank(standard.jacobian(q), tol=1e-9) == 5
        assert np.linalg.matrix_rank(modified.jacobian(q), tol=1e-9) == 6
        jac = standard.jacobian(q)
        np.testing.assert_allclose(jac[:, 0], jac[:, 1], atol=1e-12)  # coaxial joints 1 and 2
    assert _kinton().convention == "modified"


def test_kinton_frames_and_data():
    robot = _kinton()
    assert robot.n == 10
    assert robot.frame_names == (
        "world",
        "platform",
        "arm_base",
        "link1",
        "link2",
        "link3",
        "link4",
        "link5",
        "link6",
        "ee",
    )
    assert KINTON_FRAMES == robot.frame_names  # the exported constant names the chain's frames
    assert robot.link_masses.shape == (6,) and np.all(robot.link_masses > 0)
    assert robot.joint_limits.shape == (10, 2)
    assert np.all(robot.velocity_limits > 0) and np.all(robot.acceleration_limits > 0)
    q = np.zeros(10)
    q[2] = 1.0
    # The mount hangs the arm below the platform at q = 0.
    assert robot.position(q, "ee")[2] < 1.0


def _fd(function, q, size):
    jac = np.zeros((size, q.size))
    for j in range(q.size):
        shift = np.zeros(q.size)
        shift[j] = STEP
        jac[:, j] = (function(q + shift) - function(q - shift)) / (2 * STEP)
    return jac


def test_kinton_cog_jacobians_match_finite_differences():
    robot = _kinton()
    rng = np.random.default_rng(RNG_SEED + 4)
    for _ in range(3):
        q = rng.uniform(-2, 2, 10)
        qd = rng.normal(size=10)
        np.testing.assert_allclose(robot.cog_jacobian(q), _fd(robot.cog, q, 3), atol=1e-8)
        np.testing.assert_allclose(
            robot.cog_jacobian_dot(q, qd),
            (robot.cog_jacobian(q + STEP * qd) - robot.cog_jacobian(q - STEP * qd)) / (2 * STEP),
            atol=1e-7,
        )
        offset_jac = robot.cog_offset_jacobian(q)
        np.testing.assert_allclose(offset_jac, _fd(robot.cog_offset, q, 2), atol=1e-8)
        np.testing.assert_allclose(offset_jac[:, :4], 0.0, atol=1e-12)
        np.testing.assert_allclose(
            robot.cog_offset_jacobian_dot(q, qd),
            (robot.cog_offset_jacobian(q + STEP * qd) - robot.cog_offset_jacobian(q - STEP * qd))
            / (2 * STEP),
            atol=1e-7,
        )


def test_kinton_cog_is_mass_weighted_and_offset_in_yaw_frame():
    robot = _kinton()
    q = np.linspace(-1.0, 1.0, 10)
    coms = robot.link_com_positions(q)
    expected = (robot.link_masses[:, None] * coms).sum(axis=0) / robot.link_masses.sum()
    np.testing.assert_allclose(robot.cog(q), expected)
    offset = rot_z(q[3]).T @ (robot.cog(q) - q[:3])
    np.testing.assert_allclose(robot.cog_offset(q), offset[:2])
    turned = q.copy()
    turned[:4] = [3.0, -2.0, 1.5, 2.0]
    np.testing.assert_allclose(robot.cog_offset(turned), robot.cog_offset(q), atol=1e-12)


# ---------------------------------------------------------------- input validation


@pytest.mark.parametrize("robot_name", ["planar4", "kinton"])
def test_wrong_q_raises_clear_error(robot_name):
    robot = ROBOTS[robot_name]
    with pytest.raises(TaskError, match=rf"{robot.name}.*shape \({robot.n},\).*\({robot.n - 1},\)"):
        robot.jacobian(np.zeros(robot.n - 1))
    bad = np.zeros(robot.n)
    bad[1] = np.nan
    with pytest.raises(TaskError, match="NaN"):
        robot.position(bad)
    with pytest.raises(TaskError, match="not numeric"):
        robot.check_q(["a"] * robot.n)
    with pytest.raises(TaskError, match="q_dot"):
        robot.jacobian_dot(np.zeros(robot.n), np.zeros(robot.n + 2))


def test_bad_robot_definitions_raise():
    with pytest.raises(ValueError, match="positive"):
        PlanarArm([0.5, -0.1])
    with pytest.raises(ValueError, match="kind"):
        ChainLink("spherical")
    with pytest.raises(ValueError, match="no joint"):
        Robot("empty", [ChainLink("fixed", frame_name="tip")])
    with pytest.raises(ValueError, match=r"\(n, 4\)"):
        DHChain([[0, 0, 0]])
    with pytest.raises(TaskError, match="2 finite"):
        two_link_jacobian([0.1, np.nan], 1, 1)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: ChainLink("revolute", before=2.0 * np.eye(4)), r"last row \(0, 0, 0, 1\)"),
        (
            lambda: ChainLink("revolute", after=np.diag([1.0, 1.0, 1.0, 1.0]) + np.eye(4, k=1) / 2),
            "rotation block of after is not a rotation matrix",
        ),
        (lambda: ChainLink("revolute", after=np.diag([1.0, 1.0, -1.0, 1.0])), r"det R = -1"),
        (lambda: Robot("r", [ChainLink("revolute")], base=np.ones((4, 4))), "r: base pose"),
        (lambda: Robot("r", [ChainLink("revolute", joint_name="j")] * 2), r"joint names \['j'\]"),
    ],
)
def test_chains_refuse_elements_that_are_not_rigid_and_repeated_joint_names(make, match):
    # a scaled, sheared or mirrored element used to give poses the Jacobians do not describe
    with pytest.raises(ValueError, match=match):
        make()


def test_prismatic_chain_jacobian():
    robot = Robot(
        "slider",
        [
            ChainLink("prismatic", frame_name="carriage"),
            ChainLink("revolute", after=_translate(x=0.5), frame_name="tip"),
        ],
    )
    q = np.array([0.3, 0.4])
    np.testing.assert_allclose(robot.position(q), [0.5 * np.cos(0.4), 0.5 * np.sin(0.4), 0.3])
    np.testing.assert_allclose(
        robot.jacobian(q)[:3], _fd_position_jacobian(robot, q, -1, None), atol=1e-8
    )


def test_drift_is_jacobian_dot_times_qd_on_mixed_chains():
    """J-dot q-dot of State.drift on every robot and on slides after turns (and turns after)."""
    mixed = Robot(
        "mixed",
        [
            ChainLink("revolute", after=_translate(x=0.4), frame_name="arm"),
            ChainLink("prismatic", before=transform(rot_x(0.7)), frame_name="slide"),
            ChainLink("revolute", after=_translate(y=0.3), frame_name="wrist"),
            ChainLink("prismatic", after=_translate(z=0.2), frame_name="tip"),
        ],
    )
    rng = np.random.default_rng(RNG_SEED + 2)
    for robot in (*ROBOTS.values(), mixed):
        for _ in range(3):
            state = State(robot, rng.uniform(-np.pi, np.pi, robot.n), rng.normal(size=robot.n))
            point = rng.uniform(-0.2, 0.2, 3)
            for frame in range(len(robot.frame_names)):
                for where in (None, point):
                    np.testing.assert_allclose(
                        state.drift(frame, where),
                        state.jacobian_dot(frame, where) @ state.qd,
                        rtol=1e-12,
                        atol=1e-12,
                    )
