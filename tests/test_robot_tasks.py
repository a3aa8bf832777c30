"""Robot tasks: Jacobians against finite differences, signs of the inequalities, errors."""

import numpy as np
import pytest

from lexsdp_teach import robot_tasks as rt
from lexsdp_teach.errors import TaskError
from lexsdp_teach.robots import Kinton, PlanarArm
from lexsdp_teach.rotations import rpy, rpy_to_matrix, so3_log
from lexsdp_teach.tasks import Task

RNG = np.random.default_rng(20240611)
H = 1e-6


@pytest.fixture(scope="module")
def arm():
    return PlanarArm.from_scenario()


@pytest.fixture(scope="module")
def kinton():
    return Kinton.from_data()


def random_state(robot, scale=1.0):
    q = RNG.uniform(-1.0, 1.0, robot.n) * scale
    limits = robot.joint_limits
    q = np.clip(q, limits[:, 0] + 0.05, limits[:, 1] - 0.05)
    qd = RNG.normal(size=robot.n)
    return q, qd


def fd_jacobian(sigma, q):
    cols = []
    for j in range(q.size):
        dq = np.zeros_like(q)
        dq[j] = H
        cols.append(np.atleast_1d(sigma(q + dq) - sigma(q - dq)) / (2 * H))
    return np.column_stack(cols)


def second_derivative(sigma, q, qd, qdd, h=1e-4, wrap=False):
    """sigma along q(t) = q + qd t + qdd t^2 / 2: (sigma_dot(0), sigma_ddot(0))."""
    def at(t):
        return np.atleast_1d(np.asarray(sigma(q + qd * t + 0.5 * qdd * t * t), dtype=float))

    s_m, s_0, s_p = at(-h), at(0.0), at(h)
    d_p, d_m = s_p - s_0, s_0 - s_m
    if wrap:
        d_p, d_m = rt.wrap_angle(d_p), rt.wrap_angle(d_m)
    return (d_p + d_m) / (2 * h), (d_p - d_m) / h**2


def check_equality_law(task, sigma, error, q, qd, k_d, k_p, wrap=False):
    r"""J qdd - rhs == -(e'' + K_D e' + K_P e) for a random qdd, with sigma_d constant."""
    qdd = RNG.normal(size=q.size)
    s_dot, s_ddot = second_derivative(sigma, q, qd, qdd, wrap=wrap)
    lhs = task.J @ qdd - task.rhs
    expected = s_ddot + k_d * s_dot - k_p * error
    np.testing.assert_allclose(lhs, expected, atol=2e-5 * (1 + np.abs(expected).max()))


def check_inequality_law(task, sigma, q, qd, k_d, k_p):
    r"""J qdd - rhs == sigma'' + (l1+l2) sigma' + l1 l2 sigma (Gronwall twice)."""
    qdd = RNG.normal(size=q.size)
    s_dot, s_ddot = second_derivative(sigma, q, qd, qdd)
    lhs = task.J @ qdd - task.rhs
    expected = s_ddot + k_d * s_dot + k_p * np.atleast_1d(sigma(q))
    np.testing.assert_allclose(lhs, expected, atol=2e-5 * (1 + np.abs(expected).max()))


# ----------------------------------------------------------------- gains
def test_gains_from_poles_and_bad_poles():
    k_d, k_p = rt.gains((2.0, 3.0), 2)
    np.testing.assert_allclose(k_d, [5.0, 5.0])
    np.testing.assert_allclose(k_p, [6.0, 6.0])
    k_d, k_p = rt.gains(([1.0, 2.0], [3.0, 4.0]), 2)
    np.testing.assert_allclose(k_d, [4.0, 6.0])
    np.testing.assert_allclose(k_p, [3.0, 8.0])
    with pytest.raises(TaskError, match="not positive"):
        rt.gains((0.0, 1.0), 1)
    with pytest.raises(TaskError, match="not positive"):
        rt.gains((-1.0, 1.0), 1)
    with pytest.raises(TaskError, match="pair"):
        rt.gains(3.0, 1)
    with pytest.raises(TaskError, match="rows"):
        rt.gains(([1.0, 2.0, 3.0], [1.0, 2.0, 3.0]), 2)


