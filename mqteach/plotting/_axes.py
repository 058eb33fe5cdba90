"""What every plotting function shares: an Axes or a new unmanaged Figure, the
grid frame (x the column, y the row growing downwards), input checks."""

from __future__ import annotations

import numpy as np

from ..model.gridworld import GridWorld


def _figure_and_axes(ax, figsize=(5.0, 5.0)):
    """(fig, ax): ``ax``'s figure, or a new unmanaged Figure with one Axes."""
    if ax is not None:
        if not hasattr(ax, "figure") or not hasattr(ax, "plot"):
            raise TypeError(f"ax must be a matplotlib Axes or None, got {type(ax).__name__}")
        return ax.figure, ax
    from matplotlib.figure import Figure

    _register_inline_display()
    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


def _register_inline_display() -> None:
    """Make IPython show a bare (unmanaged) Figure as a PNG when it is a cell's
    value; outside IPython, or when a formatter exists already, do nothing."""
    import sys

    if "IPython" not in sys.modules:
        return
    from IPython import get_ipython

    shell = get_ipython()
    if shell is None:
        return
    from matplotlib.figure import Figure

    png = shell.display_formatter.formatters["image/png"]
    try:
        png.lookup_by_type(Figure)
    except KeyError:
        from IPython.core.pylabtools import print_figure

        png.for_type(Figure, lambda fig: print_figure(fig, "png", bbox_inches="tight"))


def _check_grid(grid) -> GridWorld:
    if not isinstance(grid, GridWorld):
        raise TypeError(f"grid must be a GridWorld, got {type(grid).__name__}")
    return grid


def _has_map(ax) -> bool:
    return any(im.get_gid() == "map" for im in ax.images)


def _frame(ax, grid: GridWorld) -> None:
    H, W = grid.shape
    ax.set_xlim(0, W)
    ax.set_ylim(H, 0)
    ax.set_aspect("equal")
    ax.set_xticks(np.arange(0, W + 1, 5 if W > 10 else 1))
    ax.set_yticks(np.arange(0, H + 1, 5 if H > 10 else 1))
    ax.set_xlabel("col")
    ax.set_ylabel("row")
