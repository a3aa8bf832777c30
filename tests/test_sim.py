"""Closed-loop simulation: bookkeeping, bad input, the 4-link runs and the UAM mission."""

import numpy as np
import pytest
from reference_problems import TABLE2

from lexsdp_teach import sim
from lexsdp_teach.errors import LexError, StackError, TaskError
from lexsdp_teach.priorities import PriorityManager
from lexsdp_teach.robot_tasks import (
    AccelerationMinimization,
    PlanarOrientationTracking,
    PointObstacleAvoidance,
    PoseTracking,
    wrap_angle,
)
from lexsdp_teach.robots import PlanarArm
from lexsdp_teach.scenarios import planar4_scenario, uam_mission

ARM = PlanarArm([1.0, 0.8, 0.5])
Q0 = np.array([0.3, 0.8, 0.6])
GOAL = np.array([1.2, 1.1])


def small_tasks(poles=(2.0, 2.0)):
    return [
        PoseTracking(position=GOAL, axes=(0, 1), poles=poles, name="position"),
        PlanarOrientationTracking(1.0, poles=(2.0, 2.0)),
        AccelerationMinimization(),
    ]


PRIORITIES = {"position": 1, "orientation": 2, "acceleration": 3}


def run_small(tasks=None, manager=None, **kwargs):
    options = dict(dt=0.05, duration=1.0, progress=False)
    options.update(kwargs)
    return sim.simulate(
        ARM,
        Q0,
        np.zeros(3),
        tasks or small_tasks(),
        PRIORITIES if manager is None else manager,
        **options,
    )


class Switch(PriorityManager):
    def __call__(self, t, state, history):
        if t < 0.5:
            return {"position": 1, "orientation": None, "acceleration": 3}
        return {"position": 2, "orientation": 1, "acceleration": 3}


# ----------------------------------------------------------------- bookkeeping
def test_record_shapes_and_integration():
    result = run_small()
    n_steps = 20
    assert result.steps == n_steps
    assert result.t.shape == (n_steps + 1,) and result.q.shape == (n_steps + 1, 3)
    assert result.qdd.shape == (n_steps, 3)
    np.testing.assert_allclose(result.t, 0.05 * np.arange(n_steps + 1))
    dt = result.dt
    # (63): q_{k+1} = q_k + qd_k dt + qdd_k dt^2/2, qd_{k+1} = qd_k + qdd_k dt
    np.testing.assert_allclose(
        result.q[1:], result.q[:-1] + result.qd[:-1] * dt + 0.5 * result.qdd * dt**2
    )
    np.testing.assert_allclose(result.qd[1:], result.qd[:-1] + result.qdd * dt)
    assert result.value("position", "error").shape == (n_steps, 2)
    assert result.residuals["position"].shape == (n_steps, 2)
    np.testing.assert_array_equal(result.priorities["orientation"], 2.0)
    assert result.solve_times.shape == (n_steps,) and np.all(result.solve_times >= 0)
    assert set(result.timings) == {"tasks", "solve", "kinematics", "record"}
    np.testing.assert_allclose(result.step_times, sum(result.timings.values()))
    assert result.platform_speed is None and result.link_distances == {}
    assert "position" in result.summary()
    # the position converges (the first level is feasible)
    assert np.linalg.norm(result.value("position", "error")[-1]) < np.linalg.norm(
        result.value("position", "error")[0]
    )
    with pytest.raises(KeyError, match="no task"):
        result.value("nope")
    with pytest.raises(KeyError, match="recorded no"):
        result.value("position", "nope")


def test_manager_switch_event_and_disabled_task():
    result = run_small(manager=Switch())
    events = result.events_of("priorities")
    assert len(events) == 1 and events[0].t == pytest.approx(0.5)
    assert events[0].data["changed"] == {"position": (1, 2), "orientation": (None, 1)}
    prio = result.priorities["orientation"]
    assert np.all(np.isnan(prio[:10])) and np.all(prio[10:] == 1)
    # a disabled task is still evaluated for the record, but has no residual
    assert np.all(np.isfinite(result.value("orientation", "error")))
    assert np.all(np.isnan(result.residuals["orientation"][:10]))


def test_stop_condition():
    def stop(t, state, history):
        return "enough" if t >= 0.3 - 1e-9 else False

    result = run_small(stop=stop)
    assert result.steps == 6
    assert result.events_of("stop")[0].message == "enough"


