r"""The Kinton aerial manipulator of thesis 4.2.1: a quadrotor with a 6-DoF arm, 10 DoF in all.

Joint vector :math:`q = [x, y, z, \psi, q_1, \dots, q_6] \in \mathbb{R}^{10}`:

* :math:`x, y, z`: platform position, prismatic joints along the world axes;
* :math:`\psi`: platform yaw, revolute about the world :math:`z` axis through the platform
  centre (roll and pitch are left to the attitude controller and taken as zero);
* a fixed mount transform from the platform frame to the arm base (``data/kinton.json``);
* :math:`q_1 \dots q_6`: the arm of Table 1 (``data/table1_dh.csv``), modified DH convention;
* a fixed tool transform from the last DH frame to the fingertip.

Frames, in order (index: name)::

    0 world   1 platform   2 arm_base   3 link1 ... 8 link6   9 ee

``platform`` is the body frame (origin at the body's centre of gravity, yawed by :math:`\psi`),
``link<i>`` the modified-DH frame on joint :math:`i` (it moves with link :math:`i`), ``ee`` the
fingertip.

Erratum/ambiguity (Table 1)
---------------------------
Table 1 does not say which Denavit-Hartenberg convention it uses. Read with the *standard*
convention, :math:`{}^{i-1}T_i = R_z(\theta_i) T_z(d_i) T_x(a_i) R_x(\alpha_i)`, row 1
(:math:`\alpha_1 = 0`, :math:`a_1 = d_1 = 0`) makes frame 1 a pure rotation about :math:`z_0`, so
joint 2 turns about :math:`z_1 = z_0`: joints 1 and 2 are *coaxial*, their Jacobian columns are
equal and the arm Jacobian (6 x 6) has rank 5 at every configuration (rank 5 at all 200 random
configurations tested, smallest singular value about :math:`10^{-16}`) -- it would not be a 6-DoF
arm. Read with the *modified* (Craig) convention,
:math:`{}^{i-1}T_i = R_x(\alpha_{i-1}) T_x(a_{i-1}) R_z(\theta_i) T_z(d_i)`, the twists
:math:`-\pi/2, -\pi/2` of rows 2 and 3 make the axes of joints 1, 2, 3 mutually orthogonal and
concurrent (a spherical shoulder), joints 3, 4, 5 are parallel (an elbow-like planar chain with
links 0.065 m) and joint 6 is a wrist roll: rank 6 at all 200 random configurations (smallest
singular value about 0.01). The package therefore uses the **modified** convention; the choice
is recorded in ``data/kinton.json`` (``dh_convention``) and can be switched there to reproduce
the degenerate reading.

The thesis gives no mount, masses, limits or bounds; the values in ``data/kinton.json`` are
assumptions for a ~1.5 kg quadrotor, each with its justification.

Centre of gravity (thesis 4.1.4)
--------------------------------
The arm CoG is :math:`c(q) = \frac{1}{M} \sum_i m_i\, p_i(q)`, :math:`M = \sum_i m_i`, with
:math:`p_i` the world position of the CoM of link :math:`i`; its Jacobian is
:math:`J_c = \frac{1}{M} \sum_i m_i J_{v, i}` (3 x 10). The CoG-alignment task (103) compares the
horizontal position of the arm CoG with the platform's vertical axis, expressed in the yawed
platform frame:

.. math::

    e(q) = S\, R_z(\psi)^\top \big(c(q) - p_b(q)\big) \in \mathbb{R}^2, \qquad
    S = \begin{bmatrix} 1 & 0 & 0 \\ 0 & 1 & 0 \end{bmatrix},

(:meth:`Kinton.cog_offset`), with :math:`p_b` the platform centre. Since
:math:`\tfrac{\partial}{\partial\psi} R_z^\top = -R_z^\top [e_z]_\times`,

.. math::

    J_e = S R_z^\top \big(J_c - J_b - [e_z]_\times (c - p_b)\, e_\psi^\top\big), \qquad
    \dot J_e = -\dot\psi\, S R_z^\top [e_z]_\times M + S R_z^\top \dot M,

where :math:`M` is the bracket, :math:`J_b = [I_3\ 0]` and
:math:`\dot M = \dot J_c - [e_z]_\times (\dot c - \dot p_b)\, e_\psi^\top`. The platform columns of
:math:`J_e` vanish: the offset depends only on the arm joints.
"""

from __future__ import annotations

