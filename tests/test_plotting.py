"""Figures that read a SimResult (plotting.py): what they draw, not only that they run."""

import matplotlib.patches as mpatches
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.animation import FuncAnimation

from lexsdp_teach import plotting
from lexsdp_teach.figures import FigureCheckError, figure_problems


def _labels(ax):
    return [line.get_label() for line in ax.get_lines()]


def test_planar_run_draws_path_obstacle_margin_tip_and_snapshots(planar_runs):
    scenarios, runs = planar_runs
    fig = plotting.plot_planar_run(runs[1], scenarios[1], snapshots=5)
    ax = fig.axes[0]
    circles = [p for p in ax.patches if isinstance(p, mpatches.Circle)]
    info = scenarios[1].info
    assert sorted(c.get_radius() for c in circles) == [info["obstacle_radius"], info["d_min"]]
    assert "path" in _labels(ax) and "end effector" in _labels(ax)
    arms = [line for line in ax.get_lines() if line.get_marker() == "o"]
    assert len(arms) == 5 and len(arms[0].get_xdata()) == scenarios[1].robot.n + 1
    tip = next(line for line in ax.get_lines() if line.get_label() == "end effector")
    assert len(tip.get_xdata()) == len(runs[1].q)
    plt.close(fig)


def test_task_errors_one_line_per_task_and_the_switch_marked(mission):
    scenario, result = mission
    fig = plotting.plot_task_errors(result)
    ax = fig.axes[0]
    with_error = [n for n in result.task_names if "error" in result.values[n]]
    assert set(with_error) <= set(_labels(ax))
    switch = result.events_of("priorities")[0].t
    dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert len(dashed) == 1 and np.allclose(dashed[0].get_xdata(), switch)
    plt.close(fig)


def test_priorities_follow_table_2(mission):
    _, result = mission
    fig = plotting.plot_priorities(result)
    ax = fig.axes[0]
    ee = next(line for line in ax.get_lines() if line.get_label() == "ee_pose")
    assert ee.get_ydata()[0] == 6 and ee.get_ydata()[-1] == 4  # navigation, then manipulation
    assert ax.yaxis_inverted()
    plt.close(fig)


def test_uam_topview_shows_obstacle_inflation_and_switch(mission):
    scenario, result = mission
    fig = plotting.plot_uam_topview(result, scenario)
    ax = fig.axes[0]
    radii = sorted(p.get_radius() for p in ax.patches if isinstance(p, mpatches.Circle))
    assert radii == sorted([scenario.info["obstacle_radius"], scenario.info["d_min"]])
    assert {"platform", "end effector", "target", "switch"} <= set(_labels(ax))
    plt.close(fig)


def test_animation_has_one_frame_per_stride(planar_runs):
    scenarios, runs = planar_runs
    animation = plotting.animate_planar_run(runs[2], scenarios[2], every=60)
    assert len(list(animation.new_frame_seq())) == len(range(0, len(runs[2].q), 60))


def test_animation_frame_holds_the_whole_obstacle_and_path(planar_runs):
    scenarios, runs = planar_runs
    info = scenarios[1].info
    ax = plotting.animate_planar_run(runs[1], scenarios[1], every=60)._fig.axes[0]
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    (cx, cy), outer = info["obstacle_center"], info["d_min"]
    assert x0 <= cx - outer and cx + outer <= x1 and y0 <= cy - outer and cy + outer <= y1
    path = info["path"].points
    assert x0 <= path[:, 0].min() and path[:, 0].max() <= x1
    assert y0 <= path[:, 1].min() and path[:, 1].max() <= y1


def test_helpers_return_figures_a_reader_can_read(mission, planar_runs):
    scenario, result = mission
    scenarios, runs = planar_runs
    figures = [
        plotting.plot_uam_topview(result, scenario),
        plotting.plot_priorities(result),
        plotting.plot_task_errors(result),
        plotting.plot_planar_run(runs[1], scenarios[1]),
    ]
    for fig in figures:
        assert figure_problems(fig) == []
        plt.close(fig)


def test_helpers_on_a_given_axes_leave_the_check_to_the_caller(mission):
    _, result = mission
    fig, ax = plt.subplots()
    assert plotting.plot_priorities(result, ax=ax) is fig  # no check: the caller owns fig
    plt.close(fig)


def test_animation_html_plays_offline(planar_runs):
    scenarios, runs = planar_runs
    animation = plotting.animate_planar_run(runs[2], scenarios[2], every=200)
    html = animation.to_jshtml()
    assert "http" not in html and "font-awesome" not in html and 'class="fa' not in html
    assert html.count("<button") == 9 and "&#x25B6;" in html  # every button keeps a visible face
    assert "<img" in html or "data:image/png" in html


def test_animation_html_checks_the_figure_and_strips_the_cdn():
    fig, ax = plt.subplots()
    (line,) = ax.plot([0, 1], [0, 1])
    animation = FuncAnimation(fig, lambda k: (line,), frames=range(2))
    with pytest.raises(FigureCheckError, match="x axis has no label"):
        plotting.animation_html(animation)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    html = plotting.animation_html(animation)
    assert "http" not in html and "&#x23F8;" in html
    plt.close(fig)


def test_offline_jshtml_removes_only_the_icon_font():
    html = (
        '<link rel="stylesheet"\nhref="https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/css/'
        'font-awesome.min.css">\n<button><i class="fa fa-play fa-flip-horizontal"></i>'
        '</button><button><i class="fa fa-play"></i></button>'
    )
    assert plotting.offline_jshtml(html) == "<button>&#x25C0;</button><button>&#x25B6;</button>"