def test_wrap_angle():
    np.testing.assert_allclose(rt.wrap_angle([3 * np.pi, -np.pi, 0.1 - 2 * np.pi]),
                               [np.pi, np.pi, 0.1])


# ----------------------------------------------------------------- obstacle
@pytest.mark.parametrize("frame", [1, 2, 3, -1])
def test_obstacle_jacobian_and_law_planar(arm, frame):
    center, d_min, poles = np.array([1.3, 0.1]), 0.4, (10.0, 7.0)
    k_d, k_p = 17.0, 70.0

    def sigma(x):
        e = arm.position(x, frame)[:2] - center
        return d_min**2 - e @ e

    for _ in range(3):
        q, qd = random_state(arm)
        task, info = rt.obstacle_avoidance(arm, q, qd, center=center, d_min=d_min, poles=poles,
                                           frame=frame, return_info=True)
        assert not task.is_equality and task.J.shape == (1, arm.n)
        np.testing.assert_allclose(task.J, fd_jacobian(sigma, q), atol=1e-7)
        assert info["value"][0] == pytest.approx(sigma(q))
        check_inequality_law(task, sigma, q, qd, k_d, k_p)


def test_obstacle_sphere_point_on_kinton(kinton):
    center, d_min = np.array([0.5, -0.2, 1.1]), 0.6
    point = np.array([0.01, 0.02, 0.03])

    def sigma(x):
        e = kinton.position(x, "link4", point) - center
        return d_min**2 - e @ e

    q, qd = random_state(kinton)
    q[2] = 1.0
    task = rt.obstacle_avoidance(kinton, q, qd, center=center, d_min=d_min, poles=(3.0, 4.0),
                                 frame="link4", point=point)
    np.testing.assert_allclose(task.J, fd_jacobian(sigma, q), atol=1e-7)
    check_inequality_law(task, sigma, q, qd, 7.0, 12.0)


def test_obstacle_sign_pushes_out_of_the_safety_region(arm):
    """A point inside the region, at rest: every feasible qdd moves it away (sigma'' < 0)."""
    center = np.array([1.3, 0.1])
    q = np.array([0.3, 0.6, 0.6, 0.4])
    p = arm.position(q, 3)[:2]
    d_min = np.linalg.norm(p - center) + 0.05  # inside by 5 cm
    task = rt.obstacle_avoidance(arm, q, np.zeros(4), center=center, d_min=d_min,
                                 poles=(10.0, 10.0), frame=3)
    assert task.rhs[0] < 0  # with the printed +l1 l2 sigma it would be > 0
    # the least-norm qdd that meets the row moves the point outwards
    qdd = task.J[0] * task.rhs[0] / (task.J[0] @ task.J[0])
    p_next = arm.position(q + 0.5 * qdd * 0.01**2, 3)[:2]
    assert np.linalg.norm(p_next - center) > np.linalg.norm(p - center)


def test_obstacle_bad_input(arm):
    q = np.zeros(4)
    with pytest.raises(TaskError, match="d_min"):
        rt.obstacle_avoidance(arm, q, q, center=[1, 0], d_min=0.0, poles=(1, 1))
    with pytest.raises(TaskError, match="center"):
        rt.obstacle_avoidance(arm, q, q, center=[1, 0, 0, 0], d_min=1.0, poles=(1, 1))
    with pytest.raises(TaskError, match="not positive"):
        rt.obstacle_avoidance(arm, q, q, center=[1, 0], d_min=1.0, poles=(1, -1))
    with pytest.raises(TaskError, match="shape"):
        rt.obstacle_avoidance(arm, np.zeros(3), q, center=[1, 0], d_min=1.0, poles=(1, 1))


def test_finite_difference_jdot_option(arm):
    """(65): with J_prev from the previous sample the rhs approaches the analytic one."""
    q, qd = random_state(arm)
    dt = 1e-4
    q_prev = q - qd * dt
    kwargs = dict(center=[1.3, 0.1], d_min=0.4, poles=(10.0, 10.0), frame=3)
    _, info_prev = rt.obstacle_avoidance(arm, q_prev, qd, return_info=True, **kwargs)
    analytic = rt.obstacle_avoidance(arm, q, qd, **kwargs)
    fd = rt.obstacle_avoidance(arm, q, qd, J_prev=info_prev["J"], dt=dt, **kwargs)
    np.testing.assert_allclose(fd.rhs, analytic.rhs, rtol=1e-3, atol=1e-3)
    with pytest.raises(TaskError, match="sampling time"):
        rt.obstacle_avoidance(arm, q, qd, J_prev=info_prev["J"], **kwargs)
    with pytest.raises(TaskError, match="shape"):
        rt.obstacle_avoidance(arm, q, qd, J_prev=np.zeros((2, 4)), dt=dt, **kwargs)


