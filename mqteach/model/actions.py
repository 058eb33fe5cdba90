"""The robot's moves on the grid.

Coordinates are (row, col) with row 0 at the top, so "up" is ``(-1, 0)``.
The 4-connected moves are the first four of the 8-connected ones, in the order of
Gymnasium's CliffWalking (UP=0, RIGHT=1, DOWN=2, LEFT=3).
"""

from __future__ import annotations

import numbers

import numpy as np

MOVES_8 = (
    (-1, 0),  # 0 up
    (0, 1),  # 1 right
    (1, 0),  # 2 down
    (0, -1),  # 3 left
    (-1, 1),  # 4 up-right
    (1, 1),  # 5 down-right
    (1, -1),  # 6 down-left
    (-1, -1),  # 7 up-left
)
NAMES_8 = ("up", "right", "down", "left", "up-right", "down-right", "down-left", "up-left")
ARROWS_8 = ("↑", "→", "↓", "←", "↗", "↘", "↙", "↖")


def moves(n_actions: int) -> np.ndarray:
    """The (n_actions, 2) array of (drow, dcol) moves for 4- or 8-connected grids."""
    if isinstance(n_actions, bool) or not isinstance(n_actions, numbers.Integral):
        raise TypeError(
            f"actions must be the integer 4 or 8 (4- or 8-connected grid), got {n_actions!r}"
        )
    if n_actions not in (4, 8):
        raise ValueError(f"actions must be 4 or 8 (4- or 8-connected grid), got {n_actions!r}")
    return np.array(MOVES_8[: int(n_actions)], dtype=np.int64)


def move_length(move) -> float:
    """Euclidean length of a commanded move: 1 for a straight move, sqrt 2 for a diagonal."""
    return float(np.hypot(*move))
