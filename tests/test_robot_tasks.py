r"""Robot tasks: derivatives, geometry, errors, and the physics they change (the State itself:
``test_state.py``).

The finite-difference checks run over every task class through the package's
:func:`~lexsdp_teach.robot_tasks.check_derivatives` (on the model of mink's
``check_jacobian_finite_diff``): the value against the Jacobian, and the Jacobian against
:math:`\dot J` along random motions.
"""

import zlib

import numpy as np
import pytest
from robot_states import ARM, KINTON, kinton_hover_state, kinton_state, planar_state

from lexsdp_teach.errors import TaskError
from lexsdp_teach.paths import TrapezoidalPath
from lexsdp_teach.robot_tasks import (
    AccelerationMinimization,
    CogAlignment,
    JointPositionLimits,
    JointVelocityLimits,
    LinkObstacleAvoidance,
    PlanarOrientationTracking,
    PlatformPoseTracking,
    PointObstacleAvoidance,
    PoseTracking,
    RobotTask,
    acceleration_bounds,
    build_all,
    check_derivatives,
    gains,
    platform_target_from_ee,
    segment_distance,
    wrap_angle,
)
from lexsdp_teach.robots import PlanarArm
from lexsdp_teach.rotations import rpy_to_matrix
from lexsdp_teach.scenarios import planar4_scenario, uam_mission
from lexsdp_teach.sim import simulate
from lexsdp_teach.state import State
from lexsdp_teach.tasks import Task

RNG = np.random.default_rng(11)