def test_finite_difference_jdot_matches_analytic_and_the_mode_is_restored():
    analytic = run_small(duration=2.0)
    tasks = small_tasks()
    fd = run_small(tasks, duration=2.0, jdot="fd")
    np.testing.assert_allclose(fd.q, analytic.q, atol=5e-3)
    assert not np.allclose(fd.q, analytic.q, atol=1e-12)  # it did use the finite difference
    assert all(task.jdot == "analytic" for task in tasks)


def test_progress_text_mode(capsys):
    run_small(progress=True)
    assert "100%" in capsys.readouterr().err


def test_gronwall_initial_condition_is_reported():
    """A point moving at the obstacle fast enough has g(0) = sigma_dot + l1 sigma > 0."""
    q0 = np.array([0.0, 0.0, 0.0])
    tip = ARM.position(q0)[:2]
    obstacle = PointObstacleAvoidance(tip + [0.0, 0.6], 0.5, poles=(1.0, 1.0))
    tasks = [obstacle, AccelerationMinimization()]
    table = {"obstacle": 1, "acceleration": 2}
    moving = sim.simulate(
        ARM, q0, [0.5, 0.0, 0.0], tasks, table, dt=0.05, duration=0.1, progress=False
    )
    (event,) = moving.events_of("initial_condition")
    assert "obstacle" in event.message and event.data["rows"].tolist() == [0]
    assert moving.initial_conditions["obstacle"][0] > 0
    still = sim.simulate(ARM, q0, np.zeros(3), tasks, table, dt=0.05, duration=0.1, progress=False)
    assert not still.events_of("initial_condition")
    assert still.initial_conditions["obstacle"][0] < 0


# ----------------------------------------------------------------- bad input
def test_bad_priority_tables():
    with pytest.raises(StackError, match="unknown task"):
        run_small(manager={**PRIORITIES, "ghost": 4})
    with pytest.raises(StackError, match="no entry for task"):
        run_small(manager={"position": 1, "acceleration": 2})
    with pytest.raises(StackError, match="positive integer"):
        run_small(manager={**PRIORITIES, "position": 0})
    with pytest.raises(StackError, match="disables every task"):
        run_small(manager=dict.fromkeys(PRIORITIES))
    with pytest.raises(StackError, match="PriorityManager"):
        run_small(manager=lambda t, s, h: PRIORITIES)

    class Ghost(PriorityManager):
        def __call__(self, t, state, history):
            return {**PRIORITIES, "ghost": 1}

    with pytest.raises(StackError, match="unknown task"):
        run_small(manager=Ghost())


def test_bad_times_state_and_stack():
    with pytest.raises(TaskError, match="dt"):
        run_small(dt=0.0)
    with pytest.raises(TaskError, match="dt"):
        run_small(dt=-0.1)
    with pytest.raises(TaskError, match="duration"):
        run_small(duration=0.0)
    with pytest.raises(TaskError, match="shape"):
        sim.simulate(ARM, np.zeros(4), np.zeros(3), small_tasks(), PRIORITIES, dt=0.1, duration=1.0)
    with pytest.raises(TaskError, match="shape"):
        sim.simulate(ARM, Q0, np.zeros(2), small_tasks(), PRIORITIES, dt=0.1, duration=1.0)
    with pytest.raises(TaskError, match="jdot"):
        run_small(jdot="numeric")
    with pytest.raises(StackError, match="not a RobotTask"):
        run_small([*small_tasks()[:2], np.eye(3)])
    with pytest.raises(StackError, match="named 'position'"):
        run_small(
            [
                *small_tasks(),
                PoseTracking(position=GOAL, axes=(0, 1), poles=(1, 1), name="position"),
            ]
        )
    with pytest.raises(StackError, match="non-empty list"):
        sim.simulate(ARM, Q0, np.zeros(3), [], {}, dt=0.1, duration=1.0)


def test_bad_poles_reach_the_user():
    with pytest.raises(TaskError, match="position"):
        small_tasks(poles=(0.0, 2.0))


# Table 2 of the thesis, as printed


