"""Deep Sea Treasure: the classic two-objective benchmark with a known Pareto front.

Vamplew, Dazeley, Berry, Issabekov and Dekker (2011), "Empirical evaluation methods
for multiobjective reinforcement learning algorithms", Machine Learning 84: a
submarine starts at the top left of an 11 x 11 sea; ten treasures lie on a
staircase-shaped sea floor, further ones worth more. Each move costs one unit of
time; reaching a treasure ends the episode. The convex treasure values (every
treasure on the convex coverage set) are those of Yang, Sun and Narasimhan (2019),
which MO-Gymnasium uses as its default map (``deep_sea_treasure.py``: ``DEFAULT_MAP``,
``CONVEX_FRONT``); the original values give a concave front.

Objective order (said once, kept everywhere): 0 the treasure value, 1 the time
(-1 per move). Actions in MO-Gymnasium's order: 0 up, 1 down, 2 left, 3 right;
a move into the sea floor or off the map leaves the submarine where it is.
"""

from __future__ import annotations

import numpy as np

from ...validation import check_gamma
from ..momdp import MOMDP

DST_SIZE = 11
DST_TREASURE_ROWS = (1, 2, 3, 4, 4, 4, 7, 7, 9, 10)  # row of the treasure in columns 0-9
# Yang et al. (2019), MO-Gymnasium's DEFAULT_MAP: every treasure on the convex front.
DST_CONVEX_TREASURES = (0.7, 8.2, 11.5, 14.0, 15.1, 16.1, 19.6, 20.3, 22.4, 23.7)
# Vamplew et al. (2011), MO-Gymnasium's CONCAVE_MAP: a Pareto front with concave parts.
DST_ORIGINAL_TREASURES = (1.0, 2.0, 3.0, 5.0, 8.0, 16.0, 24.0, 50.0, 74.0, 124.0)
DST_STEPS = (1, 3, 5, 7, 8, 9, 13, 14, 17, 19)  # fewest moves to each treasure (row + col)
DST_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1))  # up, down, left, right as (drow, dcol)
DST_OBJECTIVES = ("treasure", "time")
# The convex front at gamma = 0.99 (MO-Gymnasium's ``DeepSeaTreasure.pareto_front(0.99)``:
# treasure * gamma^(n - 1) and -(1 + gamma + ... + gamma^(n - 1)) for n = DST_STEPS).
DST_CONVEX_FRONT_099 = (
    (0.7, -1.0),
    (8.03682, -2.9701),
    (11.046854115, -4.90099501),
    (13.1807220916, -6.7934652093),
    (14.0741867534, -7.7255305572),
    (14.8561895803, -8.6482752516),
    (17.3731434856, -12.2478977001),
    (17.8136767669, -13.1254187231),
    (19.0726540725, -15.7056806616),
    (19.7779761464, -17.3831376164),
)


def _treasures(treasures) -> np.ndarray:
    if isinstance(treasures, str):
        table = {"convex": DST_CONVEX_TREASURES, "original": DST_ORIGINAL_TREASURES}
        if treasures not in table:
            raise ValueError(
                f"treasures must be 'convex', 'original' or 10 numbers, got {treasures!r}"
            )
        treasures = table[treasures]
    t = np.asarray(treasures, dtype=float)
    if t.shape != (len(DST_TREASURE_ROWS),) or not np.all(np.isfinite(t)) or np.any(t <= 0):
        raise ValueError(f"treasures must be 10 finite numbers > 0, got {treasures!r}")
    return t


def dst_cells() -> np.ndarray:
    """(S, 2) the (row, col) of every state: the sea cells, row by row."""
    rows, cols = np.indices((DST_SIZE, DST_SIZE))
    floor = np.array(DST_TREASURE_ROWS + (DST_SIZE,))  # column 10 has no treasure and no floor
    return np.argwhere(rows <= floor[cols])


def deep_sea_treasure(treasures="convex") -> MOMDP:
    """The Deep Sea Treasure MOMDP (deterministic, 4 actions, start at (0, 0)).

    Args:
        treasures: ``"convex"`` (Yang et al. 2019, the default), ``"original"``
            (Vamplew et al. 2011) or 10 values, for the columns 0 to 9.

    The state index of cell (row, col) is its row in :func:`dst_cells`.
    """
    values = _treasures(treasures)
    cells = dst_cells()
    index = {tuple(c): i for i, c in enumerate(cells)}
    S, A = len(cells), len(DST_MOVES)
    treasure_at = {(r, c): values[c] for c, r in enumerate(DST_TREASURE_ROWS)}
    P = np.zeros((S, A, S))
    R = np.zeros((S, A, 2))
    for s, (r, c) in enumerate(cells):
        for a, (dr, dc) in enumerate(DST_MOVES):
            t = index.get((r + dr, c + dc), s)  # the floor and the map's edge stop a move
            P[s, a, t] = 1.0
            R[s, a] = (treasure_at.get(tuple(cells[t]), 0.0), -1.0)
    terminal = np.array([tuple(c) in treasure_at for c in cells])
    return MOMDP(P, R, terminal, index[(0, 0)], objectives=DST_OBJECTIVES)


def deep_sea_treasure_front(gamma: float = 0.99, treasures="convex") -> np.ndarray:
    """(10, 2) the discounted value of going straight to each treasure: the Pareto
    front (for ``"convex"`` treasures, also the convex coverage set), in treasure order.

    A treasure n moves away gives treasure * gamma^(n - 1) (it is collected on the
    n-th move) and a time of -(1 + gamma + ... + gamma^(n - 1)).
    """
    gamma = check_gamma(gamma)
    values = _treasures(treasures)
    n = np.array(DST_STEPS)
    time = -np.array([np.sum(gamma ** np.arange(k)) for k in n])
    return np.column_stack([values * gamma ** (n - 1.0), time])
