r"""Rotations: elementary rotations, roll-pitch-yaw angles, their rate map, and SO(3) exp/log.

Conventions (used everywhere in the package):

* elementary rotations :math:`R_x(\phi), R_y(\theta), R_z(\psi)` act on column vectors;
* roll-pitch-yaw :math:`\mathrm{rpy} = (\phi, \theta, \psi)` means
  :math:`R = R_z(\psi)\, R_y(\theta)\, R_x(\phi)` (fixed-axis X-Y-Z, i.e. yaw applied last);
* the world angular velocity is :math:`\omega = T(\mathrm{rpy})\, \dot{\mathrm{rpy}}` with

  .. math::

      T(\phi, \theta, \psi) = \begin{bmatrix}
          c_\psi c_\theta & -s_\psi & 0 \\
          s_\psi c_\theta & c_\psi & 0 \\
          -s_\theta & 0 & 1 \end{bmatrix},

  obtained from :math:`\omega = \dot\psi\, e_z + \dot\theta\, R_z(\psi) e_y +
  \dot\phi\, R_z(\psi) R_y(\theta) e_x`; it is singular at :math:`\theta = \pm\pi/2`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "rot_x",
    "rot_y",
    "rot_z",
    "skew",
    "transform",
    "rpy_to_matrix",
    "rpy",
    "rpy_rate_matrix",
    "so3_exp",
    "so3_log",
    "check_rotation",
    "ORTHONORMAL_TOL",
]

#: largest entry of :math:`|R^\top R - I|` a rotation matrix may have (rounding of its entries)
ORTHONORMAL_TOL = 1e-6


def check_rotation(rotation: ArrayLike, what: str = "the rotation") -> np.ndarray:
    r"""``rotation`` as a (3, 3) float array, or a ValueError saying why it is not a rotation.

    A (4, 4) transform gives its rotation block. A rotation matrix is finite, has
    :math:`R^\top R = I` (every entry within :data:`ORTHONORMAL_TOL`) and :math:`\det R = +1`.
    """
    matrix = np.asarray(rotation, dtype=float)
    if matrix.shape == (4, 4):
        matrix = matrix[:3, :3]
    if matrix.shape != (3, 3):
        raise ValueError(
            f"{what} must be a (3, 3) rotation matrix or a (4, 4) transform, got shape "
            f"{matrix.shape}"
        )
    if not np.all(np.isfinite(matrix)):
        raise ValueError(f"{what} contains NaN or inf: {matrix.tolist()}")
    gap = float(np.abs(matrix.T @ matrix - np.eye(3)).max())
    determinant = float(np.linalg.det(matrix))
    if gap > ORTHONORMAL_TOL or determinant < 0:
        raise ValueError(
            f"{what} is not a rotation matrix: R^T R differs from I by up to {gap:.3g} and "
            f"det R = {determinant:.3g} (a rotation has R^T R = I and det R = +1); build it "
            "with rpy_to_matrix, so3_exp or products of rot_x, rot_y, rot_z"
        )
    return matrix


def rot_x(angle: float) -> np.ndarray:
    r"""(3, 3) rotation :math:`R_x(\phi)` about the x axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    r"""(3, 3) rotation :math:`R_y(\theta)` about the y axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    r"""(3, 3) rotation :math:`R_z(\psi)` about the z axis."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(vector: ArrayLike) -> np.ndarray:
    r"""(3, 3) matrix :math:`[v]_\times` with :math:`[v]_\times w = v \times w`."""
    x, y, z = np.asarray(vector, dtype=float).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def transform(
    rotation: ArrayLike | None = None, translation: ArrayLike | None = None
) -> np.ndarray:
    r"""(4, 4) homogeneous transform :math:`\begin{bmatrix} R & t \\ 0 & 1 \end{bmatrix}`."""
    matrix = np.eye(4)
    if rotation is not None:
        matrix[:3, :3] = np.asarray(rotation, dtype=float)
    if translation is not None:
        matrix[:3, 3] = np.asarray(translation, dtype=float).reshape(3)
    return matrix


