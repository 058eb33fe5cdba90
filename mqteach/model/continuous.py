"""The continuous counterpart of a GridWorld, shared by the OMPL planners and the
pymunk drift world.

Metric coordinates (x, y): x = (col + 0.5) * cell_size grows east, y =
(row + 0.5) * cell_size grows south, like rows, so a cell (row, col) of the grid has
its centre at ``world.to_xy((row, col))`` and plots of both line up with
``ax.invert_yaxis()``. Obstacles become axis-aligned rectangles (runs of obstacle
cells merged), unsafe cells become zones carrying their danger level, and the
grid's border is a wall.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..validation import check_nonnegative
from .gridworld import GridWorld
from .rewards import safety_penalty


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle [x0, x1] x [y0, y1] in metres."""

    x0: float
    y0: float
    x1: float
    y1: float

    def distance(self, x, y):
        """Euclidean distance from point(s) (x, y) to the rectangle (0 inside)."""
        dx = np.maximum(np.maximum(self.x0 - x, 0.0), x - self.x1)
        dy = np.maximum(np.maximum(self.y0 - y, 0.0), y - self.y1)
        return np.hypot(dx, dy)


@dataclass(frozen=True)
class Zone:
    """An unsafe region: a rectangle and its danger level (1-9)."""

    rect: Rect
    level: int


@dataclass(frozen=True, eq=False)
class ContinuousWorld:
    """The metric world of a grid (see the module docstring for coordinates).

    Attributes:
        grid: the GridWorld it was made from.
        cell_size: metres per cell.
        width, height: the extent, [0, width] x [0, height].
        obstacles: merged obstacle rectangles.
        zones: one zone per unsafe cell, with its level.
        start, goal: the centres of the start and goal cells.
        goal_radius: how close to ``goal`` counts as arrived (half a cell).
        danger_radius: the reach of the safety penalty, in metres.
    """

    grid: GridWorld
    cell_size: float
    width: float
    height: float
    obstacles: tuple[Rect, ...]
    zones: tuple[Zone, ...]
    start: tuple[float, float]
    goal: tuple[float, float]
    goal_radius: float
    danger_radius: float

    @classmethod
    def from_grid(cls, grid: GridWorld, cell_size: float = 1.0) -> ContinuousWorld:
        if not isinstance(grid, GridWorld):
            raise TypeError(f"grid must be a GridWorld, got {type(grid).__name__}")
        cell_size = check_nonnegative("cell_size", cell_size)
        if cell_size == 0:
            raise ValueError("cell_size must be > 0, got 0.0")
        H, W = grid.shape
        rects = []
        for r0, c0, r1, c1 in _merge_cells(grid.obstacles):
            rects.append(Rect(c0 * cell_size, r0 * cell_size, c1 * cell_size, r1 * cell_size))
        zones = tuple(
            Zone(
                Rect(c * cell_size, r * cell_size, (c + 1) * cell_size, (r + 1) * cell_size),
                int(grid.danger[r, c]),
            )
            for r, c in np.argwhere(grid.danger > 0)
        )
        world = cls(
            grid=grid,
            cell_size=cell_size,
            width=W * cell_size,
            height=H * cell_size,
            obstacles=tuple(rects),
            zones=zones,
            start=(0.0, 0.0),
            goal=(0.0, 0.0),
            goal_radius=0.5 * cell_size,
            danger_radius=grid.danger_radius * cell_size,
        )
        object.__setattr__(world, "start", world.to_xy(grid.start))
        object.__setattr__(world, "goal", world.to_xy(grid.goal))
        return world

    def to_xy(self, cell) -> tuple[float, float]:
        """The centre (x, y) of cell (row, col)."""
        return ((cell[1] + 0.5) * self.cell_size, (cell[0] + 0.5) * self.cell_size)

    def to_cell(self, x: float, y: float) -> tuple[int, int]:
        """The (row, col) containing (x, y), clamped into the grid."""
        if not (np.isfinite(x) and np.isfinite(y)):
            raise ValueError(f"(x, y) must be finite metres, got {(x, y)!r}")
        H, W = self.grid.shape
        r = min(max(int(np.floor(y / self.cell_size)), 0), H - 1)
        c = min(max(int(np.floor(x / self.cell_size)), 0), W - 1)
        return (r, c)

    def clearance(self, x, y):
        """Distance from (x, y) to the nearest obstacle or border wall (0 inside one)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        d = np.minimum(np.minimum(x, self.width - x), np.minimum(y, self.height - y))
        d = np.maximum(d, 0.0)
        for rect in self.obstacles:
            d = np.minimum(d, rect.distance(x, y))
        return d

    def is_free(self, x, y, radius: float = 0.0):
        """Whether a disc of ``radius`` at (x, y) touches no obstacle and stays inside."""
        return self.clearance(x, y) > radius

    def danger(self, x, y):
        """The continuous safety penalty at (x, y): the grid's penalty field of
        :mod:`mqteach.model.rewards`, interpolated bilinearly between cell centres (and held
        constant beyond the outer centres). At every cell centre it equals
        ``grid.penalty`` exactly, so a continuous path is scored on the field the grid
        policies were trained on; between centres it is continuous."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        field = self._penalty_field
        H, W = field.shape
        unknown = np.isnan(x) | np.isnan(y)  # NaN in, NaN out (not an index)
        x, y = np.where(unknown, 0.0, x), np.where(unknown, 0.0, y)
        u = np.clip(x / self.cell_size - 0.5, 0.0, W - 1.0)  # column coordinate of centres
        v = np.clip(y / self.cell_size - 0.5, 0.0, H - 1.0)
        c0 = np.minimum(np.floor(u).astype(int), max(W - 2, 0))
        r0 = np.minimum(np.floor(v).astype(int), max(H - 2, 0))
        c1, r1 = np.minimum(c0 + 1, W - 1), np.minimum(r0 + 1, H - 1)
        fu, fv = u - c0, v - r0
        top = field[r0, c0] * (1 - fu) + field[r0, c1] * fu
        bottom = field[r1, c0] * (1 - fu) + field[r1, c1] * fu
        return np.where(unknown, np.nan, top * (1 - fv) + bottom * fv)

    @cached_property
    def _penalty_field(self) -> np.ndarray:
        # The formula everywhere, obstacles included, so values near walls stay smooth.
        return safety_penalty(self.grid.danger, self.grid.danger_radius)

    def in_zone(self, x, y):
        """The danger level of the zone containing (x, y), 0 outside every zone."""
        r, c = self.to_cell(x, y)
        return int(self.grid.danger[r, c])


def _merge_cells(mask: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Cover True cells with few rectangles (row0, col0, row1, col1), end-exclusive:
    horizontal runs, then runs stacked on identical runs of the rows below."""
    runs = {}
    for r in range(mask.shape[0]):
        c = 0
        while c < mask.shape[1]:
            if mask[r, c]:
                c0 = c
                while c < mask.shape[1] and mask[r, c]:
                    c += 1
                runs[(r, c0, c)] = True
            else:
                c += 1
    rects = []
    used = set()
    for r, c0, c1 in sorted(runs):
        if (r, c0, c1) in used:
            continue
        r1 = r + 1
        while (r1, c0, c1) in runs:
            used.add((r1, c0, c1))
            r1 += 1
        rects.append((r, c0, r1, c1))
    return rects
