"""Exercises of notebook 01, the MDP. Every right answer is computed by the library."""

from __future__ import annotations

import numpy as np

from .. import MOMDP, maps, most_likely_path, value_iteration
from . import close, exercise

NB = "01_the_mdp"


@exercise(NB, "n_unsafe")
def n_unsafe(answer):
    """The number of unsafe cells (danger level >= 1) of the default map."""
    right = int((maps.wei_ni_2019().danger > 0).sum())
    if int(answer) == right:
        return True, "right: the cells with a digit in the map"
    return False, "count the cells whose danger level is 1 or more (grid.danger)"


@exercise(NB, "drift_outcome")
def drift_outcome(answer):
    """P(right from (10, 11) ends in (9, 12)) on the default map."""
    grid = maps.wei_ni_2019()
    mdp = grid.to_mdp()
    right = mdp.P[grid.state_of[10, 11], 1, grid.state_of[9, 12]]
    if close(answer, right):
        return True, "right: the northward current in column 11 adds one cell up"
    return (
        False,
        "which cell does the current push from? read mdp.P[s, a] for s = grid.state_of[10, 11]",
    )


@exercise(NB, "penalty")
def penalty(answer):
    """The safety penalty of entering (6, 15) on the default map."""
    right = maps.wei_ni_2019().penalty[6, 15]
    if close(answer, right, rtol=1e-3):
        return True, f"right: {right:.4f}"
    return False, "take the largest level * max(0, 1 - d / 3) over all unsafe cells"


@exercise(NB, "king_steps")
def king_steps(answer):
    """Shortest episode in the windy gridworld with king's moves."""
    mdp = maps.windy_gridworld(actions=8).to_mdp()
    # Count moves, not distance: the same dynamics with a reward of -1 per move.
    steps = MOMDP(mdp.P, -np.ones((mdp.n_states, mdp.n_actions, 1)), mdp.terminal, mdp.start)
    sol = value_iteration(steps, [1.0], gamma=0.99)
    right = len(most_likely_path(steps, sol.policy)) - 1
    if int(answer) == right:
        return True, "right: diagonal moves let the robot fight the wind"
    return False, "solve it with value_iteration and count the steps of most_likely_path"


@exercise(NB, "careful_value")
def careful_value(answer):
    """Expected discounted (path, safety) from the start for w = (0.5, 0.5), gamma = 0.99."""
    mdp = maps.wei_ni_2019().to_mdp()
    right = value_iteration(mdp, [0.5, 0.5], gamma=0.99).start_value(mdp)
    if close(np.asarray(answer, dtype=float), right, rtol=1e-4):
        return True, f"right: {np.round(right, 4)}"
    return False, "value_iteration(...).start_value(mdp) gives the vector of both objectives"
