r"""Figures that read a :class:`~lexsdp_teach.recording.SimResult`: task errors, priorities, arms.

Every function draws on a given ``ax`` (or makes a new figure) and returns the figure, so a
notebook can keep or restyle it. A function that makes its own figure passes it through
:func:`~lexsdp_teach.figures.check_figure` before returning it; one given an ``ax`` leaves the
check to the caller, who owns the rest of the figure. Priority switches are marked with black
dashed vertical lines, as in the thesis's Figures 14-18. Animations play offline: their HTML
player uses text buttons instead of the icon font matplotlib links from a CDN.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.animation import FuncAnimation
from numpy.typing import ArrayLike

from .figures import check_figure

if TYPE_CHECKING:
    from matplotlib.animation import Animation
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from .recording import SimResult
    from .robots import PlanarArm
    from .scenarios import Scenario

__all__ = [
    "mark_events",
    "plot_task_errors",
    "plot_priorities",
    "draw_planar_arm",
    "plot_planar_run",
    "animate_planar_run",
    "plot_uam_topview",
    "animation_html",
]

# matplotlib's jshtml player: its one network reference and the icons that need it
_ICON_FONT = re.compile(r'<link rel="stylesheet"\s*href="[^"]*font-awesome[^"]*">\s*')
_ICONS = {
    "fa-fast-backward": "&#x23EE;",
    "fa-step-backward": "&#x23F4;&#x23F4;",
    "fa-play fa-flip-horizontal": "&#x25C0;",
    "fa-pause": "&#x23F8;",
    "fa-play": "&#x25B6;",
    "fa-step-forward": "&#x23F5;&#x23F5;",
    "fa-fast-forward": "&#x23ED;",
    "fa-minus": "&minus;",
    "fa-plus": "+",
}


def _axes(ax: Axes | None, **fig_kw: object) -> tuple[Figure, Axes, bool]:
    """The figure and axes to draw on, and whether the figure is ours (then we check it)."""
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(**fig_kw)
        return fig, ax, True
    return ax.figure, ax, False


def _finish(fig: Figure, own: bool) -> Figure:
    if own:
        fig.tight_layout()
        check_figure(fig)
    return fig


def offline_jshtml(html: str) -> str:
    r"""Make matplotlib's ``to_jshtml()`` player work offline.

    The player links the Font Awesome stylesheet from a CDN for its button icons; without a
    network the buttons are blank. This removes the link and writes each icon as a Unicode
    character.

    Parameters
    ----------
    html : str
        The output of :meth:`matplotlib.animation.Animation.to_jshtml`.

    Returns
    -------
    str
        The same player with no ``http`` reference.
    """
    html = _ICON_FONT.sub("", html)
    for icon, text in _ICONS.items():
        html = html.replace(f'<i class="fa {icon}"></i>', text)
    return html


class _OfflineAnimation(FuncAnimation):
    """A FuncAnimation whose HTML player (``to_jshtml``, notebook display) needs no network."""

    def to_jshtml(self, *args: object, **kwargs: object) -> str:
        return offline_jshtml(super().to_jshtml(*args, **kwargs))

    def _repr_html_(self) -> str:
        return self.to_jshtml()


def animation_html(animation: Animation, **jshtml_options: object) -> str:
    r"""The HTML player of an animation, checked and offline.

    The animation's figure goes through :func:`~lexsdp_teach.figures.check_figure` (labels,
    legends) and the player through :func:`offline_jshtml`.

    Parameters
    ----------
    animation : matplotlib.animation.Animation
        E.g. a ``FuncAnimation`` built in a notebook.
    **jshtml_options
        Passed to ``to_jshtml`` (``fps``, ``default_mode``, ...).

    Returns
    -------
    str
        Self-contained HTML (frames embedded as PNG, no network reference); show it with
        ``IPython.display.HTML``.
    """
    check_figure(animation._fig)
    return offline_jshtml(animation.to_jshtml(**jshtml_options))


def mark_events(ax: Axes, result: SimResult, kind: str = "priorities") -> None:
    r"""Draw a black dashed vertical line at every event of ``kind`` (a priority switch).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        A time axis in seconds.
    result : SimResult
    kind : str
        Event kind: ``"priorities"``, ``"stop"``, ``"initial_condition"``.
    """
    for event in result.events_of(kind):
        ax.axvline(event.t, color="k", linestyle="--", linewidth=1)


def plot_task_errors(
    result: SimResult,
    names: Sequence[str] | None = None,
    *,
    key: str = "error",
    ax: Axes | None = None,
) -> Figure:
    r"""Plot the norm of a recorded quantity of each task over time.

    Parameters
    ----------
    result : SimResult
    names : sequence of str, optional
        Tasks to show (default: every task that recorded ``key``).
    key : str
        Info entry: ``"error"`` (:math:`\|e\|` of equality tasks), ``"clearance"``,
        ``"position_error"``, ...
    """
    fig, ax, own = _axes(ax, figsize=(7, 3.5))
    names = [n for n in (names or result.task_names) if key in result.values[n]]
    t = result.t_steps
    for name in names:
        data = np.asarray(result.values[name][key], dtype=float)
        series = np.linalg.norm(data.reshape(len(t), -1), axis=1) if data.ndim > 1 else data
        ax.plot(t, series, label=name)
    mark_events(ax, result)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"|{key}| (task units: m, rad)")
    if names:
        ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return _finish(fig, own)


def plot_priorities(result: SimResult, *, ax: Axes | None = None) -> Figure:
    r"""Step plot of each task's priority over time (1 = highest, drawn on top).

    Parameters
    ----------
    result : SimResult
    ax : matplotlib.axes.Axes, optional
        Where to draw; default a new figure, checked with
        :func:`~lexsdp_teach.figures.check_figure`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax, own = _axes(ax, figsize=(7, 3))
    t = result.t_steps
    for name in result.task_names:
        ax.step(t, result.priorities[name], where="post", label=name)
    ax.invert_yaxis()
    ax.set_xlabel("t (s)")
    ax.set_ylabel("priority level (1 = highest)")
    mark_events(ax, result)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _finish(fig, own)


