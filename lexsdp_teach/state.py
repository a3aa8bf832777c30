r"""The kinematic state of a robot at one instant: forward kinematics once, everything else cached.

A :class:`State` holds a robot and its joint positions and velocities :math:`(q, \dot q)`. It
runs the forward kinematics of the chain once, when it is made, and then computes on demand,
once each, whatever the robot tasks ask for: the pose of a frame, the position, geometric
Jacobian :math:`J` and its time derivative :math:`\dot J` of a point fixed in a frame, and the
arm's centre of gravity with its Jacobian and :math:`\dot J`. A control step makes one State;
every robot task of the step reads from it, so no task recomputes a chain.

Jacobian of a point (thesis (2), (6))
-------------------------------------
Joint :math:`j` moves along or about the axis :math:`z_j` through :math:`o_j` of its joint frame
(:mod:`lexsdp_teach.robots.base`). For a world point :math:`p` moved by the first :math:`c`
joints, column :math:`j < c` of the (6, n) geometric Jacobian is

.. math::

    J_j = \begin{bmatrix} z_j \times (p - o_j) \\ z_j \end{bmatrix} \text{ (revolute)},
    \qquad J_j = \begin{bmatrix} z_j \\ 0 \end{bmatrix} \text{ (prismatic)},

and the other columns are zero. Written as :math:`z_j \times p - z_j \times o_j`, the products
:math:`z_j \times o_j` are shared by every point and computed once per State.

Its time derivative
-------------------
With :math:`w_j = \dot q_j z_j` for a revolute joint (0 otherwise), the angular velocity of joint
frame :math:`j` is :math:`\omega_j = \sum_{i<j} w_i`, so :math:`\dot z_j = \omega_j \times z_j`,
and a point moved by the first :math:`c` joints has velocity

.. math::

    v_p = \Big(\sum_{i<c} w_i\Big) \times p - \sum_{i<c} w_i \times o_i
          + \sum_{i<c,\ \text{prismatic}} \dot q_i z_i ,

three cumulative sums shared by every point (the joint origins :math:`o_j` are such points,
with :math:`c = j`). Then

.. math::

    \dot J_j = \begin{bmatrix} \dot z_j \times (p - o_j) + z_j \times (v_p - v_{o_j}) \\
               \dot z_j \end{bmatrix} \text{ (revolute)}, \qquad
    \dot J_j = \begin{bmatrix} \dot z_j \\ 0 \end{bmatrix} \text{ (prismatic)},

so that :math:`\ddot\sigma = \dot J\dot q + J\ddot q` (59) holds exactly.

Most tasks need only the drift :math:`\dot J\dot q`, the point's acceleration at
:math:`\ddot q = 0`. Summed over the columns, with :math:`A = \sum_{j<c} \dot q_j \dot z_j`,
:math:`S = \sum_{j<c} \dot q_j z_j` over the revolute joints and :math:`F` the same sum of the
point-independent parts of the columns, it is

.. math::

    \dot J\dot q = \begin{bmatrix} A \times p + S \times v_p - F \\ A \end{bmatrix}:

three cumulative sums shared by every point, then two cross products per point
(:meth:`State.drift`), instead of a (6, n) matrix.

Arm centre of gravity (thesis 4.1.4)
------------------------------------
:math:`c = \frac{1}{M}\sum_i m_i p_i` over the link CoMs :math:`p_i`, :math:`J_c =
\frac{1}{M}\sum_i m_i J_{v}(p_i)`, :math:`\dot J_c` likewise. The offset used by the CoG task
(103) is the horizontal CoG position relative to the platform centre :math:`p_b`, in the
platform's yaw frame, :math:`e = S R_z(\psi)^\top (c - p_b)` with :math:`S = [I_2\ 0]`. With
:math:`d = c - p_b`, :math:`J_d = J_c - J_b` and :math:`J_\psi` the :math:`\omega_z` row of the
platform frame, :math:`\partial R_z^\top/\partial\psi = -R_z^\top [e_z]_\times` gives

.. math::

    J_e = S R_z^\top M, \quad M = J_d - [e_z]_\times d\, J_\psi, \qquad
    \dot J_e = S R_z^\top (\dot M - \dot\psi [e_z]_\times M), \quad
    \dot M = \dot J_d - [e_z]_\times (\dot d\, J_\psi + d\, \dot J_\psi).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import TaskError

if TYPE_CHECKING:
    from .robots.base import Robot

__all__ = ["State", "cross", "forward_kinematics"]

Frame = int | str

# a x b = (a b^T).ravel() @ _LEVI_CIVITA; the skew matrix [p]x = (_SKEW @ p).reshape(3, 3).
# Products with 0 and +-1 are exact, so both give the same floats as the formulas written out.
_LEVI_CIVITA = np.zeros((9, 3))
_SKEW = np.zeros((9, 3))
for _i, _j, _k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
    _LEVI_CIVITA[3 * _j + _k, _i], _LEVI_CIVITA[3 * _k + _j, _i] = 1.0, -1.0
    _SKEW[3 * _j + _k, _i], _SKEW[3 * _k + _j, _i] = -1.0, 1.0
# [[p]x; [v]x] (6, 3) from the 6 numbers (p, v)
_SKEW_PAIR = np.zeros((18, 6))
_SKEW_PAIR[:9, :3], _SKEW_PAIR[9:, 3:] = _SKEW, _SKEW


# np.cumsum without its Python wrapper: the same additions, in the same order
_accumulate = np.add.accumulate


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    r"""Row-wise cross product :math:`a \times b` of (..., 3) arrays.

    As one product with the Levi-Civita symbol: for the short arrays of a robot chain this is
    several times quicker than :func:`numpy.cross`, which dominated the profile of the old
    kinematics.
    """
    outer = np.asarray(a)[..., :, None] * np.asarray(b)[..., None, :]
    return outer.reshape(outer.shape[:-2] + (9,)) @ _LEVI_CIVITA


def _skew(p: np.ndarray) -> np.ndarray:
    return (_SKEW @ p).reshape(3, 3)


def _chain_arrays(robot: Robot) -> dict:
    """Per-robot constants of the vectorised kinematics, computed once and kept on the robot."""
    arrays = robot.__dict__.get("_chain_arrays")
    if arrays is None:
        chain = robot.chain
        joints = [link for link in chain if link.kind != "fixed"]
        revolute = np.array([link.kind == "revolute" for link in joints])
        kinds = [link.kind for link in chain]
        # M(q) = K0 + cos(q) K1 + sin(q) K2 (revolute), I + q K3 (prismatic), I (fixed), so
        # every element B M A = C0 + cos C1 + sin C2 + q C3 with constant C: one product
        k0, k1, k2, k3 = np.zeros((4, 4, 4))
        k0[2, 2] = k0[3, 3] = k1[0, 0] = k1[1, 1] = k2[1, 0] = k3[2, 3] = 1.0
        k2[0, 1] = -1.0
        zero = np.zeros((4, 4))
        parts = {
            "revolute": (k0, k1, k2, zero),
            "prismatic": (np.eye(4), zero, zero, k3),
            "fixed": (np.eye(4), zero, zero, zero),
        }
        terms = np.array(
            [[link.before @ m @ link.after for m in parts[link.kind]] for link in chain]
        )
        joint_elements = [i for i, kind in enumerate(kinds) if kind != "fixed"]
        element_joint = np.cumsum([kind != "fixed" for kind in kinds]) - 1
        arrays = {
            "before": np.array([link.before for link in joints]),
            # per chain element: its joint (any for a fixed one) and the constants above
            "element_joint": np.maximum(element_joint, 0),
            "element_offset": np.array([link.offset for link in chain]),
            "constant": terms[:, 0],
            "varying": terms[:, 1:].reshape(len(chain), 3, 16),
            # which of (cos q, sin q, q) each element uses, in the order of the concatenation
            "uses": np.concatenate(
                [
                    [kind == "revolute" for kind in kinds],
                    [kind == "revolute" for kind in kinds],
                    [kind == "prismatic" for kind in kinds],
                ]
            ).astype(float),
            # pose before each joint element, in the (elements + 1) array of the prefix products
            "joint_rows": np.array(joint_elements),
            "kinds": np.array([revolute, ~revolute], dtype=float),
            "revolute_column": revolute.astype(float)[:, None],
            "prismatic_column": (~revolute).astype(float)[:, None],
            "frame_rows": np.array(robot.frame_elements) + 1,
        }
        robot.__dict__["_chain_arrays"] = arrays
    return arrays


def forward_kinematics(robot: Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""World poses of every chain element's output and of every joint frame.

    :math:`T_i = T_{i-1} B_i M_i(q) A_i` (:mod:`lexsdp_teach.robots.base`). The elements
    :math:`B_i M_i A_i` are built for the whole chain at once, and the products along it as
    a prefix scan: after the passes with shifts 1, 2, 4, ..., entry :math:`i` holds
    :math:`T_0 E_1 \cdots E_i`, in :math:`\lceil\log_2(m+1)\rceil` batched products
    instead of :math:`m` small ones.

    Parameters
    ----------
    robot : Robot
    q : ndarray, shape (n,)
        Validated joint positions.

    Returns
    -------
    outputs : ndarray, shape (m, 4, 4)
        :math:`T_i` of every chain element, in chain order (read-only).
    joint_frames : ndarray, shape (n, 4, 4)
        :math:`T_{i-1} B_i` of every joint (column 2: axis :math:`z_j`, column 3: origin).
    """
    poses, joint_frames = _chain_poses(robot, q)
    return poses[1:], joint_frames