# ----------------------------------------------------------------- joint limits
def test_joint_position_limits_rows_and_law(arm):
    q, qd = random_state(arm)
    task, info = rt.joint_position_limits(arm, q, qd, poles=(2.5, 2.5), return_info=True)
    # joints 2 and 3 (indices 1, 2) are limited on both sides; 1 and 4 are skipped
    np.testing.assert_array_equal(info["lower_joints"], [1, 2])
    np.testing.assert_array_equal(info["upper_joints"], [1, 2])
    assert task.J.shape == (4, 4) and not task.is_equality
    lower, upper = arm.joint_limits[:, 0], arm.joint_limits[:, 1]

    def sigma(x):
        return np.concatenate([lower[[1, 2]] - x[[1, 2]], x[[1, 2]] - upper[[1, 2]]])

    np.testing.assert_allclose(task.J, fd_jacobian(sigma, q), atol=1e-8)
    check_inequality_law(task, sigma, q, qd, 5.0, 6.25)


def test_joint_limit_sign_pushes_back_inside(arm):
    """Joint 2 below its lower limit at rest: the task demands qdd_2 > 0."""
    q = np.array([0.3, -0.1, 0.5, 0.2])
    task = rt.joint_position_limits(arm, q, np.zeros(4), poles=(2.5, 2.5), joints=[1])
    assert task.J.shape == (2, 4)
    # row 0: -qdd_2 <= rhs < 0  =>  qdd_2 >= -rhs > 0
    assert task.rhs[0] < 0
    q = np.array([0.3, 3.3, 0.5, 0.2])  # above the upper limit
    task = rt.joint_position_limits(arm, q, np.zeros(4), poles=(2.5, 2.5), joints=[1])
    assert task.rhs[1] < 0  # qdd_2 <= rhs < 0


def test_joint_limits_bad_input(arm):
    q = np.zeros(4)
    with pytest.raises(TaskError, match="no selected joint"):
        rt.joint_position_limits(arm, q, q, poles=(1, 1), joints=[0, 3])
    with pytest.raises(TaskError, match="above"):
        rt.joint_position_limits(arm, q, q, poles=(1, 1), lower=[1, 0, 0, 0],
                                 upper=[0, 1, 1, 1])
    with pytest.raises(TaskError, match="not positive"):
        rt.joint_position_limits(arm, q, q, poles=(0, 1))
    with pytest.raises(TaskError, match="positive"):
        rt.joint_velocity_limits(arm, q, q, pole=0.0, lower=-np.ones(4), upper=np.ones(4))


def test_joint_velocity_limits(kinton):
    q, qd = random_state(kinton)
    qd[4] = 2.5  # above v_max = 2 of q1
    task, info = rt.joint_velocity_limits(kinton, q, qd, pole=4.0, return_info=True)
    assert task.J.shape == (20, 10)
    np.testing.assert_allclose(task.rhs, -4.0 * info["value"])
    row = 10 + 4  # upper row of q1
    assert task.J[row, 4] == 1.0 and task.rhs[row] < 0  # must decelerate
    # first-order Gronwall: sigma' + l1 sigma = J qdd - rhs
    qdd = RNG.normal(size=10)
    vmax = kinton.velocity_limits
    sig_dot = np.concatenate([-qdd, qdd])
    sig = np.concatenate([-vmax - qd, qd - vmax])
    np.testing.assert_allclose(task.J @ qdd - task.rhs, sig_dot + 4.0 * sig)


