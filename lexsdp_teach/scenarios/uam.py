r"""The Kinton mission of thesis 4.2.2-4.3, from ``data/kinton.json`` and ``uam_mission.json``."""

from __future__ import annotations

import json
import math
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from ..datafiles import data_path
from ..priorities import NavigationManipulationManager, check_table, load_priority_table
from ..recording import History, Obstacle, SimResult
from ..robot_tasks import (
    AccelerationMinimization,
    CogAlignment,
    JointPositionLimits,
    JointVelocityLimits,
    PlatformPoseTracking,
    PointObstacleAvoidance,
    PoseTracking,
    acceleration_bounds,
    platform_target_from_ee,
)
from ..robots import Kinton
from ..rotations import rpy_to_matrix, so3_log
from ..state import State
from . import Scenario, read_json

__all__ = ["uam_mission", "run_uam_mission"]


def uam_mission(
    *,
    orientation: str | None = None,
    cog_form: str = "vector",
    damping: float | None = None,
    path: str | PathLike | None = None,
) -> Scenario:
    r"""The Kinton mission of thesis 4.2.2-4.3: navigation past an obstacle, then manipulation.

    Data: the robot from ``data/kinton.json``, the mission from ``data/uam_mission.json``
    (start, end-effector target, obstacle, poles, switch distance, step, thresholds, the
    damping of the last task), the priorities from ``data/table2_priorities.csv`` (Table 2)
    plus the acceleration task last (7). Tasks (names as in the table):

    * ``"obstacle"``: the platform centre keeps :math:`d_{min} = r_{uam} + r_{obs}` from a
      vertical pole (87)-(89);
    * ``"joint_position_limits"`` (90)-(93) on every limited joint, ``"joint_velocity_limits"``
      (94) on all ten;
    * ``"arm_cog"``: the 2-row CoG alignment (103) with the arm joints;
    * ``"platform_pose"``: (101)-(102) towards the end-effector target minus the nominal arm's
      reach (:func:`~lexsdp_teach.robot_tasks.platform_target_from_ee`);
    * ``"ee_pose"``: (100) with the arm joints in manipulation (thesis 4.1.3) and the platform
      joints in navigation ("we deactivate on purpose the use of the serial arm during
      navigation phases", 4.3); the manager switches the columns (``ee_pose_joints``);
    * ``"acceleration"``: :math:`\ddot q = -K_v\dot q`. With :math:`K_v = 0`, the thesis's
      (105)-(106), the arm velocity left in the null space of the CoG task persists and the arm
      drifts through navigation; the default :math:`K_v` of the data file brings it to rest.

    The hard acceleration bounds are ``robot.acceleration_limits``. A
    :class:`~lexsdp_teach.priorities.NavigationManipulationManager` switches at the
    ``switch_distance``; the run stops when the end effector is within the thresholds and the
    platform hovers (speed below ``thresholds["platform_speed"]``).

    Parameters
    ----------
    orientation : {"rpy", "so3"}, optional
        End-effector orientation error (default the data file's, ``"rpy"`` as the thesis).
    cog_form : {"vector", "squared"}
        CoG task form (``"squared"`` is the thesis's (103)-(104)).
    damping : float, optional
        :math:`K_v` (1/s) of the last task; 0 is the thesis's :math:`\ddot q = 0`; default the
        data file's ``acceleration_damping``.
    path : path-like, optional
        Another mission file.

    Returns
    -------
    Scenario
    """
    data = (
        read_json("uam_mission.json")
        if path is None
        else json.loads(Path(path).read_text(encoding="utf-8"))
    )
    robot = Kinton.from_data()
    orientation = orientation or data["orientation_error"]
    damping = data["acceleration_damping"] if damping is None else damping
    start = data["start"]
    q_arm = np.asarray(start["arm"], dtype=float)
    q0 = robot.check_q(np.concatenate([start["platform"], q_arm]))
    qd0 = np.full(robot.n, float(start["velocity"]))
    target = data["target"]
    ee_target = np.asarray(target["ee_position"], dtype=float)
    R_target = rpy_to_matrix(np.deg2rad(target["ee_rpy_deg"]))
    platform_target = platform_target_from_ee(robot, ee_target, q_arm, yaw=target["platform_yaw"])
    obstacle = data["obstacle"]
    center = np.asarray(obstacle["center"], dtype=float)
    d_min = data["uam_footprint_radius"] + obstacle["inflation_radius"]
    poles = data["poles"]
    arm = np.arange(4, robot.n)
    joint_sets = {"platform": np.arange(4), "arm": arm}
    thresholds = data["thresholds"]
    tasks = [
        PointObstacleAvoidance(center, d_min, poles=poles["obstacle"], frame="platform"),
        JointPositionLimits.of(robot, poles=poles["joint_position_limits"]),
        JointVelocityLimits.of(robot, pole=poles["joint_velocity_limits"]),
        CogAlignment(poles=poles["arm_cog"], form=cog_form, columns=arm),
        PlatformPoseTracking(platform_target, poles=poles["platform_pose"]),
        PoseTracking(
            position=ee_target,
            rotation=R_target,
            orientation=orientation,
            poles=poles["ee_pose"],
            name="ee_pose",
        ),
        AccelerationMinimization(damping=damping),
    ]
    names = tuple(task.name for task in tasks)
    table = load_priority_table(data_path("table2_priorities.csv"))
    last = len(table["navigation"]) + 1
    for mode in table:
        check_table({**table[mode], "acceleration": last}, names, f"Table 2 row {mode!r}")

    def ee_distance(state: State) -> float:
        gap = state.position() - ee_target
        return math.sqrt(gap @ gap)  # the norm, without np.linalg.norm's checks

    manager = NavigationManipulationManager(
        table,
        ee_distance,
        data["switch_distance"],
        extra={"acceleration": last},
        latch=data["latch"],
        columns={
            "ee_pose": {mode: joint_sets[which] for mode, which in data["ee_pose_joints"].items()}
        },
    )

    def reached(t: float, state: State, history: History) -> str | bool:
        position_error = ee_distance(state)
        if position_error >= thresholds["position"]:  # most steps: the rest is not needed
            return False
        angle = float(np.linalg.norm(so3_log(R_target @ state.pose()[:3, :3].T)))
        speed = float(np.linalg.norm(state.velocity(robot.platform_frame)))
        if angle < thresholds["orientation"] and speed < thresholds["platform_speed"]:
            return (
                f"target reached: position error {position_error:.4f} m, orientation "
                f"error {angle:.4f} rad, platform hovering at {speed:.3f} m/s"
            )
        return False

    return Scenario(
        name="Kinton UAM mission",
        robot=robot,
        q0=q0,
        qd0=qd0,
        tasks=tasks,
        manager=manager,
        dt=data["dt"],
        duration=data["duration"],
        bounds=acceleration_bounds(robot.acceleration_limits),
        stop=reached,
        obstacles=(Obstacle("obstacle", tuple(center), obstacle["radius"]),),
        info={
            "ee_target": ee_target,
            "R_target": R_target,
            "platform_target": platform_target,
            "obstacle_center": center,
            "obstacle_radius": obstacle["radius"],
            "inflation_radius": obstacle["inflation_radius"],
            "uam_footprint_radius": data["uam_footprint_radius"],
            "d_min": d_min,
            "thresholds": thresholds,
            "switch_distance": data["switch_distance"],
            "orientation": orientation,
            "damping": damping,
            "arm_joints": arm,
        },
    )


def run_uam_mission(
    *,
    method: str = "lexqp",
    backend: str | None = None,
    progress: bool | None = None,
    orientation: str | None = None,
    cog_form: str = "vector",
    damping: float | None = None,
    **options: Any,
) -> SimResult:
    """Build :func:`uam_mission` and run it; ``options`` go to :meth:`Scenario.run`."""
    scenario = uam_mission(orientation=orientation, cog_form=cog_form, damping=damping)
    return scenario.run(method=method, backend=backend, progress=progress, **options)