import json
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from ..rotations import rot_x, rot_y, rpy_to_matrix, transform
from ..state import State
from .base import ChainLink, Robot, data_file
from .dh import dh_links, read_dh_csv

__all__ = ["Kinton", "load_kinton_data", "KINTON_FRAMES"]

KINTON_FRAMES = (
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
PLATFORM_JOINTS = slice(0, 4)
ARM_JOINTS = slice(4, 10)
YAW_INDEX = 3


def load_kinton_data(path: str | PathLike | None = None) -> dict:
    """The assumed Kinton values of ``data/kinton.json`` as a dict."""
    path = data_file("kinton.json") if path is None else path
    with open(path, encoding="utf-8") as handle:
        return json.load(handle)


def _platform_chain() -> list[ChainLink]:
    # A prismatic joint moves along its joint frame's z: turn z onto world x (resp. y) and back.
    to_x, to_y = transform(rotation=rot_y(np.pi / 2)), transform(rotation=rot_x(-np.pi / 2))
    return [
        ChainLink("prismatic", before=to_x, after=np.linalg.inv(to_x), joint_name="x"),
        ChainLink("prismatic", before=to_y, after=np.linalg.inv(to_y), joint_name="y"),
        ChainLink("prismatic", joint_name="z"),
        ChainLink("revolute", joint_name="yaw", frame_name="platform"),
    ]


class Kinton(Robot):
    r"""The 10-DoF Kinton aerial manipulator (platform x, y, z, yaw + 6-DoF arm).

    Use :meth:`from_data` to build it from ``data/kinton.json``.

    Parameters
    ----------
    dh_rows : array_like, shape (6, 4)
        Arm rows :math:`(\theta_{\text{offset}}, d, \alpha, a)` (Table 1).
    mount : array_like, shape (4, 4)
        Platform frame -> arm base frame.
    tool : array_like, shape (4, 4)
        Last DH frame -> end effector.
    link_masses : array_like, shape (6,)
        :math:`m_i` (kg), positive.
    link_coms : array_like, shape (6, 3)
        CoM of link :math:`i` in frame ``link<i>`` (m).
    convention : {"modified", "standard"}
        DH reading of the rows (see the erratum in the module docstring).
    platform_mass : float
        Body mass (kg), for a whole-robot CoG if wanted.
    joint_limits, velocity_limits, acceleration_limits
        As in :class:`~lexsdp_teach.robots.base.Robot`, shapes (10, 2), (10,), (10,).
    name : str
        The robot's name.
    """

    def __init__(
        self,
        dh_rows: ArrayLike,
        mount: ArrayLike,
        tool: ArrayLike,
        link_masses: ArrayLike,
        link_coms: ArrayLike,
        *,
        convention: str = "modified",
        platform_mass: float = 1.5,
        joint_limits: ArrayLike | None = None,
        velocity_limits: ArrayLike | None = None,
        acceleration_limits: ArrayLike | None = None,
        name: str = "kinton",
    ) -> None:
        chain = _platform_chain()
        chain.append(ChainLink("fixed", after=mount, frame_name="arm_base"))
        chain.extend(dh_links(dh_rows, convention))
        chain.append(ChainLink("fixed", after=tool, frame_name="ee"))
        super().__init__(
            name,
            chain,
            base_name="world",
            joint_limits=joint_limits,
            velocity_limits=velocity_limits,
            acceleration_limits=acceleration_limits,
        )
        self.convention = convention
        self.dh_rows = np.array(dh_rows, dtype=float)
        self.mount = np.array(mount, dtype=float)
        self.tool = np.array(tool, dtype=float)
        masses = np.array(link_masses, dtype=float).reshape(-1)
        coms = np.array(link_coms, dtype=float)
        if masses.shape != (6,) or np.any(~np.isfinite(masses)) or np.any(masses <= 0):
            raise ValueError(f"{name}: link_masses must be 6 positive masses (kg), got {masses}")
        if coms.shape != (6, 3) or not np.all(np.isfinite(coms)):
            raise ValueError(
                f"{name}: link_coms must be a (6, 3) array of link CoMs in the link frames, "
                f"got shape {coms.shape}"
            )
        self.link_masses = masses
        self.link_coms = coms
        self.arm_mass = float(masses.sum())
        self.platform_mass = float(platform_mass)
        self.platform_frame = "platform"
        self.com_frames = tuple(f"link{i + 1}" for i in range(6))
        # the rigid parts as segments between frame origins: the mount, then the arm's links
        self.link_frames = ("platform", "arm_base") + self.com_frames + ("ee",)

    @classmethod
    def from_data(cls, path: str | PathLike | None = None) -> Kinton:
        """Build the robot from ``data/kinton.json`` (and the Table 1 CSV it names)."""
        data = load_kinton_data(path)
        folder = data_file("kinton.json").parent if path is None else Path(path).parent
        rows = read_dh_csv(folder / data["dh_table"])
        mount = transform(rpy_to_matrix(np.deg2rad(data["mount"]["rpy_deg"])), data["mount"]["xyz"])
        tool = transform(translation=data["tool"]["xyz"])
        joints = data["joints"]
        expected = ("x", "y", "z", "yaw", "q1", "q2", "q3", "q4", "q5", "q6")
        names = tuple(joint["name"] for joint in joints)
        if names != expected:
            raise ValueError(f"kinton.json: joints must be listed as {expected}, got {names}")
        limits = np.array(
            [
                [
                    -np.inf if j["lower"] is None else j["lower"],
                    np.inf if j["upper"] is None else j["upper"],
                ]
                for j in joints
            ]
        )
        return cls(
            rows,
            mount,
            tool,
            [link["mass"] for link in data["links"]],
            [link["com"] for link in data["links"]],
            convention=data["dh_convention"],
            platform_mass=data["platform"]["mass"],
            joint_limits=limits,
            velocity_limits=[j["v_max"] for j in joints],
            acceleration_limits=[j["a_max"] for j in joints],
        )

    # ---------------------------------------------------------------- platform
    def platform_position(self, q: ArrayLike) -> np.ndarray:
        r"""Platform centre :math:`p_b = (x, y, z)` (3,) in world coordinates."""
        return self.check_q(q)[:3].copy()

    def platform_yaw(self, q: ArrayLike) -> float:
        r"""Platform heading :math:`\psi` (rad)."""
        return float(self.check_q(q)[YAW_INDEX])

    def platform_jacobian(self) -> np.ndarray:
        r""":math:`J_b = \partial p_b / \partial q = [I_3\ 0]` (3, 10)."""
        jac = np.zeros((3, self.n))
        jac[:, :3] = np.eye(3)
        return jac

    def arm_q(self, q: ArrayLike) -> np.ndarray:
        r"""The arm joints :math:`q_1 \dots q_6` (6,) of the full vector."""
        return self.check_q(q)[ARM_JOINTS].copy()

    # ---------------------------------------------------------------- centre of gravity
    # Computed by :class:`~lexsdp_teach.state.State` (one implementation); these are the
    # one-off forms.
    def link_com_positions(self, q: ArrayLike) -> np.ndarray:
        """World positions (6, 3) of the six link CoMs."""
        state = State(self, q)
        return np.array(
            [
                state.position(frame, com)
                for frame, com in zip(self.com_frames, self.link_coms, strict=True)
            ]
        )

    def cog(self, q: ArrayLike) -> np.ndarray:
        r"""Arm centre of gravity :math:`c = \frac{1}{M}\sum_i m_i p_i` (3,), world coordinates."""
        return State(self, q).cog()

    def cog_jacobian(self, q: ArrayLike) -> np.ndarray:
        r""":math:`J_c = \frac{1}{M}\sum_i m_i J_{v,i}` (3, 10), :math:`\dot c = J_c \dot q`."""
        return State(self, q).cog_jacobian()

    def cog_jacobian_dot(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        r""":math:`\dot J_c = \frac{1}{M}\sum_i m_i \dot J_{v,i}` (3, 10) along :math:`\dot q`."""
        return State(self, q, qd).cog_jacobian_dot()

    def cog_offset(self, q: ArrayLike) -> np.ndarray:
        r"""Horizontal arm-CoG offset from the platform axis, platform yaw frame, (2,).

        :math:`e = S R_z(\psi)^\top (c - p_b)` (module docstring; thesis 4.1.4, (103) uses
        :math:`\|e\|^2`).
        """
        return State(self, q).cog_offset()

    def cog_offset_jacobian(self, q: ArrayLike) -> np.ndarray:
        r""":math:`J_e = S R_z^\top (J_c - J_b - [e_z]_\times (c - p_b) e_\psi^\top)` (2, 10)."""
        return State(self, q).cog_offset_jacobian()

    def cog_offset_jacobian_dot(self, q: ArrayLike, qd: ArrayLike) -> np.ndarray:
        r""":math:`\dot J_e` (2, 10) along :math:`\dot q` (module docstring)."""
        return State(self, q, qd).cog_offset_jacobian_dot()