def test_acceleration_bounds_and_minimization(arm):
    lower, upper = rt.acceleration_bounds(2.0, 4)
    np.testing.assert_array_equal(lower, -2 * np.ones(4))
    np.testing.assert_array_equal(upper, 2 * np.ones(4))
    lower, upper = rt.acceleration_bounds([1, 2, 3])
    np.testing.assert_array_equal(upper, [1, 2, 3])
    with pytest.raises(TaskError, match="positive"):
        rt.acceleration_bounds([1, 0, 3])
    with pytest.raises(TaskError, match="joints"):
        rt.acceleration_bounds([1, 2], 4)
    task = rt.acceleration_minimization(arm, np.zeros(4), np.zeros(4), priority=5)
    np.testing.assert_array_equal(task.J, np.eye(4))
    np.testing.assert_array_equal(task.rhs, np.zeros(4))
    assert task.priority == 5 and task.is_equality


# ----------------------------------------------------------------- planar tracking
def test_planar_position_tracking(arm):
    k_d, k_p = np.array([8.0, 11.0]), np.array([3.0, 30.25])
    from lexsdp_teach.clik import poles_from_gains

    poles = poles_from_gains(k_d, k_p)
    np.testing.assert_allclose(rt.gains(poles, 2), (k_d, k_p))
    target = np.array([1.2, 0.3])
    for _ in range(3):
        q, qd = random_state(arm)
        task, info = rt.planar_position_tracking(arm, q, qd, position=target, poles=poles,
                                                 return_info=True)
        assert task.J.shape == (2, 4)

        def sigma(x):
            return arm.position(x)[:2]

        np.testing.assert_allclose(task.J, fd_jacobian(sigma, q), atol=1e-7)
        check_equality_law(task, sigma, target - sigma(q), q, qd, k_d, k_p)
        np.testing.assert_allclose(info["error"], target - sigma(q))


def test_planar_position_tracking_reference_terms(arm):
    q, qd = random_state(arm)
    v_d, a_d = np.array([0.1, -0.2]), np.array([0.01, 0.03])
    base = rt.planar_position_tracking(arm, q, qd, position=[1, 0], poles=(1.0, 2.0))
    moving = rt.planar_position_tracking(arm, q, qd, position=[1, 0], poles=(1.0, 2.0),
                                         velocity=v_d, acceleration=a_d)
    np.testing.assert_allclose(moving.rhs - base.rhs, a_d + 3.0 * v_d)


@pytest.mark.parametrize("form", ["angle", "cos"])
def test_planar_orientation_tracking(arm, form):
    angle = np.pi / 2
    for _ in range(3):
        q, qd = random_state(arm)
        task, info = rt.planar_orientation_tracking(arm, q, qd, angle=angle, poles=(2.0, 3.0),
                                                    form=form, return_info=True)
        if form == "angle":
            def sigma(x):
                return np.sum(x)

            error = rt.wrap_angle(angle - np.sum(q))
        else:
            def sigma(x):
                return np.cos(np.sum(x))

            error = np.cos(angle) - np.cos(np.sum(q))
        np.testing.assert_allclose(task.J, fd_jacobian(sigma, q), atol=1e-7)
        check_equality_law(task, sigma, np.array([error]), q, qd, 5.0, 6.0)
        assert info["angle"] == pytest.approx(rt.wrap_angle(np.sum(q)))


def test_cos_orientation_is_ill_posed(arm):
    """cos task: J vanishes at 0 and 180 deg; at +-90 deg both fulfil it."""
    q0 = np.array([0.5, 0.3, 0.2, -1.0])  # sum 0
    task = rt.planar_orientation_tracking(arm, q0, np.zeros(4), angle=np.pi / 2,
                                          poles=(1, 1), form="cos")
    np.testing.assert_allclose(task.J, 0.0, atol=1e-12)
    up = np.array([0.5, 0.3, 0.2, np.pi / 2 - 1.0])
    down = np.array([0.5, 0.3, 0.2, -np.pi / 2 - 1.0])
    for q in (up, down):
        _, info = rt.planar_orientation_tracking(arm, q, np.zeros(4), angle=np.pi / 2,
                                                 poles=(1, 1), form="cos", return_info=True)
        assert abs(info["error"][0]) < 1e-12
    _, info = rt.planar_orientation_tracking(arm, down, np.zeros(4), angle=np.pi / 2,
                                             poles=(1, 1), form="angle", return_info=True)
    assert info["error"][0] == pytest.approx(np.pi)


def test_orientation_angle_error_is_wrapped(arm):
    q = np.array([3.0, 0.3, 0.2, 0.0])  # sum 3.5 rad = -2.78 rad
    _, info = rt.planar_orientation_tracking(arm, q, np.zeros(4), angle=-3.0, poles=(1, 1),
                                             return_info=True)
    assert info["error"][0] == pytest.approx(rt.wrap_angle(-3.0 - 3.5))
    assert abs(info["error"][0]) < np.pi