TARGET_R = rpy_to_matrix([2.9, 0.2, 1.4])
CASES = {
    "point_obstacle_planar": (
        planar_state,
        lambda: PointObstacleAvoidance([1.3, 0.1], 0.4, poles=(10, 10), frame=3),
    ),
    "point_obstacle_sphere": (
        kinton_state,
        lambda: PointObstacleAvoidance(
            [0.5, 0.2, 0.7], 0.3, poles=(2, 2), frame="link4", point=[0.01, 0.02, 0.03]
        ),
    ),
    "link_obstacle_planar": (
        planar_state,
        lambda: LinkObstacleAvoidance([0.6, 0.5], 0.2, poles=(10, 10)),
    ),
    "link_obstacle_kinton": (
        kinton_hover_state,
        lambda: LinkObstacleAvoidance([0.03, 0.02, 0.86], 0.2, poles=(2, 2)),
    ),
    "joint_position_limits": (kinton_state, lambda: JointPositionLimits.of(KINTON, poles=(3, 3))),
    "pose_rpy": (
        kinton_state,
        lambda: PoseTracking(position=[1, 0, 1], rotation=TARGET_R, poles=(2, 2.5)),
    ),
    "pose_so3": (
        kinton_state,
        lambda: PoseTracking(
            position=[1, 0, 1], rotation=TARGET_R, orientation="so3", poles=(2, 2.5)
        ),
    ),
    "position_planar": (
        planar_state,
        lambda: PoseTracking(position=[1.2, 0.8], axes=(0, 1), poles=(2, 3)),
    ),
    "platform_pose": (kinton_state, lambda: PlatformPoseTracking([1, 2, 1, 0.3], poles=(1, 1))),
    "cog_vector": (kinton_state, lambda: CogAlignment(poles=(2, 2))),
    "cog_squared": (kinton_state, lambda: CogAlignment(poles=(2, 2), form="squared")),
    "planar_angle": (planar_state, lambda: PlanarOrientationTracking(1.5, poles=(5, 5))),
    "planar_cos": (planar_state, lambda: PlanarOrientationTracking(1.5, poles=(5, 5), form="cos")),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_task_jacobian_and_jacobian_dot_match_finite_differences(case):
    make_state, make_task = CASES[case]
    rng = np.random.default_rng(zlib.crc32(case.encode()))  # the same states every run
    checked, interior = 0, 0
    while checked < 4:
        state = make_state(rng)
        task = make_task()
        if isinstance(task, LinkObstacleAvoidance):
            # away from the kinks: the closest point switching between an end and the inside
            raw = [
                ((task.center - a) @ u) / uu
                for _, _, a, u, uu, *_ in task._geometry(state)
                if uu > 0
            ]
            if any(min(abs(r), abs(r - 1.0)) < 1e-3 for r in raw):
                continue
            interior += sum(0.0 < r < 1.0 for r in raw)
        errors = check_derivatives(task, state)
        # every check ran: the value rows (all of them, or the position rows with SO(3))
        assert not np.isnan(errors["jacobian"]) and not np.isnan(errors["jacobian_dot"])
        checked += 1
    if case.startswith("link"):
        assert interior > 0  # the s_dot terms of J-dot were exercised


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_task_drift_is_its_jacobian_dot_times_qd(case):
    make_state, make_task = CASES[case]
    rng = np.random.default_rng(zlib.crc32(case.encode()) + 1)
    for _ in range(3):
        state, task = make_state(rng), make_task()
        np.testing.assert_allclose(
            task.drift(state), task.jacobian_dot(state) @ state.qd, rtol=1e-12, atol=1e-12
        )


class _Pushed(RobotTask):
    """A task that sets its rows itself (no value, no J-dot), as a student's might."""

    def jacobian(self, state):
        return np.eye(state.robot.n)[[4]]

    def right_hand_side(self, state, t, J):
        return np.array([4.0])


class _WrongColumn(PointObstacleAvoidance):
    def jacobian(self, state):
        J = super().jacobian(state).copy()
        J[0, 6] += 0.01
        return J


class _WrongJacobianDot(PointObstacleAvoidance):
    def jacobian_dot(self, state):
        return 2.0 * super().jacobian_dot(state)

    def drift(self, state):
        return self.jacobian_dot(state) @ state.qd


class _WrongDrift(PointObstacleAvoidance):
    def drift(self, state):
        return 1.1 * super().drift(state)


def _sphere(cls):
    return cls([0.5, 0.2, 0.7], 0.3, poles=(2, 2), frame="link4", name="mine")


@pytest.mark.parametrize(
    "cls, check, where",
    [
        (_WrongColumn, "J against the value", " at row 0, joint 6, but"),
        (_WrongJacobianDot, "J-dot against J along qd", " at row 0, joint "),
        (_WrongDrift, "the drift", " at row 0, but J-dot qd gives "),
    ],
)
def test_check_derivatives_names_the_task_the_check_and_the_entry(cls, check, where):
    state = kinton_state(np.random.default_rng(3))
    assert check_derivatives(_sphere(PointObstacleAvoidance), state)["drift"] < 1e-12
    with pytest.raises(TaskError) as caught:
        check_derivatives(_sphere(cls), state)
    message = str(caught.value)
    assert caught.value.task == "mine" and check in message and where in message


def test_check_derivatives_skips_what_a_task_does_not_claim():
    state = kinton_state(np.random.default_rng(4))
    # rows set by the task itself: no value to differentiate, no analytic J-dot
    assert all(np.isnan(e) for e in check_derivatives(_Pushed("push"), state).values())
    # velocity limits and accelerations are first-order rows: J-dot (zero) only
    for task in (JointVelocityLimits.of(KINTON, pole=5.0), AccelerationMinimization(damping=2)):
        errors = check_derivatives(task, state)
        assert np.isnan(errors["jacobian"]) and errors["jacobian_dot"] == errors["drift"] == 0
    # SO(3): the orientation rows are J_omega, not the derivative of the recorded log R
    so3 = PoseTracking(position=[1, 0, 1], rotation=TARGET_R, orientation="so3", poles=(2, 2))
    assert so3.value_rows(6).tolist() == [0, 1, 2]
    assert PoseTracking(rotation=TARGET_R, orientation="so3", poles=(2, 2)).value_rows(3).size == 0
    assert PoseTracking(rotation=TARGET_R, poles=(2, 2)).value_rows(3).tolist() == [0, 1, 2]


def test_check_derivatives_refuses_a_value_of_the_wrong_size():
    class _Short(PointObstacleAvoidance):
        def value(self, state):
            return np.zeros(2)

    with pytest.raises(TaskError, match="value\\(\\) has 2 entries but J has 1 rows"):
        check_derivatives(_sphere(_Short), kinton_state(np.random.default_rng(5)))


def test_check_derivatives_does_not_count_an_angle_crossing_pi():
    # the planar orientation at pi: its value jumps by 2 pi between q - h and q + h
    arm = ARM
    q = np.array([np.pi - 1e-7, 0.0, 0.0, 0.0])
    task = PlanarOrientationTracking(1.5, poles=(5, 5))
    errors = check_derivatives(task, State(arm, q, np.array([0.3, -0.2, 0.1, 0.4])))
    assert errors["jacobian"] < 1e-6


def test_the_covered_classes_are_every_task_class():
    covered = {type(make()) for _, make in CASES.values()}
    every = {cls for cls in _subclasses(RobotTask) if not cls.__name__.startswith("_")}
    # AccelerationMinimization and JointVelocityLimits set their rows otherwise (J constant)
    assert every - covered == {AccelerationMinimization, JointVelocityLimits}


def _subclasses(cls):
    out = set()
    for sub in cls.__subclasses__():
        out |= {sub} | _subclasses(sub)
    return out


@pytest.mark.parametrize("case", sorted(CASES))
def test_equality_rows_impose_equation_54_and_inequalities_the_gronwall_rule(case):
    """Any q_ddot meeting the task gives sigma_ddot = rhs-implied dynamics (59)."""
    make_state, make_task = CASES[case]
    state = make_state(np.random.default_rng(3))
    task = make_task()
    built = task.build(state, 0.0)
    info = task.info()
    J, J_dot = task.jacobian(state), task.jacobian_dot(state)
    qdd = np.linalg.lstsq(built.J, built.rhs, rcond=None)[0]
    sigma_ddot = J_dot @ state.qd + J @ qdd
    k_d, k_p = gains(task.poles, J.shape[0])
    if task.kind == "equality":
        _, v_d, a_d = task.reference(0.0)
        expected = a_d + k_d * (v_d - J @ state.qd) + k_p * info["error"]
    else:
        expected = -k_d * (J @ state.qd) - k_p * info["value"]
    if np.linalg.matrix_rank(built.J) == built.J.shape[0]:
        np.testing.assert_allclose(sigma_ddot, expected, atol=1e-8)


# ----------------------------------------------------------------- State
def test_built_tasks_are_those_of_the_public_constructor():
    state = kinton_state(RNG)
    for _, make in CASES.values():
        task = make()
        if task.jacobian(state).shape[1] != KINTON.n:
            continue
        built = task.build(state, 0.3, priority=2)
        public = Task(built.name, built.J, built.rhs, built.kind, 2, built.weight)
        for name in ("name", "kind", "priority", "weight"):
            assert getattr(built, name) == getattr(public, name)
        np.testing.assert_array_equal(built.J, public.J)
        np.testing.assert_array_equal(built.rhs, public.rhs)
        assert not built.J.flags.writeable and not built.rhs.flags.writeable
        assert vars(built).keys() == vars(public).keys()
    # what the public constructor refuses is refused the same way
    task = PoseTracking(position=[1, 0, 1], poles=(1, 1))
    with pytest.raises(TaskError, match="priority"):
        task.build(state, priority=True)
    task.reference = lambda t: (np.full(3, np.nan), np.zeros(3), np.zeros(3))
    with pytest.raises(TaskError, match="NaN"):
        task.build(state)


def test_build_all_gives_the_tasks_of_build_and_the_same_errors():
    scenario = uam_mission()
    tasks = scenario.tasks
    state = State(KINTON, scenario.q0, RNG.uniform(-0.5, 0.5, 10))
    priorities = list(range(1, len(tasks) + 1))
    for task in tasks:
        task.reset()
    one_by_one = [
        task.build(state, 0.3, priority=p, dt=0.02)
        for task, p in zip(tasks, priorities, strict=True)
    ]
    for task in tasks:
        task.reset()
    together = build_all(tasks, state, 0.3, priorities, dt=0.02)
    assert len(together) == len(tasks)
    for built, single in zip(together, one_by_one, strict=True):
        assert vars(built).keys() == vars(single).keys()
        for name in ("name", "kind", "priority", "weight"):
            assert getattr(built, name) == getattr(single, name)
        np.testing.assert_array_equal(built.J, single.J)
        np.testing.assert_array_equal(built.rhs, single.rhs)
        assert not built.J.flags.writeable and not built.rhs.flags.writeable
        # the rows are copies: no array the State keeps (and a task may return) is shared
        for cached in state._cache.values():
            if isinstance(cached, np.ndarray):
                assert not np.shares_memory(cached, built.J)
                assert not np.shares_memory(cached, built.rhs)
    # a bad block is refused as build() refuses it, naming its task
    pose = scenario.task("ee_pose")
    pose.reference = lambda t: (np.full(6, np.nan), np.zeros(6), np.zeros(6))
    with pytest.raises(TaskError, match="NaN") as info:
        build_all(tasks, state, 0.3, priorities)
    assert "ee_pose" in str(info.value)
    pose.reference = lambda t: (np.zeros(6), np.zeros(6), np.full(6, 1e80))  # finite, too large
    with pytest.raises(TaskError, match=r"task 'ee_pose': rhs entry 0 .* beyond"):
        build_all(tasks, state, 0.3, priorities)
    with pytest.raises(TaskError, match="priority"):
        build_all(tasks[:1], state, 0.3, [0])
    # a build() of the task's own is called (notebook 10 sets weights in one)
    cog = scenario.task("arm_cog")
    cog.build = lambda state, t, priority=1, dt=None: Task.equality(
        "arm_cog", np.ones((1, 10)), [1.0], priority=priority, weight=0.5
    )
    built = build_all([cog, scenario.task("acceleration")], state, 0.3, [4, 7])
    assert built[0].weight == 0.5 and built[0].rows == 1 and built[1].priority == 7


def test_the_record_of_a_build_is_described_when_asked_for():
    state = kinton_state(RNG)
    task = PointObstacleAvoidance([0.5, 0.2, 0.7], 0.3, poles=(2, 2), frame="link4")
    calls = []
    describe = task.describe
    task.describe = lambda state, sigma: calls.append(sigma) or describe(state, sigma)
    task.build(state)
    task.build(state)
    assert calls == []  # a loop that never reads the record does not pay for it
    info = task.info()
    assert len(calls) == 1 and task.info() == info and len(calls) == 1
    e = state.position("link4") - task.center
    assert info["distance"] == pytest.approx(np.linalg.norm(e))
    np.testing.assert_array_equal(info["value"], calls[0])
    task.reset()
    assert task.info() == {}

    class Recorded(PointObstacleAvoidance):  # a subclass writing its own entry of the record
        def right_hand_side(self, state, t, J):
            rhs = super().right_hand_side(state, t, J)
            self._info["distance"] = -1.0
            return rhs

    task = Recorded([0.5, 0.2, 0.7], 0.3, poles=(2, 2), frame="link4")
    task.build(state)
    info = task.info()
    assert info["distance"] == -1.0 and info["clearance"] == pytest.approx(np.linalg.norm(e) - 0.3)


def test_prepared_path_samples_are_the_step_by_step_ones():
    points = [[1.2, 0.8, 1.0], [1.2, -0.5, 1.0], [0.6, -0.5, 1.0]]
    times = [0.02 * k for k in range(600)]
    for axes, rotation in (((0, 1), None), (None, TARGET_R)):
        path = TrapezoidalPath(np.array(points)[:, : 2 if axes else 3], 0.2, 0.1)
        task, fresh = (
            PoseTracking(position=path, axes=axes, rotation=rotation, poles=(1, 1))
            for _ in range(2)
        )
        task.prepare(times)
        for t in times[::37] + [times[-1] + 1e-3]:
            for got, want in zip(task.reference(t), fresh.reference(t), strict=True):
                np.testing.assert_array_equal(got, want)
        task.reset()
        assert task._prepared == {}


# ----------------------------------------------------------------- obstacle geometry
def test_segment_distance_against_brute_force_sampling():
    s = np.linspace(0.0, 1.0, 200001)
    for dims in (2, 3):
        for _ in range(30):
            a, b, c = RNG.normal(size=(3, dims))
            distance, s_star = segment_distance(a, b, c)
            sampled = np.linalg.norm(a + s[:, None] * (b - a) - c, axis=1)
            assert distance <= sampled.min() + 1e-12
            assert distance == pytest.approx(sampled.min(), abs=1e-9)
            assert abs(s_star - s[np.argmin(sampled)]) < 1e-4
    assert segment_distance([1, 1], [1, 1], [0, 1]) == (1.0, 0.0)  # a point


def test_link_task_rows_are_the_links_and_record_their_distances():
    task = LinkObstacleAvoidance([1.3, 0.1], 0.4, poles=(10, 10))
    state = State(ARM, [0.3, 0.5, 0.5, 0.5])
    built = task.build(state)
    assert built.J.shape == (4, 4) and built.kind.value == "inequality"
    assert np.all(built.J[0, 1:] == 0)  # link 1 moves with joint 1 only
    info = task.info()
    origins = state.frames[:, :2, 3]
    expected = [segment_distance(origins[i], origins[i + 1], [1.3, 0.1])[0] for i in range(4)]
    np.testing.assert_allclose(info["distance"], expected)
    assert info["clearance"] == pytest.approx(min(expected) - 0.4)


def test_obstacle_sign_pushes_out_of_the_safety_region():
    """Erratum (89): inside the margin (sigma > 0) the rhs forces sigma_ddot < 0."""
    task = PointObstacleAvoidance([1.3, 0.1], 0.4, poles=(10, 10), frame=-1)
    q = np.array([0.3, 0.5, 0.5, 0.5])
    tip = ARM.position(q)[:2]
    task.center = tip + [0.1, 0.0]
    built = task.build(State(ARM, q))
    assert task.info()["value"][0] > 0 and built.rhs[0] < 0


def test_bad_input_names_the_task():
    with pytest.raises(TaskError, match="center") as info:
        PointObstacleAvoidance([1.0], 0.4, poles=(1, 1), name="pole")
    assert "pole" in str(info.value)
    with pytest.raises(TaskError, match="d_min"):
        LinkObstacleAvoidance([1.0, 0.0], -1.0, poles=(1, 1))
    with pytest.raises(TaskError, match="pair"):
        PointObstacleAvoidance([1.0, 0.0], 0.4, poles=3.0)
    with pytest.raises(TaskError):
        PoseTracking(position=[1, 0, 1], poles=(-1.0, 2.0))
    with pytest.raises(TaskError, match="orientation"):
        PoseTracking(position=[1, 0, 1], poles=(1, 1), orientation="euler")
    with pytest.raises(TaskError, match="form"):
        CogAlignment(poles=(1, 1), form="cube")
    with pytest.raises(TaskError, match="no selected joint"):
        JointPositionLimits([-np.inf] * 2, [np.inf] * 2, poles=(1, 1))
    with pytest.raises(TaskError, match="damping"):
        AccelerationMinimization(damping=-1.0)
    with pytest.raises(TaskError, match="jdot"):
        CogAlignment(poles=(1, 1), jdot="numeric")
    with pytest.raises(TaskError, match="singular"):
        PoseTracking(rotation=np.eye(3), poles=(1, 1)).build(
            State(
                KINTON,
                [
                    0,
                    0,
                    1,
                    0,
                    -0.03797468,
                    0.21441427,
                    0.52090418,
                    0.52090418,
                    0.52090418,
                    0.0371047,
                ],
            )
        )  # the fingertip at pitch 90 deg


def test_per_row_poles_on_either_pole_and_one_hint_per_error():
    state = State(ARM, [0.3, 0.5, 0.5, 0.5])
    for poles in ((2.0, [3.0, 4.0]), ([3.0, 4.0], 2.0)):
        task = PoseTracking(position=[1.2, 0.8], axes=(0, 1), poles=poles)
        np.testing.assert_array_equal(task.gains(2)[0], [5.0, 6.0])
        assert task.build(state).rows == 2
    with pytest.raises(TaskError, match="not positive") as info:
        PointObstacleAvoidance([1.0, 0.0], 0.4, poles=(0.0, 1.0), name="pole")
    assert str(info.value).count(" -> ") == 1 and "'pole'" in str(info.value)


def test_limits_rows_velocity_rule_and_acceleration_box():
    limits = JointPositionLimits([-1, -np.inf, 0], [1, 2, np.inf], poles=(2, 3))
    state = State(PlanarArm([1, 1, 1]), [0.9, 1.9, 0.1], [0.5, 0.5, -0.5])
    built = limits.build(state)
    np.testing.assert_array_equal(built.J, [[-1, 0, 0], [0, 0, -1], [1, 0, 0], [0, 1, 0]])
    sigma = np.array([-1.9, -0.1, -0.1, -0.1])
    np.testing.assert_allclose(built.rhs, -5 * (built.J @ state.qd) - 6 * sigma)
    velocity = JointVelocityLimits([-1, -1, -1], [1, 1, 1], pole=4.0)
    built = velocity.build(state)
    np.testing.assert_allclose(built.rhs, -4.0 * velocity.info()["value"])
    lower, upper = acceleration_bounds(2.0, 3)
    np.testing.assert_array_equal(upper, [2, 2, 2])
    np.testing.assert_array_equal(lower, -upper)


def test_damped_acceleration_task_and_columns():
    state = State(ARM, [0.3, 0.5, 0.5, 0.5], [1.0, -1.0, 0.5, 0.0])
    np.testing.assert_array_equal(AccelerationMinimization().build(state).rhs, 0.0)
    damped = AccelerationMinimization(damping=2.0, joints=[1, 2]).build(state)
    np.testing.assert_array_equal(damped.J, np.eye(4)[[1, 2]])
    np.testing.assert_allclose(damped.rhs, [2.0, -1.0])
    task = PoseTracking(position=[1.2, 0.8], axes=(0, 1), poles=(2, 2), columns=[2, 3])
    built = task.build(state)
    assert np.all(built.J[:, :2] == 0) and np.any(built.J[:, 2:] != 0)


def test_finite_difference_jdot_uses_the_previous_jacobian():
    task = PoseTracking(position=[1.2, 0.8], axes=(0, 1), poles=(2, 2), jdot="fd")
    s0 = State(ARM, [0.3, 0.5, 0.5, 0.5], [0.2, 0.1, 0.0, -0.1])
    s1 = State(ARM, s0.q + 0.01 * s0.qd, s0.qd)
    first = task.build(s0, dt=0.01)
    assert first.rhs == pytest.approx(
        PoseTracking(position=[1.2, 0.8], axes=(0, 1), poles=(2, 2)).build(s0).rhs
    )
    second = task.build(s1, dt=0.01)
    J_dot = (task.jacobian(s1) - task.jacobian(s0)) / 0.01
    e = task.info()["error"]
    np.testing.assert_allclose(second.rhs, -J_dot @ s1.qd - 4 * (task.jacobian(s1) @ s1.qd) + 4 * e)
    with pytest.raises(TaskError, match="sampling time"):
        task.build(s1)


def test_wrap_angle_and_platform_target():
    assert wrap_angle(3 * np.pi) == pytest.approx(np.pi)
    np.testing.assert_allclose(wrap_angle([-np.pi, 0.1]), [np.pi, 0.1])
    q_arm = [0.0, 0.3, -0.6, 0.3, 0.0, 0.0]
    target = platform_target_from_ee(KINTON, [2.5, 0.4, 0.9], q_arm, yaw=0.2)
    q = np.concatenate([target, q_arm])
    np.testing.assert_allclose(KINTON.position(q), [2.5, 0.4, 0.9], atol=1e-12)


# ----------------------------------------------------------------- physics in closed loop
@pytest.mark.slow
def test_damped_mission_keeps_the_arm_still_in_navigation(mission):
    scenario, result = mission
    arm = scenario.info["arm_joints"]
    switch = result.events_of("priorities")[0].step
    offset = result.value("arm_cog", "offset")
    converged = int(np.argmax(offset < 1e-4))  # 0.1 mm
    assert 0 < converged < switch
    speed = np.abs(result.qd[converged : switch + 1][:, arm]).max()
    assert speed < 0.01
    drifting = uam_mission(damping=0.0).run(progress=False, duration=result.t[switch], jdot="fd")
    assert np.abs(drifting.qd[converged : switch + 1][:, arm]).max() > 5 * 0.01


@pytest.mark.slow
@pytest.mark.parametrize("simulation", [1, 2])
def test_every_link_stays_outside_the_obstacle_with_the_segment_task(simulation, planar_runs):
    _, point_runs = planar_runs
    depth, inside = point_runs[simulation].penetration()
    assert depth > 0.04 and inside > 4.0  # guarding joint 4 alone lets the tip go through
    result = planar4_scenario(simulation, guard="links").run(progress=False)
    assert result.steps == 360
    assert result.link_distances["obstacle"].min() > 0.0
    assert result.value("obstacle", "clearance").min() > -1e-3  # and the margin holds


# ----------------------------------------------------------------- regression
# q at a few steps of the trajectories computed before the robot tasks became objects
# (default backend; the UAM with the thesis's q_ddot = 0, as then). The DAQP backend is left
# out: its active-set solutions move by about 2e-7 under 1e-15 changes of the data.
REFERENCE = {
    "planar1": (
        360,
        [60, 120, 180, 240, 300, 360],
        [
            [0.39072957307370343, 0.0017453292519943322, 0.0017453292519943318, 1.1108458728225508],
            [-0.09575588115283977, 0.24473441877517857, 1.221466646102297, -0.9462790286973686],
            [-0.794576787957014, 1.3495172939014792, 0.45315995573394857, -1.0819514209398764],
            [-0.47715196401079246, 0.005743208506080507, 0.633221028794691, 1.3779287901450605],
            [-0.5035270451798236, 0.0017453656842648132, 0.0018279234105549136, 1.7294707018074462],
            [-0.5664386789289627, 0.0017453292523264927, 0.0017453300050292993, 1.5774394541067325],
        ],
    ),
    "planar2": (
        360,
        [60, 120, 180, 240, 300, 360],
        [
            [0.3171263080426362, 0.08886107088703116, 0.07870519220834744, 1.0859806846008322],
            [-0.5649446829734287, 0.9958503217573788, 0.8157802919684903, 0.3241103552444342],
            [-0.8555006973155709, 0.8538194775863639, 1.0281431072327671, 0.5443344392778118],
            [-0.5344927357004011, 0.06754699339128518, 0.6964361003383949, 1.3413059687656128],
            [-0.5092467318810816, 0.0017459853171830435, 0.0019287091861827238, 2.0763683641726125],
            [-0.5890319419783546, 0.0017453292579758279, 0.001745330923937204, 2.1563376085913384],
        ],
    ),
    "uam_None": (
        557,
        [93, 186, 279, 372, 465, 557],
        [
            [
                0.43799017198486795,
                0.03754162089052973,
                1.0860050254357672,
                5.389545967155655e-17,
                0.3582295632706005,
                0.4024224378797688,
                -0.17032522255958754,
                0.5259659326137011,
                0.043755513151344363,
                8.348934464824956e-19,
            ],
            [
                0.5965876542137519,
                -0.13315737572121455,
                1.1459831933254718,
                9.86531224717398e-19,
                0.4693916106567684,
                0.6382602349268561,
                -0.024661353932716935,
                0.6283253877525496,
                0.06410089985281413,
                4.796372444237635e-18,
            ],
            [
                1.0456087161181884,
                -0.43999855868552934,
                1.1657552671641391,
                -4.354857044969849e-17,
                0.5976901557485607,
                0.8585925211116847,
                0.12002156283945896,
                0.7278039035401654,
                0.08380226341548513,
                9.358712317033973e-18,
            ],
            [
                1.88850893124558,
                -0.14775200959837512,
                1.1712117338720114,
                -5.083205857977526e-17,
                0.7760477013294516,
                1.0079472722718226,
                0.2956644184270634,
                0.8333349185272108,
                0.10432401409025292,
                1.5763038512085357e-17,
            ],
            [
                2.291860894274159,
                0.2740016137903441,
                1.172609471636304,
                -4.7664963137703034e-17,
                0.8602868137038124,
                1.0552160306007026,
                0.4408328318605917,
                0.8941378443081772,
                0.0037838634536444594,
                -0.028279355526655968,
            ],
            [
                2.4147884328856803,
                0.4286541619588021,
                1.1729526787772144,
                -4.427882713840059e-17,
                0.023066101624242073,
                -0.0503040085622946,
                -0.7815119482318189,
                0.8232869360169262,
                -0.005319355036937986,
                0.13811173953606437,
            ],
        ],
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(REFERENCE))
def test_trajectories_are_those_of_the_function_based_tasks(key, planar_runs):
    steps, index, expected = REFERENCE[key]
    if key.startswith("planar"):
        result = planar_runs[1][int(key[-1])]
    else:
        # the reference ran until the end-effector thresholds held; the mission now also waits
        # for the platform to hover, so the comparison covers those steps
        scenario = uam_mission(damping=0.0)
        result = scenario.run(progress=False, duration=steps * scenario.dt)
    assert result.steps == steps
    np.testing.assert_allclose(result.q[index], np.array(expected), atol=1e-9, rtol=0)


def test_a_new_task_never_reads_what_a_discarded_one_left_in_the_state():
    """State.memo entries are keyed by the task object, not by its id, which a new task may
    reuse once the old one is gone: a position-only pose task built after many full pose tasks
    on the same State has its own three rows."""
    state = kinton_state(np.random.default_rng(5))
    for _ in range(20):
        full = PoseTracking(position=[1, 0, 1], rotation=np.eye(3), poles=(1, 1))
        assert full.build(state, priority=1).rhs.shape == (6,)
        del full
    alone = PoseTracking(position=[1, 0, 1], poles=(1, 1))
    task = alone.build(state, priority=1)
    assert task.J.shape[0] == task.rhs.shape[0] == 3


@pytest.mark.parametrize("axes", [(0, 0), (3,), (-1,), (0.5,), ()])
def test_pose_tracking_refuses_axes_that_are_not_distinct_coordinates(axes):
    # (-1,) used to pick z for the value and the omega_z row of J: a silent wrong task
    with pytest.raises(TaskError, match="axes must be distinct position coordinates"):
        PoseTracking(position=np.ones(len(axes)), axes=axes, poles=(2, 2), name="reach")


@pytest.mark.parametrize("cls", [JointPositionLimits, JointVelocityLimits])
def test_limits_refuse_a_robot_with_another_number_of_joints(cls):
    # two bounds on the 4-link arm used to give (rows, 2) Jacobians without a word
    options = {"pole": 2.0} if cls is JointVelocityLimits else {"poles": (2, 2)}
    task = cls([-1.0, -1.0], [1.0, 1.0], name="mine", **options)
    with pytest.raises(TaskError, match="given for 2 joints, but planar4 has 4") as caught:
        task.build(planar_state(np.random.default_rng(0)))
    assert caught.value.task == "mine" and ".of(robot" in caught.value.hint


def test_acceleration_minimisation_refuses_joints_and_damping_that_do_not_fit():
    state = planar_state(np.random.default_rng(1))
    with pytest.raises(TaskError, match=r"joints \[0, 7\] are not all in \[0, 3\]"):
        AccelerationMinimization(joints=[0, 7]).build(state)
    task = AccelerationMinimization(damping=[1.0, 2.0])
    with pytest.raises(TaskError, match="damping has 2 entries for 4 covered joints"):
        task.build(state)
    task.joints = np.array([0, 3])
    task.damping = [1.0, 2.0]  # a new damping is checked again at the next build
    assert task.build(state).J.shape == (2, 4)


def test_an_error_inside_a_task_names_the_task():
    state = planar_state(np.random.default_rng(2))
    with pytest.raises(TaskError, match="unknown frame 'platform'") as caught:
        PlatformPoseTracking([1, 2, 1, 0.3], poles=(1, 1), name="hover").build(state)
    assert caught.value.task == "hover" and isinstance(caught.value.__cause__, ValueError)
    with pytest.raises(TaskError, match="no platform frame") as caught:
        build_all([CogAlignment(poles=(2, 2), name="cog")], state)
    assert caught.value.task == "cog"

    class _NoValue(RobotTask):
        def jacobian(self, state):
            return np.eye(state.robot.n)[:1]

    with pytest.raises(TaskError, match="_NoValue gives no value") as caught:
        _NoValue("mine", poles=(1, 1)).build(state)
    assert caught.value.task == "mine"
    # the same in a simulation, whose first use of an inequality is its Gronwall start g(0)
    guard = PointObstacleAvoidance([1, 1], 0.2, poles=(2, 2), frame="nope", name="guard")
    with pytest.raises(
        TaskError, match="raised ValueError: planar4: unknown frame 'nope'"
    ) as caught:
        simulate(
            ARM, state.q, state.qd, [guard], {"guard": 1}, dt=0.1, duration=0.1, progress=False
        )
    assert caught.value.task == "guard"
