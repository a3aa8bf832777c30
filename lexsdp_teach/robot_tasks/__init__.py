r"""Robot tasks: objects that turn a :class:`~lexsdp_teach.state.State` into a :class:`Task`.

Every task of the course lives in the acceleration domain (thesis 2.5.2): the unknown is
:math:`\ddot q` and a task is :math:`J\ddot q = b` or :math:`J\ddot q \le b`.
:class:`RobotTask` (:mod:`.base`) writes the right-hand side once (law (61), the Gronwall rule,
finite-difference :math:`\dot J`, column masks, the record), :func:`build_all` builds a
step's tasks on one State at once and :func:`check_derivatives` checks a task's Jacobian,
:math:`\dot J` and drift against finite differences; each family is one module:

* :mod:`.obstacle`: one guarded point (87)-(89), or every link segment;
* :mod:`.limits`: joint positions (90)-(93), velocities (94), the acceleration box;
* :mod:`.pose`: pose tracking (95)-(100), the platform (101)-(102), planar orientation;
* :mod:`.cog`: arm CoG alignment (103)-(104);
* :mod:`.posture`: acceleration minimisation (105)-(106) and its damped form.
"""

from .base import RobotTask, build_all, check_derivatives, gains, wrap_angle
from .cog import CogAlignment
from .limits import JointPositionLimits, JointVelocityLimits, acceleration_bounds
from .obstacle import (
    LinkObstacleAvoidance,
    PointObstacleAvoidance,
    link_segments,
    segment_distance,
)
from .pose import (
    PlanarOrientationTracking,
    PlatformPoseTracking,
    PoseTracking,
    planar_angle,
    platform_target_from_ee,
)
from .posture import AccelerationMinimization

__all__ = [
    "AccelerationMinimization",
    "CogAlignment",
    "JointPositionLimits",
    "JointVelocityLimits",
    "LinkObstacleAvoidance",
    "PlanarOrientationTracking",
    "PlatformPoseTracking",
    "PointObstacleAvoidance",
    "PoseTracking",
    "RobotTask",
    "acceleration_bounds",
    "build_all",
    "check_derivatives",
    "gains",
    "link_segments",
    "planar_angle",
    "platform_target_from_ee",
    "segment_distance",
    "wrap_angle",
]
