"""The two objectives of the drifting robot, in the one order used everywhere.

Objective 0, ``"path"``: minus the length of the commanded move (1 straight, sqrt 2
diagonal). The robot pays for its own thrust, not for being carried by the current.

Objective 1, ``"safety"``: minus the safety penalty of the cell entered, minus
``collision_penalty`` when the move collides. The safety penalty of a cell c is

    penalty(c) = max over unsafe cells u of  level(u) * max(0, 1 - d(c, u) / (radius + 1))

with d the Euclidean distance between cell centres (in cells) and level the danger
level 1-9 of the ASCII map. An unsafe cell itself costs its level; the penalty
falls off linearly and vanishes at distance ``radius + 1``; ``radius = 0`` charges
only for entering unsafe cells.
"""

from __future__ import annotations

import numpy as np

from ._checks import check_nonnegative

OBJECTIVES = ("path", "safety")


def safety_penalty(danger: np.ndarray, radius: float) -> np.ndarray:
    """The (H, W) safety penalty of entering each cell, from the (H, W) danger levels."""
    radius = check_nonnegative("danger_radius", radius)
    danger = np.asarray(danger, dtype=float)
    penalty = np.zeros_like(danger)
    rows, cols = np.indices(danger.shape)
    for r, c in np.argwhere(danger > 0):
        d = np.hypot(rows - r, cols - c)
        penalty = np.maximum(penalty, danger[r, c] * np.clip(1.0 - d / (radius + 1.0), 0.0, None))
    return penalty