def test_scenario_builders_check_their_input():
    with pytest.raises(StackError, match="simulation must be 1 or 2"):
        planar4_scenario(3)
    with pytest.raises(StackError, match="guard"):
        planar4_scenario(1, guard="tip")
    with pytest.raises(StackError, match="unknown task"):
        planar4_scenario(
            1,
            priorities={
                "obstacle": 1,
                "joint_limits": 1,
                "position": 2,
                "orientation": 3,
                "acceleration": 4,
                "x": 5,
            },
        )
    scenario = planar4_scenario(2)
    assert scenario.priorities == {
        "obstacle": 1,
        "joint_limits": 1,
        "position": 3,
        "orientation": 2,
        "acceleration": 4,
    }
    with pytest.raises(KeyError, match="no task"):
        scenario.task("ghost")
    angle = PlanarOrientationTracking(0.5, poles=(1, 1))
    scenario.replace_task(angle)
    assert scenario.task("orientation") is angle and len(scenario.tasks) == 5
    with pytest.raises(KeyError, match="no task"):
        scenario.replace_task(AccelerationMinimization(name="ghost"))


def test_solver_errors_carry_the_partial_run():
    # a hard box that no acceleration can meet is rejected by solve at the first step
    with pytest.raises(LexError) as info:
        run_small(bounds=(1.0, -1.0))
    assert info.value.partial_result.steps == 0


# ----------------------------------------------------------------- 4-link (Appendix B)
def _position_error(result):
    return np.linalg.norm(result.value("position", "error"), axis=1)


def _angle_error(result):
    return np.abs(wrap_angle(np.pi / 2 - result.value("orientation", "angle")))


@pytest.mark.slow
def test_planar4_runs_to_the_end(planar_runs):
    scenarios, runs = planar_runs
    for s in (1, 2):
        assert runs[s].steps == 360
        assert runs[s].t[-1] == pytest.approx(scenarios[s].info["path"].duration)


@pytest.mark.slow
def test_planar4_simulation1_keeps_position_gives_up_orientation(planar_runs):
    _, runs = planar_runs
    r1 = runs[1]
    pos = _position_error(r1)
    ang = _angle_error(r1)
    assert np.median(pos) < 5e-3  # tracked most of the way
    assert pos.max() < 0.1  # and only given up (a few cm) where the tip meets the obstacle
    assert pos[-1] < 1e-3
    assert ang.max() > 2.5  # orientation given up: the last link swings far from 90 deg
    assert ang[0] > 0.2  # from the start (the start pose is out of reach)
    # the task's own error, 0 - cos(phi), reaches 1: the link lies flat at some point
    assert np.abs(r1.value("orientation", "error")).max() > 0.9


@pytest.mark.slow
def test_planar4_simulation2_keeps_orientation_gives_up_position(planar_runs):
    _, runs = planar_runs
    r1, r2 = runs[1], runs[2]
    t = r2.t_steps
    ang = _angle_error(r2)
    pos = _position_error(r2)
    assert np.all(ang[t > 5.0] < 1e-3)  # the link stays at 90 deg once it got there
    assert np.abs(r2.value("orientation", "error")[t > 5.0]).max() < 1e-3
    assert pos.max() > 0.2  # the tip leaves the path to go round the obstacle
    assert pos[np.argmin(np.abs(t - 27.0))] < 0.03  # and comes back after it
    assert np.mean(pos) > 3 * np.mean(_position_error(r1))
    assert np.mean(ang) < np.mean(_angle_error(r1)) / 5


@pytest.mark.slow
def test_planar4_obstacle_margin_and_joint_limits_hold(planar_runs):
    scenarios, runs = planar_runs
    for s in (1, 2):
        clearance = runs[s].value("obstacle", "clearance")
        assert clearance.min() > -1e-3  # the 0.1 m margin is violated by at most 1 mm
        q = runs[s].q
        limits = scenarios[s].robot.joint_limits
        assert np.all(q[:, 1:3] >= limits[1:3, 0] - 1e-3)
        assert np.all(q[:, 1:3] <= limits[1:3, 1] + 1e-3)
        assert np.abs(runs[s].qdd).max() <= 1.0 + 1e-6  # the acceleration bounds


# ----------------------------------------------------------------- UAM mission
def test_uam_mission_data_put_the_obstacle_on_the_path():
    scenario = uam_mission()
    info = scenario.info
    start, goal = scenario.q0[:2], info["platform_target"][:2]
    s = np.linspace(0.0, 1.0, 1001)[:, None]
    line = start + s * (goal - start)
    gap = np.linalg.norm(line - info["obstacle_center"], axis=1).min()
    assert gap < info["obstacle_radius"]  # the straight flight would hit the pole itself
    assert np.linalg.norm(start - info["obstacle_center"]) > info["d_min"]


