"""A policy as arrows, one per cell, with the cells where it is not optimal marked."""

from __future__ import annotations

import numpy as np

from ..model.gridworld import GridWorld
from ..validation import check_actions
from ._axes import _check_grid, _figure_and_axes, _frame, _has_map
from .colors import ARROW_COLOR, ARROW_LENGTH, WRONG_COLOR
from .map import cell_squares, plot_map


def _check_policy(grid: GridWorld, policy) -> np.ndarray:
    return check_actions("policy", policy, grid.n_states, grid.n_actions)


def wrong_states(grid: GridWorld, policy, optimal) -> np.ndarray:
    """(S,) bool: the free non-goal states whose action is not among the optimal ones
    (``optimal`` is the (S, A) tie mask, e.g. ``Solution.optimal_actions``)."""
    grid = _check_grid(grid)
    pol = _check_policy(grid, policy)
    mask = np.asarray(optimal, dtype=bool)
    if mask.shape != (grid.n_states, grid.n_actions):
        raise ValueError(
            f"optimal must be an (S, A) = ({grid.n_states}, {grid.n_actions}) bool mask, "
            f"got shape {mask.shape}"
        )
    wrong = ~mask[np.arange(grid.n_states), pol]
    wrong[grid.state_of[grid.goal]] = False
    return wrong


def policy_arrows(grid: GridWorld, policy) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(states, xy, uv): the free non-goal states, their cell centres (x, y) and the
    arrow (dx, dy) of length ``ARROW_LENGTH`` along each state's move (dcol, drow)."""
    grid = _check_grid(grid)
    pol = _check_policy(grid, policy)
    states = np.flatnonzero(np.arange(grid.n_states) != grid.state_of[grid.goal])
    cells = grid.cells[states]
    move = grid.moves[pol[states]][:, ::-1].astype(float)
    move *= ARROW_LENGTH / np.linalg.norm(move, axis=1, keepdims=True)
    return states, cells[:, ::-1] + 0.5, move


def plot_policy(grid: GridWorld, policy, ax=None, optimal=None):
    """An arrow in every free non-goal cell for the action ``policy`` takes there.

    With ``optimal`` (an (S, A) bool mask of optimal actions), the cells where
    the policy's action is not optimal are outlined and their arrows drawn red;
    the title counts them.
    """
    grid = _check_grid(grid)
    pol = _check_policy(grid, policy)
    fig, ax = _figure_and_axes(ax)
    if not _has_map(ax):
        plot_map(grid, ax=ax, drift=False)
    states, xy, uv = policy_arrows(grid, pol)
    wrong = np.zeros(grid.n_states, bool) if optimal is None else wrong_states(grid, pol, optimal)
    colors = np.where(wrong[states], WRONG_COLOR, ARROW_COLOR)
    ax.quiver(
        xy[:, 0],
        xy[:, 1],
        uv[:, 0],
        uv[:, 1],
        color=list(colors),
        pivot="middle",
        angles="xy",
        scale_units="xy",
        scale=1.0,
        width=0.005,
        headwidth=4,
        gid="policy",
        zorder=3,
    )
    if optimal is not None:
        from matplotlib.collections import PolyCollection

        ax.add_collection(
            PolyCollection(
                cell_squares(grid, np.flatnonzero(wrong)),
                facecolor="none",
                edgecolor=WRONG_COLOR,
                linewidth=1.2,
                gid="policy-wrong",
                zorder=3.5,
            )
        )
        n_live = len(states)
        ax.set_title(f"{int(wrong.sum())} of {n_live} cells not optimal (red)", fontsize=9)
    _frame(ax, grid)
    return fig