def draw_planar_arm(
    ax: Axes,
    arm: PlanarArm,
    q: ArrayLike,
    *,
    color: str = "tab:blue",
    alpha: float = 1.0,
    label: str | None = None,
) -> Line2D:
    """Draw a planar arm's links and joints at ``q``; return the line artist."""
    points = arm.joint_positions(q)
    (line,) = ax.plot(
        points[:, 0],
        points[:, 1],
        "-o",
        color=color,
        alpha=alpha,
        markersize=4,
        linewidth=2,
        label=label,
    )
    return line


def _obstacle(
    ax: Axes, center: ArrayLike, radius: float, margin_radius: float, **kw: object
) -> None:
    import matplotlib.patches as mpatches

    ax.add_patch(
        mpatches.Circle(
            center, margin_radius, color="gold", alpha=0.35, label="safety region", **kw
        )
    )
    ax.add_patch(
        mpatches.Circle(center, radius, color="tab:red", alpha=0.6, label="obstacle", **kw)
    )


def plot_planar_run(
    result: SimResult, scenario: Scenario, *, snapshots: int = 8, ax: Axes | None = None
) -> Figure:
    """The 4-link run of Figures 24-25: path, obstacle with its margin, arm snapshots, tip trace.

    ``scenario`` is the :class:`~lexsdp_teach.scenarios.Scenario` the result came from. A new
    figure (no ``ax``) is checked with :func:`~lexsdp_teach.figures.check_figure`.
    """
    fig, ax, own = _axes(ax, figsize=(5, 5))
    info, arm = scenario.info, scenario.robot
    path = info["path"].points
    ax.plot(path[:, 0], path[:, 1], color="tab:green", linewidth=2, label="path")
    _obstacle(ax, info["obstacle_center"], info["obstacle_radius"], info["d_min"])
    tips = np.array([arm.position(q)[:2] for q in result.q])
    ax.plot(tips[:, 0], tips[:, 1], color="k", linewidth=1, label="end effector")
    for i, k in enumerate(np.linspace(0, len(result.q) - 1, snapshots).astype(int)):
        draw_planar_arm(ax, arm, result.q[k], alpha=0.25 + 0.75 * i / max(snapshots - 1, 1))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8, loc="lower left")
    ax.set_title(scenario.name)
    return _finish(fig, own)