# ----------------------------------------------------------------- 3-D pose (Kinton)
def kinton_state(kinton):
    q, qd = random_state(kinton, scale=0.8)
    q[2] = 1.2
    return q, qd


def test_pose_tracking_rpy_jacobian_and_law(kinton):
    target_p = np.array([0.5, 0.2, 1.0])
    target_rpy = np.array([0.3, -0.2, 1.0])
    for _ in range(3):
        q, qd = kinton_state(kinton)
        task, info = rt.pose_tracking(kinton, q, qd, position=target_p, rotation=target_rpy,
                                      poles=(2.0, 3.0), orientation="rpy", return_info=True)
        assert task.J.shape == (6, 10)

        def sigma(x):
            return np.concatenate([kinton.position(x), rpy(kinton.pose(x)[:3, :3])])

        J_fd = fd_jacobian(sigma, q)
        np.testing.assert_allclose(task.J, J_fd, atol=1e-6)
        error = np.concatenate([target_p - kinton.position(q),
                                rt.wrap_angle(target_rpy - rpy(kinton.pose(q)))])
        np.testing.assert_allclose(info["error"], error, atol=1e-12)
        check_equality_law(task, sigma, error, q, qd, 5.0, 6.0, wrap=True)


def test_pose_tracking_so3(kinton):
    R_d = rpy_to_matrix([0.2, 0.1, -0.4])
    for _ in range(3):
        q, qd = kinton_state(kinton)
        task, info = rt.pose_tracking(kinton, q, qd, rotation=R_d, poles=(2.0, 3.0),
                                      orientation="so3", return_info=True)
        R = kinton.pose(q)[:3, :3]
        # the rows are the angular-velocity rows: log(R(q + h dq) R(q)^T) / h = J_w dq
        dq = RNG.normal(size=10)
        rate = so3_log(kinton.pose(q + H * dq)[:3, :3] @ R.T) / H
        np.testing.assert_allclose(task.J @ dq, rate, atol=1e-5)
        np.testing.assert_allclose(info["error"], so3_log(R_d @ R.T), atol=1e-12)
        # the drift term is J_w-dot qd: the angular acceleration at qdd = 0
        J_dot = kinton.jacobian_dot(q, qd)[3:]
        np.testing.assert_allclose(
            task.rhs, -J_dot @ qd - 5.0 * (task.J @ qd) + 6.0 * info["error"], atol=1e-10)


def test_pose_tracking_variants_and_errors(kinton):
    q, qd = kinton_state(kinton)
    position_only = rt.position_tracking(kinton, q, qd, position=[0, 0, 1], poles=(1, 1))
    orientation_only = rt.orientation_tracking(kinton, q, qd, rotation=np.eye(3),
                                               poles=(1, 1))
    pose = rt.pose_tracking(kinton, q, qd, position=[0, 0, 1], rotation=np.eye(3),
                            poles=(1, 1))
    np.testing.assert_allclose(pose.J, np.vstack([position_only.J, orientation_only.J]))
    np.testing.assert_allclose(pose.rhs, np.concatenate([position_only.rhs,
                                                         orientation_only.rhs]))
    assert position_only.name == "position" and orientation_only.name == "orientation"
    with pytest.raises(TaskError, match="position target"):
        rt.pose_tracking(kinton, q, qd, poles=(1, 1))
    with pytest.raises(TaskError, match="rpy"):
        rt.pose_tracking(kinton, q, qd, rotation=np.eye(3), poles=(1, 1), orientation="euler")
    with pytest.raises(TaskError, match="rotation matrix"):
        rt.pose_tracking(kinton, q, qd, rotation=2 * np.eye(3), poles=(1, 1))
    with pytest.raises(TaskError, match="singular"):
        rt.orientation_tracking(_Pitched(kinton), q, qd, rotation=np.eye(3), poles=(1, 1))


class _Pitched:
    """The robot with its end effector pitched by 90 deg, where the RPY rate map is singular."""

    def __init__(self, robot):
        self.robot = robot

    def __getattr__(self, name):
        return getattr(self.robot, name)

    def pose(self, q, frame=-1):
        pose = self.robot.pose(q, frame).copy()
        pose[:3, :3] = rpy_to_matrix([0.0, np.pi / 2, 0.0])
        return pose


