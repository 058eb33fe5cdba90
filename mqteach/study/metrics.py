"""How a learned policy compares with the exact optimum, cell by cell: agreement,
agreement by distance from the optimal path, and how much of the map training visited.

The reference answers come from dynamic programming (``Solution.optimal_actions``,
the near-tie mask of every optimal action); a learned policy is "right" in a cell
when every greedy action it has there (ties included) is an optimal one.
"""

from __future__ import annotations

import numbers

import numpy as np

from ..model.gridworld import GridWorld
from ..validation import _show, check_mask

NEAR_FAR_BINS = ((0, 1), (4, np.inf))  # "near the path": within 1 cell; "far": 4 or more
_PATH_BLOCK = 32  # path cells per step of distance_to_path (memory: S x 32 x 2 floats)


def policy_agreement(greedy_actions, optimal_actions, cells) -> float:
    """Share of ``cells`` (S,) bool where every greedy action is an optimal one.

    ``greedy_actions`` (S, A) bool (e.g. ``TrainResult.greedy_actions()``, ties
    included) or an (S,) integer policy; ``optimal_actions`` (S, A) bool (e.g.
    ``Solution.optimal_actions``).
    """
    optimal_actions = _check_optimal(optimal_actions)
    ok = _agrees(_action_mask(greedy_actions, optimal_actions.shape), optimal_actions)
    cells = _check_cells(cells, optimal_actions.shape[0])
    return float(ok[cells].mean())


def distance_to_path(grid: GridWorld, path, metric: str = "chebyshev") -> np.ndarray:
    """(S,) the distance in cells from every state's cell to the nearest cell of ``path``.

    ``path``: (n,) states (as :func:`mqteach.exact.paths.most_likely_path` returns) or (n, 2)
    (row, col) cells. ``metric``: ``"chebyshev"`` (king's moves, the 8-move grid's
    distance ignoring obstacles: max(|drow|, |dcol|)) or ``"euclidean"``.
    """
    if not isinstance(grid, GridWorld):
        raise TypeError(
            "grid must be a GridWorld (distances need cell coordinates; an MOMDP has none), "
            f"got {type(grid).__name__}"
        )
    path = np.asarray(path)
    if path.ndim == 1 and np.issubdtype(path.dtype, np.integer):
        if path.size and (path.min() < 0 or path.max() >= grid.n_states):
            raise ValueError(f"path states must be in [0, {grid.n_states}), got {_show(path)}")
        on_path = grid.cells[path]
    elif path.ndim == 2 and path.shape[1] == 2:
        on_path = path.astype(float)
    else:
        raise ValueError(f"path must be (n,) states or (n, 2) cells, got shape {path.shape}")
    if len(on_path) == 0:
        raise ValueError("path must hold at least one cell, got an empty path")
    if not np.all(np.isfinite(on_path)):
        raise ValueError(f"path cells must be finite (row, col), got {_show(path)}")
    if metric not in ("chebyshev", "euclidean"):
        raise ValueError(f"metric must be 'chebyshev' or 'euclidean', got {_show(metric)}")
    cells = grid.cells.astype(float)
    best = np.full(len(cells), np.inf)
    # A block of path cells at a time: (S, block, 2) stays small on any map (the whole
    # (S, n, 2) array would be 400 MB for a 200 x 200 map's path).
    for i in range(0, len(on_path), _PATH_BLOCK):
        diff = np.abs(cells[:, None, :] - on_path[None, i : i + _PATH_BLOCK, :])
        if metric == "chebyshev":
            d = diff.max(axis=2)
        else:
            d = np.hypot(diff[..., 0], diff[..., 1])
        np.minimum(best, d.min(axis=1), out=best)
    return best


