import matplotlib.pyplot as plt
import numpy as np
import pytest

from lexsdp_teach.figures import FigureCheckError, check_figure, figure_problems


@pytest.fixture(autouse=True)
def _close_all():
    yield
    plt.close("all")


def test_labelled_figure_passes():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="a")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x (m)")
    ax.legend(fontsize=9)
    assert figure_problems(fig) == []
    check_figure(fig)


def test_missing_labels_are_named():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    ax.set_title("path")
    ax.set_xlabel("t (s)")
    problems = figure_problems(fig)
    assert problems == ["axes 0 ('path'): the y axis has no label (quantity and unit)"]
    with pytest.raises(FigureCheckError, match="y axis has no label"):
        check_figure(fig)


def test_shared_axes_inner_panels_need_no_label():
    fig, axes = plt.subplots(2, 1, sharex=True)
    for ax in axes:
        ax.plot([0, 1], [1, 2])
        ax.set_ylabel("q (rad)")
    axes[1].set_xlabel("t (s)")
    assert figure_problems(fig) == []


def test_three_d_needs_z_label():
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    ax.plot([0, 1], [0, 1], [0, 1])
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    assert any("z axis" in p for p in figure_problems(fig))


def test_colorbar_needs_label_and_empty_axes_are_skipped():
    fig, (ax, blank) = plt.subplots(1, 2)
    im = ax.imshow(np.eye(3))
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    cbar = fig.colorbar(im, ax=ax)
    blank.set_title("nothing drawn")
    assert figure_problems(fig) == ["axes 2: the colour bar has no label (quantity and unit)"]
    cbar.set_label("value (1)")
    assert figure_problems(fig) == []


def test_axis_off_is_skipped():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    ax.set_axis_off()
    assert figure_problems(fig) == []


def test_small_legend_font_is_reported():
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="a")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x (m)")
    ax.legend(fontsize=6)
    assert any("font size 6" in p for p in figure_problems(fig))


def _legend_over_tick_labels():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], [0, 1], label="a long legend entry")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x (m)")
    ax.legend(loc="upper right", bbox_to_anchor=(0.6, 0.02), fontsize=10)
    return fig


def test_legend_over_tick_labels_is_reported():
    fig = _legend_over_tick_labels()
    problems = figure_problems(fig)
    assert problems and "lies over" in problems[0]


def test_a_figure_closed_before_its_check_is_still_checked():
    # the inline backend closes every figure it shows, a widget callback's included: the
    # figure keeps a bare canvas that cannot make a renderer
    fig = _legend_over_tick_labels()
    plt.close(fig)
    assert not hasattr(fig.canvas, "get_renderer")
    problems = figure_problems(fig)
    assert problems and "lies over" in problems[0]