@pytest.mark.slow
def test_uam_mission_reaches_the_target(mission):
    scenario, result = mission
    stop = result.events_of("stop")
    assert len(stop) == 1 and "target reached" in stop[0].message
    robot, info = scenario.robot, scenario.info
    q = result.q[-1]
    assert np.linalg.norm(robot.position(q) - info["ee_target"]) < 0.05
    from lexsdp_teach.rotations import so3_log

    assert np.linalg.norm(so3_log(info["R_target"] @ robot.pose(q)[:3, :3].T)) < 0.1


@pytest.mark.slow
def test_uam_mission_switches_once(mission):
    scenario, result = mission
    events = result.events_of("priorities")
    assert len(events) == 1
    assert events[0].data["mode"] == "manipulation"
    assert scenario.manager.switches[0][1:] == ("navigation", "manipulation")
    k = events[0].step
    before = {n: result.priorities[n][k - 1] for n in result.task_names}
    after = {n: result.priorities[n][k] for n in result.task_names}
    assert before == {**TABLE2["navigation"], "acceleration": 7}
    assert after == {**TABLE2["manipulation"], "acceleration": 7}
    distance = np.linalg.norm(
        result.value("ee_pose", "value")[:, :3] - scenario.info["ee_target"], axis=1
    )
    assert distance[k - 1] >= scenario.info["switch_distance"] > distance[k]


@pytest.mark.slow
def test_uam_mission_respects_limits_and_obstacle(mission):
    scenario, result = mission
    robot = scenario.robot
    tol = 1e-3
    limits = robot.joint_limits
    assert np.all(result.q >= limits[:, 0] - tol) and np.all(result.q <= limits[:, 1] + tol)
    assert np.all(np.abs(result.qd) <= robot.velocity_limits + tol)
    assert np.all(np.abs(result.qdd) <= robot.acceleration_limits + 1e-6)
    clearance = result.value("obstacle", "clearance")
    assert clearance.min() > -0.01  # d_min = 0.75 m violated by at most 1 cm
    # the platform really went round: it left the straight line by more than the pole's size
    assert np.abs(result.q[:, 1]).max() > 0.3


@pytest.mark.slow
def test_uam_cog_vector_form_beats_the_squared_form(mission):
    """Navigation only (3 s): the 2-row task aligns the CoG, the thesis's ||e||^2 stalls."""
    _, result = mission
    t = result.t_steps
    vector_offset = result.value("arm_cog", "offset")[np.argmin(np.abs(t - 3.0))]
    # DAQP stops on the degenerate levels of the squared form; the interior-point QP copes
    squared = uam_mission(cog_form="squared").run(
        progress=False, duration=3.0, backend="clarabel", eliminate=False, jdot="fd"
    )
    squared_offset = squared.value("arm_cog", "offset")[-1]
    assert vector_offset < 1e-3 < 3e-3 < squared_offset


# ----------------------------------------------------------------- plots
@pytest.mark.parametrize("poles", [(2.0, 3.0), (2.5, 2.5)])
def test_closed_loop_error_follows_equation_54(poles):
    """One feasible task in closed loop: the simulated error follows the analytic solution of
    e'' + (l1 + l2) e' + l1 l2 e = 0 with the chosen poles, up to the O(dt) of (63)."""
    from lexsdp_teach.clik import error_response

    tasks = [
        PoseTracking(position=GOAL, axes=(0, 1), poles=poles, name="position"),
        AccelerationMinimization(),
    ]
    dt = 0.002
    result = sim.simulate(
        ARM,
        Q0,
        np.zeros(3),
        tasks,
        {"position": 1, "acceleration": 2},
        dt=dt,
        duration=2.0,
        progress=False,
    )
    error = np.array([GOAL - ARM.position(q)[:2] for q in result.q])
    expected = error_response(error[0], np.zeros(2), poles[0], poles[1], result.t)
    assert np.max(np.abs(error - expected)) < 5e-3 * np.max(np.abs(error[0]))
    assert np.max(np.abs(error[-1])) < 0.05 * np.max(np.abs(error[0]))
