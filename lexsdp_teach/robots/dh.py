r"""Denavit-Hartenberg chains of revolute joints, in the standard or the modified convention.

A row is :math:`(\theta_{\text{offset}}, d, \alpha, a)` as in the thesis's Table 1, with the joint
angle :math:`\theta = q + \theta_{\text{offset}}`.

* **standard** (distal; Spong, Corke's ``Link``): frame :math:`i` sits at the end of link
  :math:`i`,

  .. math:: {}^{i-1}T_i = R_z(\theta_i)\, T_z(d_i)\, T_x(a_i)\, R_x(\alpha_i),

  and joint :math:`i` turns about :math:`z_{i-1}`.
* **modified** (proximal; Craig): frame :math:`i` sits on joint :math:`i`, and the row's
  :math:`\alpha, a` describe the *previous* link,

  .. math:: {}^{i-1}T_i = R_x(\alpha_{i-1})\, T_x(a_{i-1})\, R_z(\theta_i)\, T_z(d_i),

  so joint :math:`i` turns about :math:`z_i`.

Both are written as :class:`~lexsdp_teach.robots.base.ChainLink` elements
:math:`B\, R_z(q + \theta_{\text{offset}})\, A` (standard: :math:`B = I`,
:math:`A = T_z(d) T_x(a) R_x(\alpha)`; modified: :math:`B = R_x(\alpha) T_x(a)`,
:math:`A = T_z(d)`), so the Jacobians of :class:`~lexsdp_teach.robots.base.Robot` apply.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Sequence
from os import PathLike

import numpy as np
from numpy.typing import ArrayLike

from ..rotations import rot_x, rot_z, transform
from .base import ChainLink, Robot

__all__ = ["CONVENTIONS", "DHChain", "dh_links", "dh_transform", "parse_dh_entry", "read_dh_csv"]

CONVENTIONS = ("standard", "modified")


def _check_convention(convention: str) -> str:
    if convention not in CONVENTIONS:
        raise ValueError(
            f"DH convention must be one of {CONVENTIONS}, got {convention!r}; "
            "use 'standard' (Rz Tz Tx Rx) or 'modified' (Craig: Rx Tx Rz Tz)"
        )
    return convention


def _trans(x: float = 0.0, z: float = 0.0) -> np.ndarray:
    return transform(translation=[x, 0.0, z])


def dh_transform(
    theta: float, d: float, alpha: float, a: float, convention: str = "standard"
) -> np.ndarray:
    r"""(4, 4) transform :math:`{}^{i-1}T_i` of one DH row.

    Parameters
    ----------
    theta, d, alpha, a
        Joint angle (offset included), offset along :math:`z`, twist, length.
    convention
        ``"standard"``: :math:`R_z(\theta) T_z(d) T_x(a) R_x(\alpha)`;
        ``"modified"``: :math:`R_x(\alpha) T_x(a) R_z(\theta) T_z(d)`.
    """
    convention = _check_convention(convention)
    turn = transform(rotation=rot_z(theta))
    twist = transform(rotation=rot_x(alpha))
    if convention == "standard":
        return turn @ _trans(z=d) @ _trans(x=a) @ twist
    return twist @ _trans(x=a) @ turn @ _trans(z=d)


def _check_rows(rows: ArrayLike) -> np.ndarray:
    rows = np.array(rows, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != 4 or rows.shape[0] == 0:
        raise ValueError(
            "DH rows must be an (n, 4) array of (theta_offset, d, alpha, a), "
            f"got shape {rows.shape}"
        )
    if not np.all(np.isfinite(rows)):
        raise ValueError("DH rows contain NaN or inf; give finite (theta_offset, d, alpha, a)")
    return rows


def dh_links(
    rows: ArrayLike, convention: str = "standard", frame_names: Sequence[str] | None = None
) -> list[ChainLink]:
    r"""Chain elements of the revolute DH rows (see the module docstring).

    Parameters
    ----------
    rows : array_like, shape (n, 4)
        :math:`(\theta_{\text{offset}}, d, \alpha, a)` per joint.
    convention : {"standard", "modified"}
    frame_names : sequence of n str, optional
        Names of the frames after each row (default ``"link1"`` ... ``"link<n>"``).
    """
    convention = _check_convention(convention)
    rows = _check_rows(rows)
    if frame_names is None:
        frame_names = [f"link{i + 1}" for i in range(len(rows))]
    if len(frame_names) != len(rows):
        raise ValueError(f"need {len(rows)} frame names, one per DH row, got {len(frame_names)}")
    links = []
    for i, (offset, d, alpha, a) in enumerate(rows):
        twist = transform(rotation=rot_x(alpha))
        if convention == "standard":
            before, after = np.eye(4), _trans(z=d) @ _trans(x=a) @ twist
        else:
            before, after = twist @ _trans(x=a), _trans(z=d)
        links.append(
            ChainLink(
                "revolute",
                before=before,
                after=after,
                offset=offset,
                frame_name=frame_names[i],
                joint_name=f"q{i + 1}",
            )
        )
    return links


class DHChain(Robot):
    r"""A serial arm of revolute joints given by DH rows.

    Frames are ``base``, ``link1``, ..., ``link<n>`` and, with a ``tool``, ``ee``.

    Parameters
    ----------
    rows : array_like, shape (n, 4)
        :math:`(\theta_{\text{offset}}, d, \alpha, a)` per joint; :math:`\theta = q + \theta_{
        \text{offset}}`.
    convention : {"standard", "modified"}
        The DH reading of the rows.
    name : str
        The robot's name.
    base : array_like, shape (4, 4), optional
        World pose of frame 0.
    tool : array_like, shape (4, 4), optional
        Fixed transform from the last DH frame to an extra end-effector frame ``"ee"``; without
        it the last DH frame is the end effector.
    frame_names : sequence of n str, optional
        Names of the DH frames instead of ``link1`` ... ``link<n>``.
    joint_limits, velocity_limits, acceleration_limits
        As in :class:`~lexsdp_teach.robots.base.Robot`.
    """

    def __init__(
        self,
        rows: ArrayLike,
        convention: str = "standard",
        *,
        name: str = "dh_arm",
        base: ArrayLike | None = None,
        tool: ArrayLike | None = None,
        frame_names: Sequence[str] | None = None,
        joint_limits: ArrayLike | None = None,
        velocity_limits: ArrayLike | None = None,
        acceleration_limits: ArrayLike | None = None,
    ) -> None:
        self.rows = _check_rows(rows)
        self.convention = _check_convention(convention)
        chain = dh_links(self.rows, self.convention, frame_names)
        if tool is not None:
            chain.append(ChainLink("fixed", after=tool, frame_name="ee"))
        super().__init__(
            name,
            chain,
            base=base,
            joint_limits=joint_limits,
            velocity_limits=velocity_limits,
            acceleration_limits=acceleration_limits,
        )


# One signed term: [sign] [number [*]] [pi] [/ divisor].
_TERM = re.compile(
    r"([+-]?)(?:(\d+(?:\.\d*)?(?:e[+-]?\d+)?)\*?)?(pi)?(?:/(\d+(?:\.\d*)?))?",
    re.IGNORECASE,
)


def parse_dh_entry(text: str, joint_symbol: str | None = None) -> float:
    r"""Numeric value of a printed DH entry such as ``"q2-pi/2"``, ``"-pi/2"``, ``"0.065"``.

    The joint symbol (e.g. ``"q2"``) is dropped, so a :math:`\theta` entry returns its offset.
    Accepted terms: numbers, ``pi``, ``k*pi``, ``pi/k``, ``k pi/m``, joined by ``+``/``-``.
    """
    body = str(text).strip().replace(" ", "")
    if joint_symbol is not None:
        body = body.replace(joint_symbol, "", 1)
    if body in ("", "+", "-"):
        return 0.0
    value, position = 0.0, 0
    while position < len(body):
        match = _TERM.match(body, position)
        if match is None or match.end() == position or not (match.group(2) or match.group(3)):
            raise ValueError(
                f"cannot read DH entry {text!r}; write numbers and multiples of pi, "
                "e.g. 'q2-pi/2', '0.065', '-pi/2'"
            )
        sign = -1.0 if match.group(1) == "-" else 1.0
        term = float(match.group(2)) if match.group(2) else 1.0
        if match.group(3):
            term *= np.pi
        if match.group(4):
            term /= float(match.group(4))
        value += sign * term
        position = match.end()
    return value


def read_dh_csv(path: str | PathLike) -> np.ndarray:
    r"""Rows :math:`(\theta_{\text{offset}}, d, \alpha, a)` (n, 4) of a DH table stored as CSV.

    The CSV has columns ``joint, theta_rad, d_m, alpha_rad, a_m`` with the entries as printed
    (``theta_rad`` like ``q2-pi/2``), see ``data/table1_dh.csv``.
    """
    rows = []
    with open(path, encoding="utf-8", newline="") as handle:
        for record in csv.DictReader(handle):
            symbol = f"q{int(record['joint'])}"
            rows.append(
                [
                    parse_dh_entry(record["theta_rad"], symbol),
                    parse_dh_entry(record["d_m"]),
                    parse_dh_entry(record["alpha_rad"]),
                    parse_dh_entry(record["a_m"]),
                ]
            )
    return _check_rows(rows)