def rpy_to_matrix(angles: ArrayLike) -> np.ndarray:
    r"""(3, 3) :math:`R = R_z(\psi) R_y(\theta) R_x(\phi)` from :math:`(\phi, \theta, \psi)`."""
    roll, pitch, yaw = np.asarray(angles, dtype=float).reshape(3)
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def rpy(rotation: ArrayLike) -> np.ndarray:
    r"""Roll-pitch-yaw angles (3,) of a rotation matrix, inverse of :func:`rpy_to_matrix`.

    With :math:`R = R_z(\psi) R_y(\theta) R_x(\phi)`:
    :math:`\theta = \operatorname{atan2}(-R_{31}, \sqrt{R_{11}^2 + R_{21}^2}) \in [-\pi/2, \pi/2]`,
    :math:`\psi = \operatorname{atan2}(R_{21}, R_{11})`,
    :math:`\phi = \operatorname{atan2}(R_{32}, R_{33})`. At the singularity
    :math:`\theta = \pm\pi/2` only :math:`\phi \mp \psi` is defined; :math:`\psi = 0` is chosen.
    """
    return _rpy(check_rotation(rotation, "rpy's argument"))


def _rpy(rotation: np.ndarray) -> np.ndarray:
    """:func:`rpy` of a (3, 3) rotation already known to be one (the forward kinematics')."""
    # on Python floats: a control step calls this on one matrix, where numpy's per-call cost
    # is most of the time
    (r00, r01, _), (r10, r11, _), (r20, r21, r22) = rotation.tolist()
    cos_pitch = math.hypot(r00, r10)
    pitch = math.atan2(-r20, cos_pitch)
    if cos_pitch < 1e-10:
        yaw = 0.0
        sign = 1.0 if pitch > 0 else -1.0
        roll = math.atan2(sign * r01, r11)
    else:
        yaw = math.atan2(r10, r00)
        roll = math.atan2(r21, r22)
    return np.array([roll, pitch, yaw])


def rpy_rate_matrix(angles: ArrayLike) -> np.ndarray:
    r"""(3, 3) map :math:`T(\mathrm{rpy})` with :math:`\omega = T\, \dot{\mathrm{rpy}}` (world).

    See the module docstring for the formula; singular where :math:`\cos\theta = 0`.
    """
    _, pitch, yaw = np.asarray(angles, dtype=float).reshape(3)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return np.array([[cy * cp, -sy, 0.0], [sy * cp, cy, 0.0], [-sp, 0.0, 1.0]])


def so3_exp(rotation_vector: ArrayLike) -> np.ndarray:
    r"""Rotation matrix (3, 3) of a rotation vector :math:`\theta u` (3,), Rodrigues' formula.

    :math:`\exp([\theta u]_\times) = I + s_\theta [u]_\times + (1 - c_\theta) [u]_\times^2`.
    """
    vector = np.asarray(rotation_vector, dtype=float).reshape(-1)
    if vector.size != 3:
        raise ValueError(f"so3_exp needs a rotation vector of 3 numbers, got {vector.size}")
    if not np.all(np.isfinite(vector)):
        raise ValueError(f"so3_exp's rotation vector contains NaN or inf: {vector}")
    angle = np.linalg.norm(vector)
    if angle < 1e-12:
        return np.eye(3) + skew(vector)
    axis_skew = skew(vector / angle)
    return np.eye(3) + np.sin(angle) * axis_skew + (1.0 - np.cos(angle)) * axis_skew @ axis_skew


def so3_log(rotation: ArrayLike) -> np.ndarray:
    r"""Rotation vector :math:`\theta u` (3,) with :math:`\exp([\theta u]_\times) = R`.

    The angle is :math:`\theta \in [0, \pi]`.

    :math:`\cos\theta = (\operatorname{tr} R - 1)/2`, and
    :math:`[u]_\times \sin\theta = (R - R^\top)/2`; near :math:`\theta = \pi`, where
    :math:`\sin\theta \to 0`, the axis is taken from the symmetric part instead,
    :math:`u u^\top = \big((R + R^\top)/2 - \cos\theta\, I\big) / (1 - \cos\theta)`.
    """
    return _so3_log(check_rotation(rotation, "so3_log's argument"))


def _so3_log(rotation: np.ndarray) -> np.ndarray:
    """:func:`so3_log` of a (3, 3) rotation already known to be one."""
    # on Python floats, as rpy
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = rotation.tolist()
    cos_angle = min(max((r00 + r11 + r22 - 1.0) / 2.0, -1.0), 1.0)
    angle = math.acos(cos_angle)
    vee = (0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01))
    if angle < 1e-6:
        return np.array(vee)
    if math.pi - angle < 1e-3:
        outer = ((rotation + rotation.T) / 2.0 - cos_angle * np.eye(3)) / (1.0 - cos_angle)
        column = int(np.argmax(np.diag(outer)))
        axis = outer[:, column] / np.sqrt(outer[column, column])
        if np.dot(axis, vee) < 0:
            axis = -axis
        return angle * axis
    scale = angle / math.sin(angle)
    return np.array([scale * vee[0], scale * vee[1], scale * vee[2]])