def _chain_poses(robot: Robot, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`forward_kinematics` with the base pose first: (m + 1, 4, 4), then the joints'."""
    arrays = _chain_arrays(robot)
    value = q[arrays["element_joint"]] + arrays["element_offset"]
    m = value.size
    terms = np.concatenate((np.cos(value), np.sin(value), value)) * arrays["uses"]
    poses = np.empty((m + 1, 4, 4))
    poses[0] = robot.base
    poses[1:] = arrays["constant"] + (
        terms.reshape(3, m).T[:, None, :] @ arrays["varying"]
    ).reshape(m, 4, 4)
    shift = 1
    while shift <= m:
        poses[shift:] = poses[:-shift] @ poses[shift:]
        shift *= 2
    poses.flags.writeable = False  # the State hands out views of it
    return poses, poses[arrays["joint_rows"]] @ arrays["before"]


class State:
    r"""Robot, joint positions :math:`q` and velocities :math:`\dot q`, with cached kinematics.

    Parameters
    ----------
    robot : Robot
        Any :class:`~lexsdp_teach.robots.base.Robot`.
    q : array_like, shape (n,)
        Joint positions.
    qd : array_like, shape (n,), optional
        Joint velocities (default zero: enough for poses and Jacobians).

    Raises
    ------
    TaskError
        If ``q`` or ``qd`` does not have ``n`` finite entries.

    Notes
    -----
    A State is a snapshot: ``q`` and ``qd`` are read-only copies, and every cached value stays
    true for the State's lifetime. Make a new State after each integration step.
    """

    def __init__(self, robot: Robot, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        self._setup(
            robot, robot.check_q(q), np.zeros(robot.n) if qd is None else robot.check_qd(qd)
        )

    @classmethod
    def _next(cls, robot: Robot, q: np.ndarray, qd: np.ndarray) -> State:
        """The State of fresh float arrays the package computed (the loop's integration).

        Checked only for what could go wrong there, non-finite values (a sum that is not
        finite); then the public constructor runs and raises its own error.
        """
        if q.shape != (robot.n,) or qd.shape != q.shape or not math.isfinite(q.sum() + qd.sum()):
            return cls(robot, q, qd)
        state = cls.__new__(cls)
        state._setup(robot, q, qd)
        return state

    def _setup(self, robot: Robot, q: np.ndarray, qd: np.ndarray) -> None:
        self.robot = robot
        self.q, self.qd = q, qd
        q.flags.writeable = False
        qd.flags.writeable = False
        poses, joint_frames = _chain_poses(robot, q)
        self._poses = poses
        self.joint_frames = joint_frames
        self.axes = joint_frames[:, :3, 2]
        self.origins = joint_frames[:, :3, 3]
        self._cache: dict = {}
        self._keys = robot.__dict__.setdefault("_state_keys", {})

    def __repr__(self) -> str:
        return f"State({self.robot.name}, q={np.round(self.q, 4).tolist()})"

    def memo(self, key: tuple, compute: Callable[[], Any]) -> Any:
        """``compute()``, cached under ``key`` for the State's lifetime.

        Robot tasks keep here what several of their methods share (closest points, RPY rate
        maps), so that value, Jacobian and J-dot of one step compute it once. A task keys its
        entries by itself, not by its ``id``, which a new task may reuse once the old one is
        gone.
        """
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    # ------------------------------------------------------------------ frames and points
    def _key(self, frame: Frame, point: ArrayLike | None) -> tuple:
        if type(frame) is bool:  # (True, None) would hash as (1, None)
            raise ValueError(f"{self.robot.name}: frame must be a name or an index, got {frame!r}")
        try:  # frames and points the tasks use again and again: normalised once per robot
            return self._keys[frame, point]
        except (KeyError, TypeError):
            pass
        index = self.robot.frame_index(frame)
        if point is None:
            key = index, None
        else:
            values = np.asarray(point, dtype=float).reshape(-1)
            if values.size != 3 or not np.all(np.isfinite(values)):
                raise ValueError(
                    f"{self.robot.name}: point must be 3 finite coordinates in the "
                    f"frame, got {values}"
                )
            key = index, tuple(float(x) for x in values)
        if point is None or type(point) is tuple:
            self._keys[frame, point] = key
        return key

    @property
    def frames(self) -> np.ndarray:
        """World poses (k+1, 4, 4) of all recorded frames (order of ``robot.frame_names``)."""
        if "frames" not in self._cache:
            self._cache["frames"] = self._poses[_chain_arrays(self.robot)["frame_rows"]]
        return self._cache["frames"]

    def pose(self, frame: Frame = -1) -> np.ndarray:
        """World pose (4, 4) of ``frame`` (index or name; default the end effector)."""
        index = self.robot.frame_index(frame)
        if index == 0:
            return self.robot.base
        return self._poses[self.robot.frame_elements[index] + 1]

    def position(self, frame: Frame = -1, point: ArrayLike | None = None) -> np.ndarray:
        r"""World position (3,) of a point fixed in ``frame``: :math:`R_f\,{}^f p + t_f`."""
        key = self._key(frame, point)
        cached = self._cache.get(("p",) + key)
        if cached is None:
            pose = self.pose(key[0])
            cached = (
                pose[:3, 3].copy()
                if key[1] is None
                else pose[:3, :3] @ np.array(key[1]) + pose[:3, 3]
            )
            self._cache[("p",) + key] = cached
        return cached

    def _count(self, index: int) -> int:
        return self.robot.frame_joints[index]

    def _columns(self) -> tuple[np.ndarray, np.ndarray]:
        r"""Per joint, :math:`z_j` (revolute, else 0) and the rest of the Jacobian column.

        Column :math:`j` of the linear rows is ``turning[j] @ [p]x - fixed[j]``:
        :math:`z_j \times p - z_j \times o_j` (revolute) or :math:`0 - (-z_j)` (prismatic), so
        one product serves both kinds of joint.
        """
        columns = self._cache.get("columns")
        if columns is None:
            arrays = _chain_arrays(self.robot)
            turning = self.axes * arrays["revolute_column"]
            fixed = cross(turning, self.origins) - self.axes * arrays["prismatic_column"]
            columns = self._cache["columns"] = turning, fixed
        return columns

    def jacobian(self, frame: Frame = -1, point: ArrayLike | None = None) -> np.ndarray:
        r"""Geometric Jacobian (6, n) of a point fixed in ``frame`` (module docstring).

        Rows 0-2: linear velocity of the point, rows 3-5: angular velocity of the frame, world
        coordinates (thesis (6)); columns of joints after the frame are zero.
        """
        key = self._key(frame, point)
        cached = self._cache.get(("J",) + key)
        if cached is None:
            count = self._count(key[0])
            cached = np.zeros((6, self.robot.n))
            if count:
                turning, fixed = self._columns()
                turning = turning[:count]
                cached[:3, :count] = (turning @ _skew(self.position(*key)) - fixed[:count]).T
                cached[3:, :count] = turning.T
            self._cache[("J",) + key] = cached
        return cached

    def _motion(self) -> dict:
        r"""Joint-frame rates, the cumulative sums of the module docstring, and the J-dot parts.

        With :math:`\Omega_j = \omega_j` (the spins before joint :math:`j`), :math:`M_j` and
        :math:`L_j` the sums of :math:`w_i \times o_i` and of the slides before it, the origin
        moves at :math:`v_{o_j} = \Omega_j \times o_j - M_j + L_j`, and Jacobi's identity turns
        the part of the J-dot column that does not depend on the point into
        :math:`\dot z_j \times o_j + z_j \times v_{o_j} = \Omega_j \times (z_j \times o_j) +
        z_j \times (L_j - M_j)`: with :math:`\dot z_j = \Omega_j \times z_j`, one cross product
        of three stacked blocks. As :meth:`_columns` does for :math:`J`, two arrays then give
        every column of :math:`\dot J` in one product.
        """
        motion = self._cache.get("motion")
        if motion is None:
            arrays = _chain_arrays(self.robot)
            axes, n = self.axes, self.robot.n
            turning, fixed = self._columns()
            # qd_j on the revolute joints, on the prismatic ones: spins w_j and slides
            rates = self.qd * arrays["kinds"]
            both = axes * rates[:, :, None]
            sums = _accumulate(both, axis=1)
            omega, slid = sums - both  # exclusive sums: joints before j
            moment = fixed * rates[0][:, None]  # w_j x o_j = qd_j (z_j x o_j)
            moment_sum = _accumulate(moment, axis=0)
            products = cross(
                np.concatenate((omega, omega, axes)),
                np.concatenate((axes, fixed, slid - (moment_sum - moment))),
            )
            axis_rate = products[:n]
            turning_rate = axis_rate * arrays["revolute_column"]
            motion = {
                "spin_sum": sums[0],
                "slide_sum": sums[1],
                "moment_sum": moment_sum,
                # J-dot column j: [zdot_j, z_j] (revolute) @ [[p]x; [v_p]x] - fixed_rate[j]
                "turning_rate": turning_rate,
                "turning_pair": np.concatenate((turning_rate, turning), axis=1),
                "fixed_rate": (products[n : 2 * n] + products[2 * n :]) * arrays["revolute_column"]
                - axis_rate * arrays["prismatic_column"],
            }
            self._cache["motion"] = motion
        return motion

    def _drift_sums(self) -> np.ndarray:
        r"""(n, 12): the sums :math:`A, S, F` of :meth:`drift` and :math:`G` over joints 0..j.

        With :math:`w_j = \dot q_j z_j` (revolute), :math:`g_j = \dot q_j` times the fixed part
        of column :math:`j` of :math:`J` (:meth:`_columns`), and :math:`\Omega_j`, :math:`G_j`
        their sums over the joints before :math:`j`: :math:`\dot q_j\dot z_j = \Omega_j \times
        w_j`, and :math:`\dot q_j` times the fixed part of the :math:`\dot J` column is
        :math:`\Omega_j \times g_j - w_j \times G_j` (Jacobi's identity, as in
        :meth:`_motion`): one cross product of stacked blocks. The last three columns are the
        inclusive :math:`G`, so that a point has :math:`v_p = S \times p - G`.
        """
        sums = self._cache.get("drift_sums")
        if sums is None:
            n = self.robot.n
            turning, fixed = self._columns()
            own = np.concatenate((turning, fixed), axis=1) * self.qd[:, None]  # w_j, g_j
            before = _accumulate(own, axis=0) - own  # Omega_j, G_j
            spin, omega = own[:, :3], before[:, :3]
            products = cross(
                np.concatenate((omega, omega, spin)),
                np.concatenate((spin, own[:, 3:], before[:, 3:])),
            )
            # the per-joint terms of A, S, F, G side by side, then all four sums in one pass
            terms = np.empty((n, 12))
            terms[:, :3] = products[:n]
            terms[:, 3:6] = spin
            np.subtract(products[n : 2 * n], products[2 * n :], out=terms[:, 6:9])
            terms[:, 9:] = own[:, 3:]
            sums = self._cache["drift_sums"] = _accumulate(terms, axis=0)
        return sums

    def drift(self, frame: Frame = -1, point: ArrayLike | None = None) -> np.ndarray:
        r""":math:`\dot J\dot q` (6,) of :meth:`jacobian_dot`, without the matrix (see the top).

        The linear acceleration of the point and the angular acceleration of the frame when
        :math:`\ddot q = 0`; equal to ``jacobian_dot(frame, point) @ qd`` up to round-off.
        """
        key = self._key(frame, point)
        cached = self._cache.get(("drift",) + key)
        if cached is None:
            count = self._count(key[0])
            if not count:
                cached = np.zeros(6)
            else:
                a1, a2, a3, s1, s2, s3, f1, f2, f3 = self._drift_sums()[count - 1, :9].tolist()
                p1, p2, p3 = self.position(*key).tolist()
                v1, v2, v3 = self.velocity(*key).tolist()
                # A x p + S x v - F, written out on floats
                cached = np.array(
                    [
                        a2 * p3 - a3 * p2 + s2 * v3 - s3 * v2 - f1,
                        a3 * p1 - a1 * p3 + s3 * v1 - s1 * v3 - f2,
                        a1 * p2 - a2 * p1 + s1 * v2 - s2 * v1 - f3,
                        a1,
                        a2,
                        a3,
                    ]
                )
            self._cache[("drift",) + key] = cached
        return cached

    def velocity(self, frame: Frame = -1, point: ArrayLike | None = None) -> np.ndarray:
        r"""World velocity (3,) :math:`v_p = J_v\dot q` of a point fixed in ``frame``."""
        key = self._key(frame, point)
        cached = self._cache.get(("v",) + key)
        if cached is None:  # the drift, its task and the record all ask for it
            cached = self._cache[("v",) + key] = self.jacobian(*key)[:3] @ self.qd
        return cached

    def jacobian_dot(self, frame: Frame = -1, point: ArrayLike | None = None) -> np.ndarray:
        r"""Analytic :math:`\dot J(q, \dot q)` (6, n) of :meth:`jacobian` (module docstring)."""
        key = self._key(frame, point)
        cached = self._cache.get(("Jd",) + key)
        if cached is None:
            count = self._count(key[0])
            cached = np.zeros((6, self.robot.n))
            if count:
                m = self._motion()
                pair = np.concatenate((self.position(*key), self.velocity(*key)))
                turn = m["turning_pair"][:count] @ (_SKEW_PAIR @ pair).reshape(6, 3)
                cached[:3, :count] = (turn - m["fixed_rate"][:count]).T
                cached[3:, :count] = m["turning_rate"][:count].T
            self._cache[("Jd",) + key] = cached
        return cached

    # ------------------------------------------------------------------ centre of gravity
    def _mass_points(self) -> tuple[dict, np.ndarray]:
        """The robot's mass constants and the world CoM points (links, 3) of this State."""
        robot = self.robot
        constants = robot.__dict__.get("_mass_points")
        if constants is None:
            masses = getattr(robot, "link_masses", None)
            if masses is None:
                raise TaskError(
                    f"{robot.name} has no link masses, so it has no centre of gravity",
                    hint="use a robot with link_masses, link_coms and com_frames (e.g. Kinton)",
                )
            frames = [robot.frame_index(f) for f in robot.com_frames]
            counts = np.array([robot.frame_joints[f] for f in frames])
            weights = masses / masses.sum()
            # [j, i]: the weight of CoM i if joint j moves it (joint j before its frame)
            moved_by = (np.arange(robot.n)[:, None] < counts[None, :]) * weights[None, :]
            coms = np.asarray(robot.link_coms, dtype=float)
            rows = [robot.frame_elements[f] + 1 for f in frames]
            step = rows[1] - rows[0] if len(rows) > 1 else 1
            if step > 0 and rows == list(range(rows[0], rows[-1] + 1, step)):
                rows = slice(rows[0], rows[-1] + 1, step)  # a view, not a copy, of the poses
            constants = {
                "rows": rows,
                "last": counts - 1,  # the last joint that moves each CoM
                "moved": (counts > 0)[:, None],
                "all_moved": bool(np.all(counts > 0)),
                # [c_i; 1] as columns, for [R_i t_i] [c_i; 1] of every link in one product
                "homogeneous": np.concatenate([coms, np.ones((len(frames), 1))], axis=1)[
                    :, :, None
                ],
                "weights": weights,
                # the CoG (row 0), then per joint the weighted sum of the CoMs it moves
                "sums": np.concatenate((weights[None, :], moved_by)),
                "moved_by": moved_by,
                "column_weight": moved_by.sum(axis=1)[:, None],
            }
            robot.__dict__["_mass_points"] = constants
        cached = self._cache.get("com_points")
        if cached is None:
            # R_i c_i + t_i = [R_i t_i] [c_i; 1] for every link at once
            points = (self._poses[constants["rows"]] @ constants["homogeneous"])[:, :3, 0]
            sums = constants["sums"] @ points
            cached = self._cache["com_points"] = points, sums[1:], sums[0]
        return constants, cached[0]

    def cog(self) -> np.ndarray:
        r"""Arm centre of gravity :math:`c = \frac{1}{M}\sum_i m_i p_i` (3,), world."""
        self._mass_points()
        return self._cache["com_points"][2]

    def cog_jacobian(self) -> np.ndarray:
        r""":math:`J_c = \frac{1}{M}\sum_i m_i J_v(p_i)` (3, n), :math:`\dot c = J_c\dot q`.

        Column :math:`j`: :math:`z_j \times (S_j - W_j o_j)` (revolute) or :math:`W_j z_j`
        (prismatic), with :math:`W_j` the mass share moved by joint :math:`j` and :math:`S_j`
        the mass-weighted sum of the CoMs it moves.
        """
        if "J_cog" not in self._cache:
            constants, _ = self._mass_points()
            moment = self._cache["com_points"][1]
            turning, fixed = self._columns()
            self._cache["J_cog"] = (cross(turning, moment) - constants["column_weight"] * fixed).T
        return self._cache["J_cog"]

    def cog_jacobian_dot(self) -> np.ndarray:
        r""":math:`\dot J_c = \frac{1}{M}\sum_i m_i \dot J_v(p_i)` (3, n) along :math:`\dot q`."""
        if "Jd_cog" not in self._cache:
            constants, points = self._mass_points()
            moment = self._cache["com_points"][1]
            m = self._motion()
            last = constants["last"]
            count = len(points)
            turning, _ = self._columns()
            products = cross(
                np.concatenate((m["spin_sum"][last], m["turning_rate"])),
                np.concatenate((points, moment)),
            )
            # v_p = (sum w_i) x p - sum w_i x o_i + sum of the slides, over the joints moving p
            velocities = products[:count] - m["moment_sum"][last] + m["slide_sum"][last]
            if not constants["all_moved"]:
                velocities = np.where(constants["moved"], velocities, 0.0)
            moment_rate = constants["moved_by"] @ velocities
            self._cache["Jd_cog"] = (
                products[count:]
                + cross(turning, moment_rate)
                - constants["column_weight"] * m["fixed_rate"]
            ).T
        return self._cache["Jd_cog"]

    def cog_drift(self) -> np.ndarray:
        r""":math:`\dot J_c\dot q` (3,): the mass-weighted :meth:`drift` of the link CoMs."""
        return self._cog_motion()[1]

    def _cog_motion(self) -> tuple[np.ndarray, np.ndarray]:
        r"""The CoG's velocity :math:`J_c\dot q` and drift :math:`\dot J_c\dot q`, (3,) each.

        Each CoM's velocity :math:`v = S \times p - G` and drift :math:`A \times p + S \times v
        - F` from the sums of :meth:`_drift_sums` over the joints that move it, for all the
        CoMs at once, then both mass-weighted sums in one product.
        """
        motion = self._cache.get("cog_motion")
        if motion is None:
            constants, points = self._mass_points()
            count = len(points)
            sums = self._drift_sums()[constants["last"]]
            spin = sums[:, 3:6]
            velocities = cross(spin, points) - sums[:, 9:]
            products = cross(
                np.concatenate((sums[:, :3], spin)), np.concatenate((points, velocities))
            )
            both = np.concatenate(
                (velocities, products[:count] + products[count:] - sums[:, 6:9]), axis=1
            )
            if not constants["all_moved"]:
                both = np.where(constants["moved"], both, 0.0)
            both = constants["weights"] @ both
            motion = self._cache["cog_motion"] = both[:3], both[3:]
        return motion

    def _offset_parts(self) -> dict:
        parts = self._cache.get("offset")
        if parts is None:
            frame = self.robot.platform_frame
            if frame is None:
                raise TaskError(
                    f"{self.robot.name} has no platform frame, so no CoG offset (103): it is "
                    "measured from the platform",
                    hint="use a robot with a platform_frame and link masses (e.g. Kinton)",
                )
            pose = self.pose(frame)
            yaw = math.atan2(pose[1, 0], pose[0, 0])
            c, s = math.cos(yaw), math.sin(yaw)
            lever = self.cog() - pose[:3, 3]
            d_x, d_y = lever[:2].tolist()
            # J_e = S R_z^T (J_c - J_b - [e_z]x d J_psi) with [e_z]x d = (-d_y, d_x, 0): one
            # product of the rows of J_c and of the platform's (v, omega) Jacobian
            weights = np.array(
                [
                    [c, s, 0.0, -c, -s, 0.0, 0.0, 0.0, c * d_y - s * d_x],
                    [-s, c, 0.0, s, -c, 0.0, 0.0, 0.0, -s * d_y - c * d_x],
                ]
            )
            stacked = np.concatenate((self.cog_jacobian(), self.jacobian(frame)))
            parts = {
                "lever": lever,
                "lever_xy": (d_x, d_y),
                "offset": np.array([c * d_x + s * d_y, -s * d_x + c * d_y]),
                "jacobian": weights @ stacked,
                "frame": frame,
                "yaw": (c, s),
            }
            self._cache["offset"] = parts
        return parts

    def cog_offset(self) -> np.ndarray:
        r"""Horizontal CoG offset :math:`e = S R_z(\psi)^\top (c - p_b)` (2,), (103)."""
        return self._offset_parts()["offset"]

    def cog_offset_jacobian(self) -> np.ndarray:
        r""":math:`J_e = S R_z^\top (J_c - J_b - [e_z]_\times (c - p_b) J_\psi)` (2, n)."""
        return self._offset_parts()["jacobian"]

    def cog_offset_jacobian_dot(self) -> np.ndarray:
        r""":math:`\dot J_e` (2, n) along :math:`\dot q` (module docstring)."""
        parts = self._offset_parts()
        frame = parts["frame"]
        J_platform = self.jacobian(frame)
        Jd_platform = self.jacobian_dot(frame)
        qd = self.qd
        lever, rate = parts["lever"], self.cog_jacobian() @ qd - J_platform[:3] @ qd
        # M = J_c - J_b - [e_z]x d J_psi, and its derivative along qd
        bracket = self.cog_jacobian() - J_platform[:3]
        bracket -= np.array([-lever[1], lever[0], 0.0])[:, None] * J_platform[5]
        bracket_dot = self.cog_jacobian_dot() - Jd_platform[:3]
        bracket_dot -= np.array([-rate[1], rate[0], 0.0])[:, None] * J_platform[5]
        bracket_dot -= np.array([-lever[1], lever[0], 0.0])[:, None] * Jd_platform[5]
        yaw_rate = J_platform[5] @ qd
        c, s = parts["yaw"]
        rz_t = np.array([[c, s, 0.0], [-s, c, 0.0]])  # S R_z^T: its first two rows
        # S R_z^T [e_z]x: the rows (s, -c, 0), (c, s, 0)
        rz_t_ez = np.array([[s, -c, 0.0], [c, s, 0.0]])
        return -yaw_rate * rz_t_ez @ bracket + rz_t @ bracket_dot

    def cog_offset_drift(self) -> np.ndarray:
        r""":math:`\dot J_e\dot q` (2,) of :meth:`cog_offset_jacobian_dot`, without the matrix.

        :math:`S R_z^\top (\dot M\dot q - \dot\psi [e_z]_\times M\dot q)` with
        :math:`M\dot q = \dot d - [e_z]_\times d\,\dot\psi` and :math:`\dot M\dot q =
        \dot J_d\dot q - [e_z]_\times(\dot d\,\dot\psi + d\,\dot J_\psi\dot q)`, on floats.
        """
        cached = self._cache.get("drift_offset")
        if cached is None:
            parts = self._offset_parts()
            frame = parts["frame"]
            d_x, d_y = parts["lever_xy"]
            v_c, drift_c = self._cog_motion()
            # the platform's twist: its velocity and, last, the yaw rate
            b_vx, b_vy, _, _, _, yaw_rate = (self.jacobian(frame) @ self.qd).tolist()
            c_vx, c_vy, _ = v_c.tolist()
            r_x, r_y = c_vx - b_vx, c_vy - b_vy
            # M qd = d-dot - [e_z]x d psi-dot
            m_x, m_y = r_x + d_y * yaw_rate, r_y - d_x * yaw_rate
            c_x, c_y, _ = drift_c.tolist()
            b_x, b_y, _, _, _, yaw_drift = self.drift(frame).tolist()
            # [e_z]x v = (-v_y, v_x, 0): only the x and y rows reach S R_z^T
            n_x = c_x - b_x + r_y * yaw_rate + d_y * yaw_drift
            n_y = c_y - b_y - r_x * yaw_rate - d_x * yaw_drift
            c, s = parts["yaw"]
            # S R_z^T [e_z]x: the rows (s, -c, 0), (c, s, 0)
            cached = np.array(
                [
                    -yaw_rate * (s * m_x - c * m_y) + (c * n_x + s * n_y),
                    -yaw_rate * (c * m_x + s * m_y) + (-s * n_x + c * n_y),
                ]
            )
            self._cache["drift_offset"] = cached
        return cached
