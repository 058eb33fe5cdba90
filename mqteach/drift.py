"""Where a commanded move ends when the current carries the robot.

The drift of the cell being left is added to the commanded move and the two are
applied together as one displacement D = move + drift, clipped at the borders of
the grid (the windy gridworld's rule). The robot travels the straight segment from
its cell centre to the target cell centre. If that segment touches an obstacle
cell (its closed square, so grazing a corner counts), the move is a collision: the
robot stays where it was. With zero drift this is exactly the no-corner-cutting
rule: a diagonal move collides when either orthogonal neighbour is an obstacle.
"""

from __future__ import annotations

from fractions import Fraction
from functools import cache

import numpy as np


@cache
def swept_offsets(dr: int, dc: int) -> tuple[tuple[int, int], ...]:
    """Cells (relative to the start cell, excluding it) whose closed square the
    segment from (0, 0) to (dr, dc) touches. Exact (rational arithmetic)."""
    cells = []
    for i in range(min(0, dr) - 1, max(0, dr) + 2):
        for j in range(min(0, dc) - 1, max(0, dc) + 2):
            if (i, j) != (0, 0) and _segment_touches_square(dr, dc, i, j):
                cells.append((i, j))
    return tuple(cells)


def _segment_touches_square(dr: int, dc: int, i: int, j: int) -> bool:
    # Slab method on p(t) = t * (dr, dc), t in [0, 1], against [i +- 1/2] x [j +- 1/2].
    lo, hi = Fraction(0), Fraction(1)
    half = Fraction(1, 2)
    for d, centre in ((dr, i), (dc, j)):
        a, b = centre - half, centre + half
        if d == 0:
            if not a <= 0 <= b:
                return False
            continue
        t1, t2 = Fraction(a) / d, Fraction(b) / d
        lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
        if lo > hi:
            return False
    return True


def land(cell, displacement, obstacles: np.ndarray) -> tuple[tuple[int, int], bool]:
    """The cell entered from ``cell`` under ``displacement`` and whether it collided."""
    H, W = obstacles.shape
    r, c = int(cell[0]), int(cell[1])
    tr = min(max(r + int(displacement[0]), 0), H - 1)
    tc = min(max(c + int(displacement[1]), 0), W - 1)
    for i, j in swept_offsets(tr - r, tc - c):
        if obstacles[r + i, c + j]:
            return (r, c), True
    return (tr, tc), False


def land_many(cells: np.ndarray, displacements: np.ndarray, obstacles: np.ndarray):
    """:func:`land` for many moves at once: (N, 2) cells and displacements ->
    ((N, 2) cells entered, (N,) collided). Same rule, grouped by displacement."""
    H, W = obstacles.shape
    cells = np.asarray(cells, dtype=np.int64)
    target = cells + np.asarray(displacements, dtype=np.int64)
    target[:, 0] = target[:, 0].clip(0, H - 1)
    target[:, 1] = target[:, 1].clip(0, W - 1)
    rel = target - cells
    collided = np.zeros(len(cells), dtype=bool)
    for dr, dc in np.unique(rel, axis=0):
        idx = np.flatnonzero((rel[:, 0] == dr) & (rel[:, 1] == dc))
        for i, j in swept_offsets(int(dr), int(dc)):
            collided[idx] |= obstacles[cells[idx, 0] + i, cells[idx, 1] + j]
    entered = np.where(collided[:, None], cells, target)
    return entered, collided