def test_uam_split_columns(kinton):
    q, qd = kinton_state(kinton)
    target = np.array([1.0, 0.5, 1.5, 0.3])
    task, info = rt.platform_pose_tracking(kinton, q, qd, target=target, poles=(1.0, 2.0),
                                           return_info=True)
    expected_J = np.zeros((4, 10))
    expected_J[:, :4] = np.eye(4)
    np.testing.assert_allclose(task.J, expected_J, atol=1e-12)
    error = target - q[:4]
    error[3] = rt.wrap_angle(error[3])
    np.testing.assert_allclose(task.rhs, -3.0 * qd[:4] + 2.0 * error, atol=1e-12)
    arm_cols = np.arange(4, 10)
    ee = rt.arm_pose_tracking(kinton, q, qd, arm_columns=arm_cols, position=[1, 0, 1],
                              rotation=np.zeros(3), poles=(1.0, 2.0))
    full = rt.pose_tracking(kinton, q, qd, position=[1, 0, 1], rotation=np.zeros(3),
                            poles=(1.0, 2.0))
    np.testing.assert_allclose(ee.J[:, :4], 0.0)
    np.testing.assert_allclose(ee.J[:, 4:], full.J[:, 4:])
    np.testing.assert_allclose(ee.rhs, full.rhs)  # the drift keeps the platform's motion
    assert ee.name == "ee_pose"


def test_platform_target_from_ee(kinton):
    q_arm = np.array([0.0, 0.3, -0.6, 0.4, 0.1, 0.0])
    ee = np.array([1.5, -0.4, 1.2])
    target = rt.platform_target_from_ee(kinton, ee, q_arm, yaw=0.7)
    q = np.concatenate([target, q_arm])
    np.testing.assert_allclose(kinton.position(q), ee, atol=1e-12)
    assert target[3] == 0.7


@pytest.mark.parametrize("form", ["vector", "squared"])
def test_cog_alignment(kinton, form):
    for _ in range(3):
        q, qd = kinton_state(kinton)
        task, info = rt.cog_alignment(kinton, q, qd, poles=(2.0, 3.0), form=form,
                                      columns=np.arange(4, 10), return_info=True)

        def offset(x):
            R = np.array([[np.cos(x[3]), -np.sin(x[3])], [np.sin(x[3]), np.cos(x[3])]])
            return R.T @ (kinton.cog(x) - x[:3])[:2]

        if form == "vector":
            sigma = offset
        else:
            def sigma(x):
                return offset(x) @ offset(x)

        J_fd = fd_jacobian(sigma, q)
        np.testing.assert_allclose(info["J"], J_fd, atol=1e-7)
        np.testing.assert_allclose(task.J[:, :4], 0.0)
        full = rt.cog_alignment(kinton, q, qd, poles=(2.0, 3.0), form=form)
        check_equality_law(full, sigma, -np.atleast_1d(sigma(q)), q, qd, 5.0, 6.0)
        np.testing.assert_allclose(task.rhs, full.rhs)


