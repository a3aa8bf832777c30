r"""Robot models with one interface: frames, poses, geometric Jacobians and their derivatives.

Every robot is a :class:`Robot` (a serial chain of revolute/prismatic joints about the local
:math:`z` axis, separated by fixed transforms), so any task can be coded against
``robot.position``, ``robot.jacobian`` and ``robot.jacobian_dot`` regardless of the model:

* :class:`PlanarArm`, the 2-link arm of thesis 2.3.1 and the 4-link arm of Appendix B;
* :class:`DHChain`, any revolute arm from Denavit-Hartenberg rows;
* :class:`Kinton`, the aerial manipulator of Chapter 4 (platform x, y, z, yaw + Table 1 arm).
"""

from .base import JOINT_KINDS, ChainLink, Robot, data_file
from .dh import CONVENTIONS, DHChain, dh_links, dh_transform
from .kinton import Kinton, load_kinton_data
from .planar import (
    PlanarArm,
    inverse_kinematics_planar,
    load_planar4_scenario,
    two_link_fk,
    two_link_jacobian,
)

__all__ = [
    "CONVENTIONS",
    "JOINT_KINDS",
    "ChainLink",
    "DHChain",
    "Kinton",
    "PlanarArm",
    "Robot",
    "data_file",
    "dh_links",
    "dh_transform",
    "inverse_kinematics_planar",
    "load_kinton_data",
    "load_planar4_scenario",
    "two_link_fk",
    "two_link_jacobian",
]
