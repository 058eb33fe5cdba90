"""The grid maps the notebooks use, with their references and known answers."""

from __future__ import annotations

import numpy as np

from ..gridworld import GridWorld

# Sutton and Barto (2018), Example 6.5, Windy Gridworld: 7 x 10, start (3, 0), goal (3, 7).
WINDY_MAP = """
..........
..........
..........
S......G..
..........
..........
..........
"""
WIND = (0, 0, 0, 1, 1, 1, 2, 2, 1, 0)  # upward push of each column, in cells
WINDY_OPTIMAL_STEPS = 15  # Example 6.5, 4 moves (Figure in the example)
KING_OPTIMAL_STEPS = 7  # Exercise 6.9, king's moves (8 actions)


def windy_gridworld(actions: int = 4) -> GridWorld:
    """Sutton and Barto's windy gridworld: the wind of the column left pushes the
    robot up by ``WIND[col]`` cells on every move (drift probability 1); moves
    are clipped at the borders. ``actions=8`` gives the king's-moves variant."""
    H, W = 7, 10
    drift = np.zeros((H, W, 2), dtype=np.int64)
    drift[:, :, 0] = -np.array(WIND)  # up is -row
    return GridWorld.from_ascii(WINDY_MAP, actions=actions, drift=drift, drift_prob=1.0)


# A reconstruction of Wei and Ni (2019), Figure 2(a). The paper's figure shows a
# grid of about 20 x 20 with the start in the upper left, the goal in the lower
# right, black obstacles and unsafe cells in blue shades of several danger levels;
# its exact layout, the current and the reward constants were not recoverable
# from the text. This map keeps those features: obstacle blocks, three unsafe
# regions with levels 1-3 (the darkest at their cores) lying across the direct
# diagonal, and a northward current through columns 8-11 that acts on a move
# with probability WEI_NI_DRIFT_PROB, pushing a robot crossing it towards the
# unsafe regions. Everything here is the project's choice, not the paper's data.
WEI_NI_MAP = """
S...................
....................
..###...............
..###.....111.......
.........12321......
.........12321...##.
..........111....##.
....................
.....##.............
.....##......111....
............12321...
....1.......12321...
...121.......111.##.
....1............##.
.........###........
.........###........
..22................
..22.........##.....
.............##.....
...................G
"""
WEI_NI_CURRENT_COLS = (8, 12)  # columns [8, 12) carry the current
WEI_NI_DRIFT_PROB = 0.3


def wei_ni_2019(actions: int = 8, drift_prob: float = WEI_NI_DRIFT_PROB, **kwargs) -> GridWorld:
    """The default map: a reconstruction of Wei and Ni (2019), Figure 2(a) (see
    ``WEI_NI_MAP`` for what is reconstructed). A current flows north (one cell
    per move, with probability ``drift_prob``) through columns 8 to 11."""
    H, W = 20, 20
    drift = np.zeros((H, W, 2), dtype=np.int64)
    lo, hi = WEI_NI_CURRENT_COLS
    drift[:, lo:hi, 0] = -1
    return GridWorld.from_ascii(
        WEI_NI_MAP, actions=actions, drift=drift, drift_prob=drift_prob, **kwargs
    )
