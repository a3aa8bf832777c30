r"""The 4-link planar arm of Appendix B (Figures 24-25), from ``data/planar4.json``."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..clik import poles_from_gains
from ..datafiles import data_path
from ..errors import StackError
from ..paths import TrapezoidalPath
from ..priorities import check_table, load_priority_table
from ..recording import Obstacle, SimResult
from ..robot_tasks import (
    AccelerationMinimization,
    JointPositionLimits,
    LinkObstacleAvoidance,
    PlanarOrientationTracking,
    PointObstacleAvoidance,
    PoseTracking,
    acceleration_bounds,
)
from ..robots import PlanarArm, inverse_kinematics_planar
from . import Scenario, read_json

__all__ = ["planar4_scenario", "run_planar4"]

GUARDS = ("point", "links")


@functools.lru_cache(maxsize=8)
def _start_joints(lengths: tuple, limits: tuple, position: tuple, angle: float) -> np.ndarray:
    # The out-of-reach start pose makes the inverse kinematics iterate about 0.5 s: once per
    # data set is enough.
    arm = PlanarArm(lengths, joint_limits=np.array(limits))
    q0 = inverse_kinematics_planar(arm, position, angle, q_guess=[0.3, 0.5, 0.5, 0.5])
    q0.flags.writeable = False
    return q0


def planar4_scenario(
    simulation: int = 1,
    *,
    orientation: str = "cos",
    a_max: float | None | str = "data",
    guard: str | None = None,
    priorities: Mapping | None = None,
) -> Scenario:
    r"""The 4-link planar arm of Appendix B (Figures 24-25).

    Data from ``data/planar4.json`` (robot, path, obstacle, gains) and the priorities of
    ``data/table3_priorities.csv`` (Table 3), plus a last level minimising
    :math:`\|\ddot q\|` (105)-(106). Tasks:

    * ``"obstacle"``: the origin of frame ``link3`` (joint 4) outside the circle of radius
      0.3 m + 0.1 m margin at (1.3, 0.1), poles (10, 10), as the thesis's code
      (:class:`~lexsdp_teach.robot_tasks.PointObstacleAvoidance`); or, with
      ``guard="links"``, every link segment (:class:`~lexsdp_teach.robot_tasks.
      LinkObstacleAvoidance`), since with one point the tip and the last link go through
      the obstacle;
    * ``"joint_limits"``: joints 2 and 3 in [0.1, 180] deg, poles (2.5, 2.5);
    * ``"position"``: the end effector along the straight path (1.2, 0.8) -> (1.2, -0.5)
      (trapezoidal profile, 0.05 m/s, 0.005 m/s^2), :math:`K_D = \mathrm{diag}(8, 11)`,
      :math:`K_P = \mathrm{diag}(3, 30.25)`;
    * ``"orientation"``: absolute angle 90 deg, :math:`K_D = K_P = 5`, as ``"cos"`` (the
      thesis's code) or ``"angle"`` (well posed);
    * ``"acceleration"``: :math:`\ddot q = 0`, last.

    The initial joints solve the inverse kinematics of the start pose; that pose is out of
    reach, so the solution keeps the position and gets the angle as close as it can (74 deg).
    Hard acceleration bounds are an assumption (Appendix B states none): without them the
    stretched arm's position level asks for ever larger accelerations near the obstacle and
    the run diverges; 1 rad/s^2 is 50 times what tracking the path needs.

    Parameters
    ----------
    simulation : {1, 2}
        Row of Table 3: 1 = position above orientation, 2 = the reverse.
    orientation : {"cos", "angle"}
    a_max : float, None or "data"
        Acceleration bound (rad/s^2) on every joint; None for none; ``"data"`` for the
        assumed value of ``data/planar4.json``.
    guard : {"point", "links"}, optional
        What the obstacle task guards (default the data file's ``obstacle.guard``).
    priorities : dict, optional
        Replace the Table 3 row (must name the five tasks).

    Returns
    -------
    Scenario
        With a fixed priority table, the obstacle watched for every link's distance.
    """
    if simulation not in (1, 2):
        raise StackError(f"simulation must be 1 or 2 (a row of Table 3), got {simulation!r}")
    data = read_json("planar4.json")
    obstacle = data["obstacle"]
    guard = guard or obstacle["guard"]
    if guard not in GUARDS:
        raise StackError(f"guard must be one of {GUARDS}, got {guard!r}")
    if isinstance(a_max, str):
        if a_max != "data":
            raise StackError(f"a_max must be a number, None or 'data', got {a_max!r}")
        a_max = data["acceleration_bound"]["a_max"]
    arm = PlanarArm.from_scenario()
    path_data = data["path"]
    path = TrapezoidalPath(path_data["points"], path_data["v_max"], path_data["a_max"])
    start = data["start"]
    q0 = _start_joints(
        tuple(arm.lengths),
        tuple(map(tuple, arm.joint_limits)),
        tuple(start["position"]),
        float(np.deg2rad(start["angle_deg"])),
    ).copy()
    gains = data["gains"]
    obstacle_poles = (gains["obstacle"]["lambda_1"], gains["obstacle"]["lambda_2"])
    d_min = obstacle["radius"] + obstacle["safety_margin"]
    if guard == "point":
        obstacle_task: Any = PointObstacleAvoidance(
            obstacle["centre"], d_min, poles=obstacle_poles, frame=obstacle["frame"]
        )
    else:
        obstacle_task = LinkObstacleAvoidance(obstacle["centre"], d_min, poles=obstacle_poles)
    limited = [j for j in range(arm.n) if np.isfinite(arm.joint_limits[j]).any()]
    angle = float(np.deg2rad(data["orientation_reference"]["angle_deg"]))
    tasks = [
        obstacle_task,
        JointPositionLimits.of(
            arm,
            poles=(gains["joint_limits"]["lambda_1"], gains["joint_limits"]["lambda_2"]),
            joints=limited,
            name="joint_limits",
        ),
        PoseTracking(
            position=path,
            axes=(0, 1),
            name="position",
            poles=poles_from_gains(gains["position"]["K_D"], gains["position"]["K_P"]),
        ),
        PlanarOrientationTracking(
            angle,
            form=orientation,
            poles=poles_from_gains(gains["orientation"]["K_D"], gains["orientation"]["K_P"]),
        ),
        AccelerationMinimization(weight=data["regularisation"]["weight"]),
    ]
    names = tuple(task.name for task in tasks)
    if priorities is None:
        row = load_priority_table(data_path("table3_priorities.csv"))[f"simulation_{simulation}"]
        priorities = {**row, "acceleration": max(p for p in row.values() if p) + 1}
    priorities = check_table(priorities, names, "the planar4 priority table")
    return Scenario(
        name=f"planar4 simulation {simulation}",
        robot=arm,
        q0=q0,
        qd0=np.zeros(arm.n),
        tasks=tasks,
        manager=priorities,
        dt=path_data["dt"],
        duration=path.duration,
        bounds=None if a_max is None else acceleration_bounds(a_max, arm.n),
        obstacles=(Obstacle("obstacle", tuple(obstacle["centre"]), obstacle["radius"]),),
        info={
            "path": path,
            "obstacle_center": np.array(obstacle["centre"], dtype=float),
            "obstacle_radius": obstacle["radius"],
            "d_min": d_min,
            "obstacle_frame": obstacle["frame"],
            "angle": angle,
            "simulation": simulation,
            "guard": guard,
        },
    )


def run_planar4(
    simulation: int = 1,
    *,
    orientation: str = "cos",
    a_max: float | None | str = "data",
    guard: str | None = None,
    method: str = "lexqp",
    backend: str | None = None,
    progress: bool | None = None,
    **options: Any,
) -> SimResult:
    """Build :func:`planar4_scenario` and run it; ``options`` go to :meth:`Scenario.run`."""
    scenario = planar4_scenario(simulation, orientation=orientation, a_max=a_max, guard=guard)
    return scenario.run(method=method, backend=backend, progress=progress, **options)