def animate_planar_run(
    result: SimResult, scenario: Scenario, *, every: int = 5, interval: int = 50
) -> FuncAnimation:
    """A :class:`matplotlib.animation.FuncAnimation` of the run (call ``.to_jshtml()``).

    Its figure is checked with :func:`~lexsdp_teach.figures.check_figure`, and its HTML player
    works offline (:func:`offline_jshtml`).
    """
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 5))
    info, arm = scenario.info, scenario.robot
    path = info["path"].points
    ax.plot(path[:, 0], path[:, 1], color="tab:green", linewidth=2)
    _obstacle(ax, info["obstacle_center"], info["obstacle_radius"], info["d_min"])
    # the frame holds the arm's reach, the path and the whole obstacle with its margin
    reach = float(np.sum(arm.lengths))
    centre, outer = np.asarray(info["obstacle_center"], dtype=float), float(info["d_min"])
    low = np.minimum.reduce([np.array([-0.2, -0.8]), path.min(axis=0), centre - outer])
    high = np.maximum.reduce([np.array([reach, reach]), path.max(axis=0), centre + outer])
    ax.set_xlim(low[0] - 0.05, high[0] + 0.05)
    ax.set_ylim(low[1] - 0.05, high[1] + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    line = draw_planar_arm(ax, arm, result.q[0])
    label = ax.text(0.02, 0.95, "", transform=ax.transAxes)
    frames = range(0, len(result.q), every)

    def update(k: int) -> tuple:
        points = arm.joint_positions(result.q[k])
        line.set_data(points[:, 0], points[:, 1])
        label.set_text(f"t = {result.t[k]:.1f} s")
        return line, label

    check_figure(fig)
    animation = _OfflineAnimation(fig, update, frames=frames, interval=interval, blit=True)
    plt.close(fig)
    return animation


def plot_uam_topview(result: SimResult, scenario: Scenario, *, ax: Axes | None = None) -> Figure:
    """Top view of the UAM mission (as Figure 14): platform path, obstacle, inflation, target.

    The yellow disc has radius :math:`d_{min} = r_{uam} + r_{obs}`: the platform centre must
    stay outside it. A new figure (no ``ax``) is checked with
    :func:`~lexsdp_teach.figures.check_figure`.
    """
    fig, ax, own = _axes(ax, figsize=(6, 4))
    info = scenario.info
    xy = result.q[:, :2]
    start, goal = xy[0], info["platform_target"][:2]
    ax.plot([start[0], goal[0]], [start[1], goal[1]], ":", color="gray", label="direct path")
    _obstacle(ax, info["obstacle_center"], info["obstacle_radius"], info["d_min"])
    ax.plot(xy[:, 0], xy[:, 1], color="tab:red", label="platform")
    tips = np.array([scenario.robot.position(q)[:2] for q in result.q])
    ax.plot(tips[:, 0], tips[:, 1], color="tab:blue", linewidth=1, label="end effector")
    ax.plot(*info["ee_target"][:2], "k*", markersize=10, label="target")
    for event in result.events_of("priorities"):
        ax.plot(*xy[event.step], "ks", markersize=6, label="switch")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _finish(fig, own)
