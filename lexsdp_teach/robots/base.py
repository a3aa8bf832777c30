r"""A serial kinematic chain: forward kinematics, geometric Jacobians and their time derivative.

A robot is described once, as a chain of elements. Element :math:`i` is a fixed transform
:math:`B_i` ("before"), a joint motion :math:`M_i(q)` and a fixed transform :math:`A_i`
("after"):

.. math::

    T_i = T_{i-1}\, B_i\, M_i(q_{j(i)})\, A_i, \qquad
    M_i = \begin{cases}
        \mathrm{Rot}_z(q + \text{offset}) & \text{revolute} \\
        \mathrm{Trans}_z(q + \text{offset}) & \text{prismatic} \\
        I_4 & \text{fixed}
    \end{cases}

so every joint moves along or about the local :math:`z` axis of its *joint frame*
:math:`T_{i-1} B_i`, whose origin is :math:`o_j` and whose :math:`z` axis is :math:`z_j`
(world coordinates). Standard and modified Denavit-Hartenberg rows, the platform DoF of the
aerial manipulator and any fixed mount are all special cases (see :mod:`.dh`, :mod:`.kinton`).

The geometric Jacobian of a point :math:`p` fixed in a frame that comes after joint :math:`j`
has column (thesis (2), (6))

.. math::

    J_j = \begin{bmatrix} z_j \times (p - o_j) \\ z_j \end{bmatrix} \text{ (revolute)}, \qquad
    J_j = \begin{bmatrix} z_j \\ 0 \end{bmatrix} \text{ (prismatic)},

and zero for joints after the frame. Its time derivative along :math:`\dot q` (needed by the
acceleration-domain task (59), :math:`\ddot\sigma = \dot J \dot q + J \ddot q`) is computed
analytically from :math:`\dot z_j = \omega_j \times z_j`:

.. math::

    \dot J_j = \begin{bmatrix}
        (\omega_j \times z_j) \times (p - o_j) + z_j \times (v_p - v_{o_j}) \\
        \omega_j \times z_j \end{bmatrix} \text{ (revolute)}, \qquad
    \dot J_j = \begin{bmatrix} \omega_j \times z_j \\ 0 \end{bmatrix} \text{ (prismatic)},

where :math:`\omega_j` is the angular velocity of joint frame :math:`j` (caused by the joints
before it), :math:`v_{o_j}` the velocity of its origin and :math:`v_p` that of the point.

Both are computed in one place, :class:`lexsdp_teach.state.State`, which runs the forward
kinematics once per state and caches what is asked; the methods of :class:`Robot` below are
its one-off form (one State per call), for scripts and notebooks. A control loop makes one
State per step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from ..datafiles import data_path as data_file
from ..errors import TaskError
from ..rotations import check_rotation
from ..state import State

__all__ = ["ChainLink", "Robot", "JOINT_KINDS", "data_file"]

JOINT_KINDS = ("revolute", "prismatic", "fixed")


def _as_transform(matrix: ArrayLike | None, what: str) -> np.ndarray:
    if matrix is None:
        return np.eye(4)
    matrix = np.array(matrix, dtype=float)
    if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
        raise ValueError(
            f"{what} must be a finite 4x4 homogeneous transform, got shape {matrix.shape}"
        )
    # the Jacobians of the State take every element to be rigid: a rotation and a translation
    if np.abs(matrix[3] - (0.0, 0.0, 0.0, 1.0)).max() > 1e-12:
        raise ValueError(f"{what} must have the last row (0, 0, 0, 1), got {matrix[3].tolist()}")
    check_rotation(matrix, f"the rotation block of {what}")
    return matrix


@dataclass(frozen=True)
class ChainLink:
    r"""One element of a serial chain: :math:`B\, M(q)\, A` (see the module docstring).

    Parameters
    ----------
    kind
        ``"revolute"`` (rotation about the joint frame's :math:`z`), ``"prismatic"``
        (translation along it) or ``"fixed"`` (no joint, only the fixed transforms).
    before
        (4, 4) fixed transform :math:`B` from the previous frame to the joint frame.
    after
        (4, 4) fixed transform :math:`A` from the moved joint frame to this element's frame.
    offset
        Constant added to the joint variable (e.g. the :math:`-\pi/2` of Table 1).
    frame_name
        If given, the element's output frame :math:`T_i` is recorded under this name and can be
        passed as ``frame=`` to the kinematics functions.
    joint_name
        Name of the joint variable (for messages and plots).
    """

    kind: str
    before: np.ndarray = field(default_factory=lambda: np.eye(4))
    after: np.ndarray = field(default_factory=lambda: np.eye(4))
    offset: float = 0.0
    frame_name: str | None = None
    joint_name: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in JOINT_KINDS:
            raise ValueError(f"chain link kind must be one of {JOINT_KINDS}, got {self.kind!r}")
        object.__setattr__(self, "before", _as_transform(self.before, "before"))
        object.__setattr__(self, "after", _as_transform(self.after, "after"))
        object.__setattr__(self, "offset", float(self.offset))

    def motion(self, value: float) -> np.ndarray:
        r"""(4, 4) joint motion :math:`M(q)`: :math:`\mathrm{Rot}_z` or :math:`\mathrm{Trans}_z`."""
        motion = np.eye(4)
        if self.kind == "revolute":
            c, s = np.cos(value + self.offset), np.sin(value + self.offset)
            motion[:2, :2] = [[c, -s], [s, c]]
        elif self.kind == "prismatic":
            motion[2, 3] = value + self.offset
        return motion


class Robot:
    r"""A serial chain of revolute/prismatic joints separated by fixed transforms.

    Parameters
    ----------
    name
        Name used in messages.
    chain
        The :class:`ChainLink` elements from the base outwards. Each non-fixed element is one
        joint, i.e. one column of every Jacobian, in chain order.
    base_name
        Name of frame 0, the world-fixed base frame.
    base
        (4, 4) world pose of frame 0 (identity by default).
    joint_limits
        (n, 2) lower/upper joint positions (rad or m); ``±inf`` where unlimited.
    velocity_limits, acceleration_limits
        (n,) symmetric bounds :math:`|\dot q_j| \le \bar{\dot q}_j`,
        :math:`|\ddot q_j| \le \bar{\ddot q}_j`; ``inf`` where unbounded.

    Attributes
    ----------
    n : int
        Number of joints = number of columns of every Jacobian.
    frame_names : tuple of str
        Frame 0 is the base, then the recorded frames in chain order; the last is the end
        effector. ``frame=`` accepts an index into this tuple (negative allowed) or a name.
    frame_elements : tuple of int
        Per frame, the index in ``chain`` of the element that outputs it (-1 for the base).
    frame_joints : tuple of int
        Per frame, how many joints move it: the leading nonzero columns of its Jacobian.
    joint_names : tuple of str
    """

    def __init__(
        self,
        name: str,
        chain: Sequence[ChainLink],
        *,
        base_name: str = "base",
        base: ArrayLike | None = None,
        joint_limits: ArrayLike | None = None,
        velocity_limits: ArrayLike | None = None,
        acceleration_limits: ArrayLike | None = None,
    ) -> None:
        self.name = str(name)
        self.chain = tuple(chain)
        self.base = _as_transform(base, f"{self.name}: base pose")
        joint_links = [link for link in self.chain if link.kind != "fixed"]
        self.n = len(joint_links)
        if self.n == 0:
            raise ValueError(f"{self.name}: the chain has no joint; give at least one joint")
        self.joint_names = tuple(
            link.joint_name or f"q{j + 1}" for j, link in enumerate(joint_links)
        )
        repeated = {name for name in self.joint_names if self.joint_names.count(name) > 1}
        if repeated:
            raise ValueError(f"{self.name}: joint names {sorted(repeated)} are repeated")
        names = [base_name]
        # For each recorded frame: the chain element that outputs it, and how many joints
        # move it.
        elements, joints = [-1], [0]
        joints_so_far = 0
        for index, link in enumerate(self.chain):
            if link.kind != "fixed":
                joints_so_far += 1
            if link.frame_name is not None:
                if link.frame_name in names:
                    raise ValueError(f"{self.name}: frame name {link.frame_name!r} is repeated")
                names.append(link.frame_name)
                elements.append(index)
                joints.append(joints_so_far)
        self.frame_names = tuple(names)
        count = len(names)
        # bool is an int: keep True/False out of the lookup (hash(True) == hash(1))
        self._frame_lookup = {
            **{name: i for i, name in enumerate(names)},
            **{i: i % count for i in range(-count, count)},
        }
        self.frame_elements = tuple(elements)
        self.frame_joints = tuple(joints)
        self.revolute_mask = np.array([link.kind == "revolute" for link in joint_links])
        self.revolute_mask.flags.writeable = False
        self.platform_frame: str | None = None
        self.joint_limits = self._limits(joint_limits)
        self.velocity_limits = self._bounds(velocity_limits, "velocity_limits")
        self.acceleration_limits = self._bounds(acceleration_limits, "acceleration_limits")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, n={self.n}, frames={self.frame_names})"

    # ------------------------------------------------------------------ validation
    def _limits(self, limits: ArrayLike | None) -> np.ndarray:
        if limits is None:
            return np.tile([-np.inf, np.inf], (self.n, 1))
        limits = np.array(limits, dtype=float)
        if limits.shape != (self.n, 2) or np.any(np.isnan(limits)):
            raise ValueError(
                f"{self.name}: joint_limits must be an ({self.n}, 2) array of [lower, upper] "
                f"without NaN, got shape {limits.shape}"
            )
        if np.any(limits[:, 0] > limits[:, 1]):
            bad = int(np.argmax(limits[:, 0] > limits[:, 1]))
            raise ValueError(
                f"{self.name}: joint {self.joint_names[bad]} has lower limit "
                f"{limits[bad, 0]} above upper limit {limits[bad, 1]}"
            )
        return limits

    def _bounds(self, bounds: ArrayLike | None, what: str) -> np.ndarray:
        if bounds is None:
            return np.full(self.n, np.inf)
        bounds = np.broadcast_to(np.array(bounds, dtype=float), (self.n,)).copy()
        if np.any(np.isnan(bounds)) or np.any(bounds <= 0):
            raise ValueError(f"{self.name}: {what} must be positive (inf for none), got {bounds}")
        return bounds

    def _check_vector(self, values: ArrayLike, what: str) -> np.ndarray:
        try:
            array = np.array(values, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TaskError(
                f"{self.name}: {what} is not numeric ({exc})",
                hint=f"pass {self.n} numbers, one per joint {self.joint_names}",
            ) from exc
        if array.ndim != 1 or array.size != self.n:
            raise TaskError(
                f"{self.name}: {what} must have shape ({self.n},), got shape {array.shape}",
                hint=f"pass one value per joint {self.joint_names}",
            )
        if not np.all(np.isfinite(array)):
            bad = int(np.argmax(~np.isfinite(array)))
            raise TaskError(
                f"{self.name}: {what} contains NaN or inf (first at index {bad}, "
                f"joint {self.joint_names[bad]})",
                hint="check where the joint values came from (integration, inverse kinematics)",
            )
        return array

    def check_q(self, q: ArrayLike) -> np.ndarray:
        r"""Validate a joint vector :math:`q \in \mathbb{R}^n`.

        Returns
        -------
        ndarray, shape (n,)
            ``q`` as a float array.

        Raises
        ------
        TaskError
            If ``q`` is not numeric, does not have ``n`` entries, or contains NaN/inf.
        """
        return self._check_vector(q, "q")

    def check_qd(self, qd: ArrayLike) -> np.ndarray:
        r"""Validate a joint velocity :math:`\dot q \in \mathbb{R}^n` (as :meth:`check_q`)."""
        return self._check_vector(qd, "q_dot")

    def frame_index(self, frame: int | str) -> int:
        """Index into :attr:`frame_names` of ``frame`` (an int, negative allowed, or a name)."""
        try:
            return self._frame_lookup[frame]
        except (KeyError, TypeError):
            pass
        count = len(self.frame_names)
        if isinstance(frame, str):
            if frame not in self.frame_names:
                raise ValueError(
                    f"{self.name}: unknown frame {frame!r}; frames are {self.frame_names}"
                )
            return self.frame_names.index(frame)
        if isinstance(frame, (int, np.integer)) and not isinstance(frame, bool):
            if -count <= frame < count:
                return int(frame) % count
        raise ValueError(
            f"{self.name}: frame must be a name in {self.frame_names} or an index in "
            f"[{-count}, {count - 1}], got {frame!r}"
        )

    # ------------------------------------------------------------------ kinematics
    # One implementation of the kinematics, in :class:`~lexsdp_teach.state.State`; these
    # methods are the one-off form of it (a State per call). A control loop makes one State
    # per step and asks it everything.
    def state(self, q: ArrayLike, qd: ArrayLike | None = None) -> State:
        r"""The :class:`~lexsdp_teach.state.State` of the robot at :math:`(q, \dot q)`."""
        return State(self, q, qd)

    def frames(self, q: ArrayLike) -> np.ndarray:
        r"""World poses :math:`{}^0T_i(q)` of all recorded frames.

        Returns
        -------
        ndarray, shape (k+1, 4, 4)
            Entry 0 is the base, entry ``-1`` the end effector (order of :attr:`frame_names`).
        """
        return State(self, q).frames

    def joint_frames(self, q: ArrayLike) -> np.ndarray:
        r"""World poses of the joint frames :math:`T_{i-1} B_i`, shape (n, 4, 4).

        Column 2 of the rotation is the joint axis :math:`z_j`, column 3 its origin :math:`o_j`.
        """
        return State(self, q).joint_frames

    def pose(self, q: ArrayLike, frame: int | str = -1) -> np.ndarray:
        """World pose (4, 4) of ``frame`` (index or name; default the end effector)."""
        return State(self, q).pose(frame)

    def position(
        self, q: ArrayLike, frame: int | str = -1, point: ArrayLike | None = None
    ) -> np.ndarray:
        r"""World position (3,) of a point fixed in ``frame``.

        Parameters
        ----------
        q : array_like, shape (n,)
        frame : int or str
        point : array_like, shape (3,), optional
            Coordinates :math:`{}^f p` of the point in the frame (default its origin); the result
            is :math:`R_f\,{}^f p + t_f`.

        Returns
        -------
        ndarray, shape (3,)
        """
        return State(self, q).position(frame, point)

    def jacobian(
        self, q: ArrayLike, frame: int | str = -1, point: ArrayLike | None = None
    ) -> np.ndarray:
        r"""Geometric Jacobian (6, n) of a point fixed in ``frame``.

        Rows 0-2: :math:`\partial v_p / \partial \dot q` (linear velocity of the point), rows
        3-5: :math:`\partial \omega_f / \partial \dot q` (angular velocity of the frame), both
        in world coordinates (thesis (6)). Columns of joints after the frame are zero.
        """
        return State(self, q).jacobian(frame, point)

    def jacobian_dot(
        self, q: ArrayLike, qd: ArrayLike, frame: int | str = -1, point: ArrayLike | None = None
    ) -> np.ndarray:
        r"""Analytic time derivative :math:`\dot J(q, \dot q)` (6, n) of :meth:`jacobian`.

        Uses :math:`\dot z_j = \omega_j \times z_j`, :math:`\dot o_j = v_{o_j}` (module
        docstring), so that :math:`\ddot\sigma = \dot J \dot q + J \ddot q` (thesis (59))
        holds exactly.
        """
        return State(self, q, qd).jacobian_dot(frame, point)
