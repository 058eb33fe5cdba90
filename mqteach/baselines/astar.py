"""A* on the grid: the static offline planner, on the drift-free model.

Hart, Nilsson and Raphael (1968), "A formal basis for the heuristic determination
of minimum cost paths", IEEE Trans. SSC 4(2).

A static planner ignores the current: it plans on the MDP with zero drift, and
the comparison with a learned policy shows what that costs. Its moves are the
MDP's (:func:`mqteach.model.drift.land` with zero displacement of the current, so a
move whose segment touches an obstacle cell collides and is not an edge: no
corner cutting). The cost of a move a from cell u into cell v is the MDP's own
synthetic objective, negated (weights w normalised to sum to 1):

    c(u, a) = w_path * |a| + w_safety * penalty(v)          (|a| = 1 or sqrt 2)

so a plan's scalarised cost is ``-weights . Plan.cost`` and a plan and a learned
policy are compared in the same units.

Heuristic: h(u) = w_path * d(u, goal), d the octile distance (8 moves)
``max(|dr|, |dc|) + (sqrt 2 - 1) min(|dr|, |dc|)`` or the Manhattan distance
(4 moves) ``|dr| + |dc|``.

*Consistency* (hence admissibility, and A* expands each node once, optimally):
d is the exact shortest-path length on the obstacle-free infinite lattice with
the same moves, so it obeys the triangle inequality d(u, g) <= d(u, v) + d(v, g).
A move a from u lands on v = u + a', where a' is a with components clipped at the
border, so d(u, v) <= d(0, a) = |a| (a single move is a shortest lattice path of
its own displacement). With w_safety * penalty(v) >= 0 (penalties are >= 0):

    h(u) = w_path d(u, g) <= w_path |a| + w_path d(v, g) <= c(u, a) + h(v),

and h(goal) = 0. With w_path = 0 the heuristic is 0 and A* is Dijkstra.

Ties are broken deterministically: the open node with the smallest f = g + h is
expanded first, then the smallest h (deeper first), then the smallest state index
(row-major); a node's parent changes only for a strictly cheaper path (by more
than 1e-12 relative), so among equal-cost paths the first discovered (in that
expansion order, then in action order 0..A-1) is kept. The grid's goal is
absorbing as in the MDP: a path never passes through it.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from ..learn.config import DEFAULT_WEIGHTS
from ..model.actions import move_length
from ..model.drift import land
from ..model.gridworld import GridWorld
from ..validation import check_real, check_weights
from .plan import Plan, grid_path_cost, unsolved

SQRT2_MINUS_1 = math.sqrt(2.0) - 1.0
REL_TOL = 1e-12


def heuristic_distance(cell, goal, n_actions: int) -> float:
    """The octile (8 moves) or Manhattan (4 moves) distance between two cells."""
    dr, dc = abs(int(cell[0]) - int(goal[0])), abs(int(cell[1]) - int(goal[1]))
    if n_actions == 4:
        return float(dr + dc)
    return max(dr, dc) + SQRT2_MINUS_1 * min(dr, dc)


def neighbours(grid: GridWorld, cell) -> list[tuple[int, tuple[int, int], float]]:
    """The drift-free moves out of ``cell``: ``(action, next_cell, move_length)``
    for every action that does not collide and does move (border clipping can turn
    a move into staying put; such self-loops are never on a cheapest path)."""
    out = []
    for a, move in enumerate(grid.moves):
        nxt, collided = land(cell, move, grid.obstacles)
        if not collided and nxt != tuple(cell):
            out.append((a, nxt, move_length(move)))
    return out


def astar(
    grid: GridWorld, weights=DEFAULT_WEIGHTS, start=None, goal=None, cell_size: float = 1.0
) -> Plan:
    """The cheapest drift-free path on ``grid`` from ``start`` to ``goal`` (default:
    the grid's) for the synthetic objective ``weights`` (see the module docstring).

    Returns a :class:`~mqteach.baselines.plan.Plan` with ``cells``, ``actions`` and
    ``waypoints`` (cell centres, ``cell_size`` metres per cell); ``iterations`` is
    the number of nodes expanded. When no drift-free path exists the plan has
    ``solved=False`` and says so. A start or goal on an obstacle is a ValueError.
    """
    # Over 80 lines with its docstring: the search reads best as one loop, top to bottom.
    if not isinstance(grid, GridWorld):
        raise TypeError(f"grid must be a mqteach GridWorld, got {type(grid).__name__}")
    w = check_weights(weights, 2)
    start = grid.start if start is None else grid.check_cell("start", start)
    goal = grid.goal if goal is None else grid.check_cell("goal", goal)
    cell_size = check_real("cell_size", cell_size, 0.0, low_open=True)
    w_path, w_safety = float(w[0]), float(w[1])
    penalty = grid.penalty
    n_actions = grid.n_actions
    W = grid.shape[1]
    t0 = time.perf_counter()

    def h(cell):
        return w_path * heuristic_distance(cell, goal, n_actions)

    g = {start: 0.0}
    parent: dict[tuple[int, int], tuple[tuple[int, int], int]] = {}
    closed = set()
    h0 = h(start)
    # heap entries (f, h, row-major index, cell): the documented tie-breaking order
    open_heap = [(h0, h0, start[0] * W + start[1], start)]
    expanded = 0
    while open_heap:
        _, _, _, u = heapq.heappop(open_heap)
        if u in closed:
            continue
        closed.add(u)
        expanded += 1
        if u == goal:
            break
        if u == grid.goal:
            continue  # absorbing, as in the MDP
        gu = g[u]
        for a, v, length in neighbours(grid, u):
            if v in closed:
                continue
            gv = gu + w_path * length + w_safety * float(penalty[v])
            old = g.get(v)
            if old is None or gv < old - REL_TOL * max(1.0, abs(old)):
                g[v] = gv
                parent[v] = (u, a)
                hv = h(v)
                heapq.heappush(open_heap, (gv + hv, hv, v[0] * W + v[1], v))
    elapsed = time.perf_counter() - t0
    common = dict(objective="weighted", weights=w, seed=None)
    if goal not in closed:
        return unsolved(
            "A*",
            f"no drift-free path from {start} to {goal} (A* plans without the current)",
            elapsed,
            expanded,
            cells=np.zeros((0, 2), dtype=np.int64),
            actions=np.zeros(0, dtype=np.int64),
            **common,
        )
    cells, actions = [goal], []
    while cells[-1] != start:
        u, a = parent[cells[-1]]
        cells.append(u)
        actions.append(a)
    cells = np.array(cells[::-1], dtype=np.int64)
    xy = (cells[:, ::-1] + 0.5) * float(cell_size)
    return Plan(
        planner="A*",
        solved=True,
        reason="optimal on the drift-free model",
        waypoints=xy,
        cells=cells,
        cost=grid_path_cost(grid, cells),
        time=elapsed,
        iterations=expanded,
        actions=np.array(actions[::-1], dtype=np.int64),
        **common,
    )
