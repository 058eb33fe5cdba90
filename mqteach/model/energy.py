"""Energy: an example third objective of a grid, beside the paper's path and safety.

Its own module because it reads a :class:`~mqteach.model.gridworld.GridWorld` (the moves,
the current and its probability), while the grid itself is built from the two objectives
of :mod:`mqteach.model.rewards`. Added to a grid's model with
``grid.mdp.with_objective("energy", energy(grid))``.
"""

from __future__ import annotations

import numpy as np

from .gridworld import GridWorld


def energy(grid) -> np.ndarray:
    """An example third objective, (S, A): minus the energy of each commanded move.

    The thrust is the move's length, plus, where the current pushes against the
    move, the part of the current opposing it, paid with the probability that the
    current acts: ``-(|m| + p max(0, -m . d / |m|))`` for move m, drift d and drift
    probability p of the cell left. Zero on the goal (it absorbs).
    """
    if not isinstance(grid, GridWorld):
        raise TypeError(f"grid must be a GridWorld, got {type(grid).__name__}")
    moves = grid.moves.astype(float)  # (A, 2)
    length = np.hypot(moves[:, 0], moves[:, 1])
    cells = grid.cells
    drift = grid.drift[cells[:, 0], cells[:, 1]].astype(float)  # (S, 2)
    p = grid.drift_prob[cells[:, 0], cells[:, 1]]
    against = np.maximum(0.0, -(drift @ moves.T) / length)  # (S, A)
    e = -(length[None, :] + p[:, None] * against)
    e[grid.state_of[grid.goal]] = 0.0
    return e
