r"""Checks that a figure of the course can be read: labelled axes, readable legends.

Every figure a notebook stores passes :func:`check_figure` in the cell that draws it (the
plotting helpers call it themselves), so a reader never meets an axis without its quantity and
unit, a legend in type too small to read, or a legend lying over the tick labels.
"""

from __future__ import annotations

from matplotlib.axes import Axes
from matplotlib.figure import Figure, SubFigure
from matplotlib.legend import Legend

__all__ = ["MIN_LEGEND_FONTSIZE", "FigureCheckError", "check_figure", "figure_problems"]

MIN_LEGEND_FONTSIZE = 8.0


class FigureCheckError(AssertionError):
    """A figure that a reader cannot read as drawn; the message lists every problem."""


def _has_content(ax: Axes) -> bool:
    return bool(ax.lines or ax.collections or ax.images or ax.patches or ax.containers)


def _axes_drawn(ax: Axes) -> bool:
    # 3-D axes keep ``axison`` false and draw their own panes; ``set_axis_off`` clears this flag
    return ax.get_visible() and bool(getattr(ax, "_axis3don", ax.axison))


def _tick_labels_shown(axis) -> bool:
    return any(label.get_visible() and label.get_text() for label in axis.get_ticklabels())


def _name(ax: Axes, index: int) -> str:
    title = ax.get_title() or ax.get_title(loc="left") or ax.get_title(loc="right")
    return f"axes {index}" + (f" ({title!r})" if title else "")


def _axis_problems(ax: Axes, index: int) -> list[str]:
    if not _axes_drawn(ax):
        return []
    name = _name(ax, index)
    if ax.get_label() == "<colorbar>":
        label = ax.get_ylabel() or ax.get_xlabel()
        return [] if label else [f"{name}: the colour bar has no label (quantity and unit)"]
    if not _has_content(ax):
        return []
    problems = []
    axes_of = {"x": ax.xaxis, "y": ax.yaxis}
    if hasattr(ax, "zaxis"):
        axes_of["z"] = ax.zaxis
    for letter, axis in axes_of.items():
        if axis.get_label_text():
            continue
        # an inner panel of shared axes hides its tick labels and leaves the label to its neighbour
        if letter != "z" and not _tick_labels_shown(axis):
            continue
        problems.append(f"{name}: the {letter} axis has no label (quantity and unit)")
    return problems


def _legends(fig: Figure) -> list[tuple[str, Legend]]:
    found = [(f"figure legend {i}", leg) for i, leg in enumerate(fig.legends)]
    for i, ax in enumerate(fig.axes):
        leg = ax.get_legend()
        if leg is not None and leg.get_visible():
            found.append((f"the legend of {_name(ax, i)}", leg))
    return found


def figure_problems(fig: Figure | SubFigure) -> list[str]:
    r"""List what makes ``fig`` hard to read; an empty list when nothing does.

    Checked: every visible axes that draws something has a label on each axis (x, y, and z in
    3-D) unless its tick labels are hidden because a neighbouring panel shares that axis; every
    colour bar has a label; legend text is at least :data:`MIN_LEGEND_FONTSIZE` points; no legend
    overlaps a tick label or an axis label of any axes of the figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, as it will be shown (its layout is computed once here).

    Returns
    -------
    list of str
        One sentence per problem, naming the axes.
    """
    problems = []
    for i, ax in enumerate(fig.axes):
        problems += _axis_problems(ax, i)
    legends = _legends(fig)
    if not legends:
        return problems
    # no renderer from the canvas: a figure closed meanwhile (the inline backend closes every
    # figure it shows, a widget callback's included) has a canvas that cannot make one
    fig.draw_without_rendering()
    for what, leg in legends:
        sizes = [text.get_fontsize() for text in leg.get_texts()]
        if sizes and min(sizes) < MIN_LEGEND_FONTSIZE:
            problems.append(
                f"{what}: font size {min(sizes):g} pt is below {MIN_LEGEND_FONTSIZE:g} pt"
            )
        box = leg.get_window_extent()
        for j, ax in enumerate(fig.axes):
            if not _axes_drawn(ax):
                continue
            texts = [ax.xaxis.label, ax.yaxis.label]
            texts += [t for t in ax.get_xticklabels() + ax.get_yticklabels() if t.get_text()]
            for text in texts:
                if (
                    text.get_visible()
                    and text.get_text()
                    and box.overlaps(text.get_window_extent())
                ):
                    problems.append(f"{what} lies over {text.get_text()!r} of {_name(ax, j)}")
                    break
    return problems


def check_figure(fig: Figure | SubFigure | None = None) -> None:
    r"""Raise :class:`FigureCheckError` when :func:`figure_problems` finds anything.

    Parameters
    ----------
    fig : matplotlib.figure.Figure, optional
        The figure to check; default: the current pyplot figure.

    Raises
    ------
    FigureCheckError
        With one line per problem and what to do about it.
    """
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.gcf()
    problems = figure_problems(fig)
    if problems:
        raise FigureCheckError(
            "this figure is hard to read:\n  - "
            + "\n  - ".join(problems)
            + "\nlabel every axis with its quantity and unit (ax.set_xlabel('t (s)')), keep "
            "legend text >= 8 pt and place legends clear of the tick labels "
            "(loc=..., bbox_to_anchor=..., fig.tight_layout())"
        )