def test_cog_squared_form_jacobian_vanishes_at_goal(kinton):
    from scipy.optimize import least_squares

    q = np.zeros(10)
    q[2] = 1.0

    def offset(arm):
        return kinton.cog_offset(np.concatenate([q[:4], arm]))

    q[4:] = least_squares(offset, np.full(6, 0.2), xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    assert np.linalg.norm(kinton.cog_offset(q)) < 1e-12  # CoG on the platform axis
    squared = rt.cog_alignment(kinton, q, np.zeros(10), poles=(1, 1), form="squared")
    vector = rt.cog_alignment(kinton, q, np.zeros(10), poles=(1, 1), form="vector")
    np.testing.assert_allclose(squared.J, 0.0, atol=1e-12)
    assert np.linalg.matrix_rank(vector.J) == 2


def test_cog_bad_form(kinton):
    q = np.zeros(10)
    with pytest.raises(TaskError, match="form"):
        rt.cog_alignment(kinton, q, q, poles=(1, 1), form="norm")


# ----------------------------------------------------------------- closed loop
def _loop(arm, q, tasks_of, steps, dt=0.05, bounds=None):
    from lexsdp_teach import solve
    from lexsdp_teach.clik import integrate

    qd = np.zeros(arm.n)
    states = [q]
    for _ in range(steps):
        x = solve(tasks_of(q, qd), method="lexqp", bounds=bounds).x
        q, qd = integrate(q, qd, x, dt)
        states.append(q)
    return np.array(states)


def test_obstacle_task_keeps_a_point_outside_in_closed_loop():
    """The tip is driven straight through the safety disc; the obstacle task (priority 1)
    keeps it outside, the position task (priority 2) gives way."""
    arm = PlanarArm([1.0, 0.8, 0.5])
    center, d_min = np.array([1.2, 0.9]), 0.3
    q0 = np.array([0.2, 0.9, 0.6])
    goal = 2 * center - arm.position(q0)[:2]  # the mirror point beyond the obstacle

    def tasks_of(q, qd):
        return [
            rt.obstacle_avoidance(arm, q, qd, center=center, d_min=d_min, poles=(8.0, 8.0)),
            rt.planar_position_tracking(arm, q, qd, position=goal, poles=(1.5, 1.5),
                                        priority=2),
            rt.acceleration_minimization(arm, priority=3),
        ]

    states = _loop(arm, q0, tasks_of, 120)
    tips = np.array([arm.position(q)[:2] for q in states])
    clearance = np.linalg.norm(tips - center, axis=1) - d_min
    assert clearance[0] > 0.1
    assert clearance.min() > -2e-3
    # without the obstacle task the same motion crosses the disc
    free = _loop(arm, q0, lambda q, qd: tasks_of(q, qd)[1:], 120)
    tips = np.array([arm.position(q)[:2] for q in free])
    assert (np.linalg.norm(tips - center, axis=1) - d_min).min() < -0.1


def test_obstacle_printed_sign_would_not_push_out():
    """Start 5 cm inside the safety disc, the rest of the stack holding still: the derived
    sign pushes the point out, the sign printed in (89) lets it stay inside."""
    arm = PlanarArm([1.0, 0.8, 0.5])
    q0 = np.array([0.2, 0.9, 0.6])
    tip = arm.position(q0)[:2]
    center, d_min = tip + np.array([0.1, 0.0]), 0.15
    poles = (4.0, 4.0)

    def stack(q, qd, printed):
        task, info = rt.obstacle_avoidance(arm, q, qd, center=center, d_min=d_min,
                                           poles=poles, return_info=True)
        if printed:
            # the printed rhs has +l1 l2 sigma where the derivation gives -l1 l2 sigma
            task = Task.inequality("obstacle", task.J, task.rhs + 2 * 16.0 * info["value"])
        hold = rt.planar_position_tracking(arm, q, qd, position=tip, poles=(2.0, 2.0),
                                           priority=2)
        return [task, hold, rt.acceleration_minimization(arm, priority=3)]

    def clearance(states):
        return np.array([np.linalg.norm(arm.position(q)[:2] - center) - d_min
                         for q in states])

    derived = clearance(_loop(arm, q0, lambda q, qd: stack(q, qd, False), 60))
    printed = clearance(_loop(arm, q0, lambda q, qd: stack(q, qd, True), 60))
    assert derived[0] == pytest.approx(-0.05)
    assert derived[-1] > -1e-3
    assert printed[-1] < -0.04


def test_joint_limit_task_holds_in_closed_loop(arm):
    """Joint 2 is driven towards 0 (below its 0.1 deg limit); the limit task stops it."""
    q0 = np.array([0.3, 0.6, 0.5, 0.2])
    target = q0.copy()
    target[1] = -0.5

    def tasks_of(q, qd):
        drive = Task.equality("drive", np.eye(4)[[1]], [4.0 * (target[1] - q[1]) - 4.0 * qd[1]],
                              priority=2)
        return [rt.joint_position_limits(arm, q, qd, poles=(2.5, 2.5), joints=[1]), drive,
                rt.acceleration_minimization(arm, priority=3)]

    states = _loop(arm, q0, tasks_of, 100, dt=0.1)
    lower = arm.joint_limits[1, 0]
    assert states[:, 1].min() > lower - 1e-3
    assert states[-1, 1] == pytest.approx(lower, abs=2e-3)