def agreement_by_distance(
    grid: GridWorld,
    greedy_actions,
    optimal_actions,
    path,
    bins=NEAR_FAR_BINS,
    cells=None,
    metric: str = "chebyshev",
) -> np.ndarray:
    """The share of cells where the policy is right, by distance from a path.

    For each bin ``(lo, hi)`` (distances in cells, both ends included), the share of
    the ``cells`` at distance ``lo <= d <= hi`` from ``path`` (:func:`distance_to_path`)
    where every greedy action is an optimal one (:func:`policy_agreement`).

    Args:
        grid: the GridWorld (its cell coordinates give the distances).
        greedy_actions: (S, A) bool action masks, or (S,) integer actions; any leading
            axes (e.g. runs: (runs, S, A)) are kept in the result.
        optimal_actions: (S, A) bool, e.g. ``value_iteration(...).optimal_actions``.
        path: (n,) states or (n, 2) cells, e.g. the most likely path of the optimal policy.
        bins: a sequence of (lo, hi) distance intervals; the default
            :data:`NEAR_FAR_BINS` is "within 1 cell" and "4 cells or more".
        cells: (S,) bool, the cells counted (default: reachable from the start and not
            terminal, as ``ExperimentResult.cells``).
        metric: ``"chebyshev"`` (default) or ``"euclidean"``.

    Returns:
        (..., len(bins)) shares in [0, 1]; NaN for a bin that holds no counted cell.
    """
    dist = distance_to_path(grid, path, metric)
    optimal_actions = _check_optimal(optimal_actions, (grid.n_states, grid.n_actions))
    ok = _agrees(_action_mask(greedy_actions, optimal_actions.shape), optimal_actions)
    if cells is None:
        cells = grid.reachable.copy()
        cells[grid.state_of[grid.goal]] = False  # the terminal state
    cells = _check_cells(cells, grid.n_states)
    try:
        edges = [(float(lo), float(hi)) for lo, hi in bins]
    except (TypeError, ValueError):
        raise ValueError(
            f"bins must be a sequence of (lo, hi) distances, got {_show(bins)}"
        ) from None
    if not edges or any(not lo <= hi for lo, hi in edges):
        raise ValueError(
            f"bins must be a non-empty sequence of (lo, hi) with lo <= hi, got {edges}"
        )
    out = np.full(ok.shape[:-1] + (len(edges),), np.nan)
    for i, (lo, hi) in enumerate(edges):
        zone = cells & (dist >= lo) & (dist <= hi)
        if zone.any():
            out[..., i] = ok[..., zone].mean(axis=-1)
    return out


def visit_coverage(visits, cells, at_least: int = 1):
    """The share of ``cells`` that training visited at least ``at_least`` times.

    "Explores more" measured by the states reached rather than by episode length.

    Args:
        visits: (S,) visit counts per state (``TrainResult.visits`` of a run trained
            with ``record_visits=True``), or (..., S) for several runs.
        cells: (S,) bool, the cells counted, e.g. the reachable non-terminal ones
            (``ExperimentResult.cells``, ``grid.reachable``).
        at_least: the visits a cell needs to count as covered (an integer >= 1).

    Returns:
        a float in [0, 1], or an array of the leading shape of ``visits``.
    """
    v = np.asarray(visits)
    if v.ndim == 0 or not (
        np.issubdtype(v.dtype, np.integer) or np.issubdtype(v.dtype, np.floating)
    ):
        raise ValueError(f"visits must be an (S,) or (..., S) array of counts, got {_show(visits)}")
    if np.any(v < 0) or not np.all(np.isfinite(v)):
        raise ValueError("visits must be finite counts >= 0")
    cells = _check_cells(cells, v.shape[-1])
    if isinstance(at_least, bool) or not isinstance(at_least, numbers.Integral) or at_least < 1:
        raise ValueError(f"at_least must be an integer >= 1, got {_show(at_least)}")
    share = (v[..., cells] >= at_least).mean(axis=-1)
    return float(share) if np.ndim(share) == 0 else share


def _check_optimal(optimal_actions, shape=None) -> np.ndarray:
    """The (S, A) bool mask of optimal actions (``Solution.optimal_actions``)."""
    mask = np.asarray(optimal_actions)
    if mask.dtype != bool or mask.ndim != 2 or (shape is not None and mask.shape != shape):
        want = "(S, A)" if shape is None else f"(S, A) = {shape}"
        raise ValueError(
            f"optimal_actions must be an {want} bool mask, got {mask.dtype} of shape {mask.shape}"
        )
    return mask


def _check_cells(cells, n_states: int) -> np.ndarray:
    """The cells counted: an (S,) bool mask holding at least one cell."""
    cells = check_mask("cells", cells, n_states)
    if not cells.any():
        raise ValueError("cells must count at least one cell, got an all-False mask")
    return cells


def _action_mask(actions, shape) -> np.ndarray:
    """(..., S, A) bool from (..., S, A) bool masks or (..., S) integer actions."""
    S, A = shape
    actions = np.asarray(actions)
    if actions.dtype == bool:
        if actions.shape[-2:] != (S, A):
            raise ValueError(
                f"greedy_actions must be (..., S, A) = (..., {S}, {A}) bool masks, "
                f"got shape {actions.shape}"
            )
        return actions
    if np.issubdtype(actions.dtype, np.integer) and actions.shape[-1:] == (S,):
        if actions.size and (actions.min() < 0 or actions.max() >= A):
            raise ValueError(f"greedy_actions as actions must be in [0, {A}), got {_show(actions)}")
        return np.eye(A, dtype=bool)[actions]
    raise ValueError(
        f"greedy_actions must be (..., {S}, {A}) bool masks or (..., {S}) integer actions, "
        f"got {actions.dtype} of shape {actions.shape}"
    )


def _agrees(greedy: np.ndarray, optimal: np.ndarray) -> np.ndarray:
    """(..., S) bool: no greedy action outside the optimal set."""
    return ~(greedy & ~optimal).any(axis=-1)


__all__ = [
    "NEAR_FAR_BINS",
    "agreement_by_distance",
    "distance_to_path",
    "policy_agreement",
    "visit_coverage",
]
