"""Pictures of the drifting robot's world: map, paths, policy arrows, values,
learning curves and the Pareto front.

Every function takes an optional matplotlib ``ax`` and returns the Figure it drew
on. Without ``ax`` it makes a new Figure that pyplot does not manage (no global
state, nothing left open): a notebook shows it when it is a cell's last value, a
script saves it with ``fig.savefig(...)``.

Coordinates: the plot's x is the column and y the row, growing downwards (the
y axis is inverted), and the cell (row, col) covers [col, col + 1] x [row, row + 1],
so its centre is (col + 0.5, row + 0.5). That is exactly the metric frame of
:class:`mqteach.continuous.ContinuousWorld` with ``cell_size=1``: metric paths
(OMPL waypoints, drift-world trajectories) overlay the grid without conversion.

Artists carry a ``gid`` naming what they show ("map", "drift", "policy",
"policy-wrong", "path:<label>", "mean:<label>", "band:<label>", "pareto-front",
"pareto-current", ...) so tests and widgets can find them.

Colours: :data:`STRATEGY_COLORS` gives each method one colour everywhere, and
:func:`color_of` resolves a label ("softmax", "softmax run 3", "OMPL RRTstar")
to it.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping

import numpy as np

from ._checks import _show
from .gridworld import GridWorld
from .rewards import OBJECTIVES

STRATEGY_COLORS = {
    "epsilon-greedy": "#1f77b4",  # blue
    "adaptive-epsilon": "#ff7f0e",  # orange
    "softmax": "#2ca02c",  # green
    "roulette": "#d62728",  # red
    "optimal": "#000000",  # black: the exact answer
    "A*": "#9467bd",  # purple
    "OMPL": "#8c564b",  # brown
    "replanning A*": "#e377c2",  # pink
    "learned": "#17becf",  # cyan
}
# Labels that name no strategy get one of these, chosen from the label's checksum
# so that a label keeps its colour across figures and sessions.
_EXTRA_COLORS = ("#bcbd22", "#7f7f7f", "#008080", "#800000", "#000075", "#f032e6", "#808000")
START_COLOR = "#2ca02c"
GOAL_COLOR = "#d4a017"
OBSTACLE_COLOR = "#222222"
WRONG_COLOR = "#d62728"
ARROW_COLOR = "#333333"
ARROW_LENGTH = 0.6  # in cells


def color_of(label: str) -> str:
    """The colour of a method's label: its entry in :data:`STRATEGY_COLORS`, else
    that of the longest strategy name the label starts with (case-insensitive),
    else a fixed colour derived from the label."""
    if label in STRATEGY_COLORS:
        return STRATEGY_COLORS[label]
    low = str(label).lower()
    matches = [k for k in STRATEGY_COLORS if low.startswith(k.lower())]
    if matches:
        return STRATEGY_COLORS[max(matches, key=len)]
    return _EXTRA_COLORS[zlib.crc32(str(label).encode()) % len(_EXTRA_COLORS)]


def colors_for(labels) -> dict[str, str]:
    """:func:`color_of` for several labels at once, kept apart: a label that is not
    itself a strategy name and would share a colour already used in this call gets
    the next free extra colour (in the order given). So "optimal, w = 0" keeps
    black and "optimal, w = 0.5" after it gets its own colour."""
    out: dict[str, str] = {}
    used = set()
    for label in labels:
        color = color_of(label)
        if label not in STRATEGY_COLORS and color in used:
            free = [c for c in _EXTRA_COLORS if c not in used]
            if free:
                start = _EXTRA_COLORS.index(color) if color in _EXTRA_COLORS else 0
                color = min(
                    free, key=lambda c: (_EXTRA_COLORS.index(c) - start) % len(_EXTRA_COLORS)
                )
        out[label] = color
        used.add(color)
    return out


# --------------------------------------------------------------------------- helpers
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


def map_rgba(grid: GridWorld, max_level: int | None = None) -> np.ndarray:
    """(H, W, 4) the map's colours: white water, black obstacles, unsafe cells in
    blues darker with their danger level (the paper's shading)."""
    from matplotlib import colormaps

    grid = _check_grid(grid)
    top = max(int(grid.danger.max()), 3) if max_level is None else int(max_level)
    rgba = np.ones(grid.shape + (4,))
    blues = colormaps["Blues"]
    unsafe = grid.danger > 0
    # Level 1 at a visible pale blue (0.3 of the map), the top level at 0.85.
    rgba[unsafe] = blues(0.3 + 0.55 * (grid.danger[unsafe] - 1) / max(top - 1, 1))
    rgba[grid.obstacles] = (0.133, 0.133, 0.133, 1.0)
    return rgba


def plot_map(grid: GridWorld, ax=None, drift: bool = True, labels: bool = True):
    """The map: obstacles (black), unsafe cells shaded by danger level (blues),
    the current as arrows scaled by its probability, start S and goal G."""
    grid = _check_grid(grid)
    fig, ax = _figure_and_axes(ax)
    H, W = grid.shape
    ax.imshow(map_rgba(grid), extent=(0, W, H, 0), interpolation="nearest", gid="map", zorder=0)
    # Faint cell borders.
    ax.hlines(np.arange(H + 1), 0, W, colors="#dddddd", linewidth=0.4, zorder=0.5)
    ax.vlines(np.arange(W + 1), 0, H, colors="#dddddd", linewidth=0.4, zorder=0.5)
    if drift:
        strength = np.linalg.norm(grid.drift, axis=2) * grid.drift_prob
        rows, cols = np.nonzero((strength > 0) & ~grid.obstacles)
        if len(rows):
            d = grid.drift[rows, cols].astype(float)
            # The arrow shows the expected displacement (drift * probability), drawn
            # in data units along (dcol, drow): with the inverted y axis, up is up.
            p = grid.drift_prob[rows, cols]
            ax.quiver(
                cols + 0.5,
                rows + 0.5,
                d[:, 1] * p,
                d[:, 0] * p,
                angles="xy",
                scale_units="xy",
                scale=1.0 / 1.2,
                color="#4a90c2",
                alpha=0.6,
                width=0.004,
                gid="drift",
                zorder=1,
            )
    for cell, text, color in ((grid.start, "S", START_COLOR), (grid.goal, "G", GOAL_COLOR)):
        ax.add_patch(_cell_square(cell, facecolor=color, alpha=0.85, gid=f"cell:{text}"))
    if labels:
        _label_start_goal(ax, grid, zorder=6)
    _frame(ax, grid)
    return fig


def cell_squares(grid: GridWorld, states) -> np.ndarray:
    """(n, 4, 2) the corners (x, y) of the cells of ``states``, for a PolyCollection."""
    cells = grid.cells[np.asarray(states, dtype=np.int64)]
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    return cells[:, None, ::-1] + corners[None]


def _label_start_goal(ax, grid: GridWorld, **kwargs) -> None:
    """White S and G at the centres of the start and goal cells."""
    for cell, text in ((grid.start, "S"), (grid.goal, "G")):
        ax.text(
            cell[1] + 0.5, cell[0] + 0.5, text, ha="center", va="center", fontsize=8,
            fontweight="bold", color="white", **kwargs,
        )  # fmt: skip


def _cell_square(cell, **kwargs):
    from matplotlib.patches import Rectangle

    kwargs.setdefault("zorder", 5)
    return Rectangle((cell[1], cell[0]), 1.0, 1.0, **kwargs)


def path_xy(grid: GridWorld, path, cell_size: float = 1.0) -> np.ndarray:
    """A path as (n, 2) plot coordinates (x, y) = (col + 0.5, row + 0.5).

    ``path`` may be: (n,) state indices (ints); (n, 2) cells (row, col) (ints);
    (n, 2) metric (x, y) points (floats, in ContinuousWorld coordinates with
    ``cell_size`` metres per cell); or a plan with ``waypoints`` (metric) or
    ``cells`` (the baselines' Plan).
    """
    if hasattr(path, "waypoints") or hasattr(path, "cells"):
        waypoints = getattr(path, "waypoints", None)
        if waypoints is not None and len(waypoints):
            path = np.asarray(waypoints, dtype=float)
        else:
            cells = getattr(path, "cells", None)
            path = np.empty((0, 2), dtype=np.int64) if cells is None else np.asarray(cells)
    arr = np.asarray(path)
    if arr.size == 0:
        return np.empty((0, 2))
    if arr.ndim == 1:
        if not np.issubdtype(arr.dtype, np.integer):
            raise ValueError(f"a path of shape (n,) must hold state indices, got {arr.dtype}")
        if arr.min() < 0 or arr.max() >= grid.n_states:
            raise ValueError(
                f"path states must be in [0, {grid.n_states}), got {_show(arr.tolist())}"
            )
        cells = grid.cells[arr]
        return np.column_stack([cells[:, 1] + 0.5, cells[:, 0] + 0.5]).astype(float)
    if arr.ndim == 2 and arr.shape[1] == 2:
        if np.issubdtype(arr.dtype, np.integer):
            return np.column_stack([arr[:, 1] + 0.5, arr[:, 0] + 0.5]).astype(float)
        if np.issubdtype(arr.dtype, np.floating):
            return arr.astype(float) / float(cell_size)
    raise ValueError(
        "a path must be (n,) states, (n, 2) integer cells (row, col) or (n, 2) float metric "
        f"points (x, y); got shape {arr.shape} dtype {arr.dtype}"
    )


def path_shift(i: int, n: int) -> float:
    """The small diagonal offset of the i-th of n overlaid paths (so each stays visible)."""
    return 0.12 * (i - (n - 1) / 2) / max(n - 1, 1) if n > 1 else 0.0


def plot_paths(grid: GridWorld, paths: Mapping, ax=None, cell_size: float = 1.0):
    """Paths of several methods over the map, one colour each, with a legend.

    ``paths`` maps a label to a path in any form :func:`path_xy` reads. The map is
    drawn underneath unless ``ax`` already shows it. A plan that did not solve
    (``solved`` False) or an empty path is listed in the legend as "no path".
    """
    grid = _check_grid(grid)
    if not isinstance(paths, Mapping):
        raise TypeError(f"paths must be a dict mapping labels to paths, got {type(paths).__name__}")
    fig, ax = _figure_and_axes(ax)
    if not _has_map(ax):
        plot_map(grid, ax=ax)
    n = max(len(paths), 1)
    colors = colors_for(paths)
    for i, (label, path) in enumerate(paths.items()):
        color = colors[label]
        xy = path_xy(grid, path, cell_size) if getattr(path, "solved", True) else np.empty((0, 2))
        if len(xy) == 0:
            reason = getattr(path, "reason", "")
            ax.plot([], [], color=color, linestyle=":", label=f"{label}: no path {reason}".strip())
            continue
        shift = path_shift(i, n)
        (line,) = ax.plot(
            xy[:, 0] + shift,
            xy[:, 1] + shift,
            color=color,
            linewidth=2.0,
            alpha=0.9,
            label=f"{label} ({len(xy) - 1} steps)",
            gid=f"path:{label}",
            zorder=4,
        )
        ax.plot(xy[-1, 0] + shift, xy[-1, 1] + shift, "o", color=color, markersize=4, zorder=4)
    if paths:
        ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    return fig


def _check_policy(grid: GridWorld, policy) -> np.ndarray:
    pol = np.asarray(policy)
    if pol.shape != (grid.n_states,) or not np.issubdtype(pol.dtype, np.integer):
        raise ValueError(
            f"policy must be an (S,) = ({grid.n_states},) integer array of actions, "
            f"got shape {pol.shape} dtype {pol.dtype}"
        )
    if pol.min() < 0 or pol.max() >= grid.n_actions:
        raise ValueError(
            f"policy actions must be in [0, {grid.n_actions}), got {_show(np.unique(pol).tolist())}"
        )
    return pol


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


def values_image(grid: GridWorld, values) -> np.ndarray:
    """(H, W) the per-state ``values`` laid out on the grid, NaN on obstacles."""
    grid = _check_grid(grid)
    v = np.asarray(values, dtype=float)
    if v.shape != (grid.n_states,):
        raise ValueError(f"values must have shape (S,) = ({grid.n_states},), got {v.shape}")
    img = np.full(grid.shape, np.nan)
    img[tuple(grid.cells.T)] = v
    return img


def plot_values(grid: GridWorld, values, ax=None, label: str = "value", cmap: str = "viridis"):
    """A heatmap of per-state ``values`` (S,) with a colour bar; obstacles grey.

    ``values`` of shape (S, m) draws one panel per objective (``ax`` then must be
    None or a sequence of m Axes), labelled with :data:`mqteach.OBJECTIVES`.
    """
    grid = _check_grid(grid)
    v = np.asarray(values, dtype=float)
    if v.ndim == 2 and v.shape[0] == grid.n_states:
        m = v.shape[1]
        if ax is None:
            from matplotlib.figure import Figure

            _register_inline_display()
            fig = Figure(figsize=(4.5 * m, 4.0), layout="constrained")
            axes = fig.subplots(1, m, squeeze=False)[0]
        else:
            axes = list(ax)
            if len(axes) != m:
                raise ValueError(f"ax must hold {m} Axes for {m} objectives, got {len(axes)}")
            fig = axes[0].figure
        names = OBJECTIVES if m == len(OBJECTIVES) else [f"objective {k}" for k in range(m)]
        for k in range(m):
            plot_values(grid, v[:, k], ax=axes[k], label=f"{label}: {names[k]}", cmap=cmap)
        return fig
    fig, ax = _figure_and_axes(ax)
    img = values_image(grid, v)
    from matplotlib import colormaps

    cm = colormaps[cmap].with_extremes(bad="#888888")
    H, W = grid.shape
    im = ax.imshow(img, extent=(0, W, H, 0), interpolation="nearest", cmap=cm, gid="values")
    fig.colorbar(im, ax=ax, shrink=0.8, label=label)
    _label_start_goal(ax, grid)
    _frame(ax, grid)
    return fig


def curve_band(runs, band: str = "std") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, low, high) over runs of a (runs, episodes) array.

    ``band="std"``: mean +- one standard deviation (population, ddof=0);
    ``band="iqr"``: the 25th and 75th percentiles. One run gives a zero-width band.
    """
    arr = np.asarray(runs, dtype=float)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise ValueError(f"a learning curve must be (runs, episodes), got shape {arr.shape}")
    mean = arr.mean(axis=0)
    if band == "std":
        sd = arr.std(axis=0)
        return mean, mean - sd, mean + sd
    if band == "iqr":
        lo, hi = np.percentile(arr, [25, 75], axis=0)
        return mean, lo, hi
    raise ValueError(f"band must be 'std' or 'iqr', got {band!r}")


def plot_learning_curves(
    curves: Mapping,
    ax=None,
    last: int | None = None,
    optimal: float | None = None,
    band: str = "std",
    ylabel: str = "steps per episode",
):
    """Learning curves: for each label, the mean over runs of a (runs, episodes)
    array (a single (episodes,) run is allowed) with a shaded band (see
    :func:`curve_band`). ``last=200`` shows only the last 200 episodes (so the
    y axis fits them); ``optimal`` draws a dashed reference line (e.g. the
    optimal episode length; not drawn if infinite)."""
    if not isinstance(curves, Mapping):
        raise TypeError(
            f"curves must be a dict mapping labels to (runs, episodes) arrays, "
            f"got {type(curves).__name__}"
        )
    if last is not None and (
        isinstance(last, bool) or not isinstance(last, (int, np.integer)) or last < 1
    ):
        raise ValueError(f"last must be a positive number of episodes or None, got {last!r}")
    fig, ax = _figure_and_axes(ax, figsize=(6.0, 3.5))
    colors = colors_for(curves)
    for label, runs in curves.items():
        mean, lo, hi = curve_band(runs, band)
        episodes = np.arange(1, len(mean) + 1)
        if last is not None:
            keep = slice(max(len(mean) - last, 0), None)
            episodes, mean, lo, hi = episodes[keep], mean[keep], lo[keep], hi[keep]
        color = colors[label]
        n_runs = 1 if np.ndim(runs) == 1 else len(runs)
        ax.fill_between(episodes, lo, hi, color=color, alpha=0.2, linewidth=0, gid=f"band:{label}")
        ax.plot(
            episodes,
            mean,
            color=color,
            linewidth=1.2,
            label=f"{label} ({n_runs} run{'s' if n_runs != 1 else ''})",
            gid=f"mean:{label}",
        )
    if optimal is not None and np.isfinite(optimal):  # inf: the optimum never arrives
        ax.axhline(
            float(optimal),
            color=STRATEGY_COLORS["optimal"],
            linestyle="--",
            linewidth=1.0,
            label=f"optimal ({float(optimal):.3g})",
            gid="optimal",
        )
    ax.set_xlabel("episode")
    ax.set_ylabel(ylabel)
    if last is not None:
        ax.set_title(f"last {last} episodes", fontsize=9)
    if curves or optimal is not None:
        ax.legend(fontsize=7)
    return fig


def pareto_xlim(values) -> tuple[float, float]:
    """The x range that shows every point of a front with a 10 % margin."""
    x0, x1 = float(np.min(values[:, 0])), float(np.max(values[:, 0]))
    span = max(x1 - x0, 1e-9)
    return x0 - 0.1 * span, x1 + 0.1 * span


def pareto_isoline(values, weights, xlim=None) -> tuple[np.ndarray, np.ndarray]:
    """(xs, ys) of the line ``w . x = max_v w . v`` across ``xlim`` (default
    :func:`pareto_xlim`): the trade-offs the weighting values as much as its best
    point (a vertical line if w_1 = 0)."""
    w = np.asarray(weights, dtype=float) / np.sum(weights)
    best = float(np.max(values @ w))
    xs = np.array(pareto_xlim(values) if xlim is None else xlim, dtype=float)
    if w[1] > 1e-12:
        return xs, (best - w[0] * xs) / w[1]
    lo, hi = float(np.min(values[:, 1])), float(np.max(values[:, 1]))
    pad = max(hi - lo, 1.0)
    return np.full(2, best / w[0]), np.array([lo - pad, hi + pad])


def plot_pareto_front(
    front,
    ax=None,
    weights=None,
    points: Mapping | None = None,
    objectives=OBJECTIVES,
):
    """The Pareto front (convex coverage set) at the start: ``front.values`` as
    points joined in order, x = objective 0, y = objective 1.

    ``weights`` marks the point optimal for them and the line of equal
    synthetic objective ``w . v`` through it; ``points`` maps labels to more
    (2,) value vectors to show beside the front (e.g. a learned policy's value
    from :func:`mqteach.policy_evaluation`), coloured by :func:`color_of`.
    """
    values = np.asarray(getattr(front, "values", front), dtype=float)
    if values.ndim != 2 or values.shape[1] != 2 or len(values) == 0:
        raise ValueError(
            f"plot_pareto_front draws two objectives: front.values must be (n, 2) with n >= 1, "
            f"got shape {values.shape}"
        )
    points = dict(points or {})
    for label, vec in points.items():
        points[label] = vec = np.asarray(vec, dtype=float)
        if vec.shape != (2,):
            raise ValueError(f"points[{label!r}] must be a (2,) value vector, got {vec.shape}")
    fig, ax = _figure_and_axes(ax, figsize=(5.0, 4.0))
    black = STRATEGY_COLORS["optimal"]
    ax.plot(values[:, 0], values[:, 1], "-", color=black, linewidth=0.8, alpha=0.5)
    ax.scatter(
        values[:, 0],
        values[:, 1],
        s=22,
        color=black,
        zorder=3,
        gid="pareto-front",
        label=f"Pareto front ({len(values)} policies)",
    )
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        if w.shape != (2,) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise ValueError(f"weights must be two numbers >= 0, not both 0, got {_show(weights)}")
        w = w / w.sum()
        best = int(np.argmax(values @ w))
        v = values[best]
        ax.scatter(
            [v[0]],
            [v[1]],
            s=110,
            facecolor="none",
            edgecolor=WRONG_COLOR,
            linewidth=2,
            zorder=4,
            gid="pareto-current",
            label=f"optimal for w = ({w[0]:.2f}, {w[1]:.2f})",
        )
        shown = np.vstack([values, *[p[None] for p in points.values()]])
        xlim = pareto_xlim(shown)
        xs, ys = pareto_isoline(values, w, xlim)
        ax.plot(xs, ys, ":", color=WRONG_COLOR, linewidth=1, gid="pareto-isoline")
        lo, hi = float(shown[:, 1].min()), float(shown[:, 1].max())
        pad = max(hi - lo, 1e-9) * 0.15
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_xlim(*xlim)
    for label, vec in points.items():
        ax.scatter(
            [vec[0]],
            [vec[1]],
            marker="x",
            s=60,
            color=color_of(label),
            zorder=5,
            label=label,
            gid=f"point:{label}",
        )
    ax.set_xlabel(f"{objectives[0]} (expected return)")
    ax.set_ylabel(f"{objectives[1]} (expected return)")
    ax.legend(fontsize=7, loc="lower left")
    return fig
