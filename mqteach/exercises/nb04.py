"""Exercises of notebook 04, weights and trade-offs. Every right answer is computed
by the library on the default map (``maps.wei_ni_2019()``); gamma 0.95 unless said
otherwise. Exercises 1 and 2 ask at gamma 0.99 and exercise 3 blocks a cell the
notebook does not block, so the notebook never prints an answer above its exercise."""

from __future__ import annotations

from functools import cache

import numpy as np

from ..dp import value_iteration
from ..maps import wei_ni_2019
from ..pareto import pareto_front
from ..paths import most_likely_path
from . import close, exercise

NB = "04_weights_and_tradeoffs"
BLOCKED_CELL = (5, 19)  # on the optimal (0.5, 0.5) path down the east edge
DANGER_CELL = (2, 18)  # on the same path, where it turns south


@cache
def _model():
    grid = wei_ni_2019()
    return grid, grid.to_mdp()


def switch_weight(gamma: float = 0.99) -> float:
    """The safety weight below which the shortest-path point of the front (for
    ``gamma``) is optimal: the lower end of its interval."""
    return float(pareto_front(_model()[1], gamma).weight_intervals()[-1, 1])


@exercise(NB, "shortest_value")
def shortest_value(answer):
    """V_path(start) of the optimal policy for weights (1, 0) at gamma 0.99: the
    expected discounted path objective when only the path counts."""
    grid, mdp = _model()
    right = float(value_iteration(mdp, (1.0, 0.0), 0.99).start_value(mdp)[0])
    if close(answer, right, rtol=1e-6):
        return True, f"right: {right:.4f} at gamma = 0.99"
    return False, (
        "solve with weights (1, 0) and gamma 0.99, read start_value(mdp)[0] (a negative number)"
    )


@exercise(NB, "switch_weight")
def switch_weight_(answer):
    """At gamma 0.99, the safety weight below which the best-path-return point is optimal."""
    right = switch_weight()
    if close(answer, right, rtol=0, atol=1e-3):
        return True, f"right: w = {right:.4f} at gamma = 0.99"
    return False, (
        "compute pareto_front(mdp, 0.99); its last two points a, b are worth the same "
        "when (1 - w) a[0] + w a[1] = (1 - w) b[0] + w b[1] (or use weight_intervals())"
    )


@exercise(NB, "blocked_sof")
def blocked_sof(answer):
    """The optimal SOF at the start, weights (0.5, 0.5), with BLOCKED_CELL an obstacle."""
    grid, _ = _model()
    mdp = grid.with_cell(BLOCKED_CELL, "#").to_mdp()
    sol = value_iteration(mdp, (0.5, 0.5))
    right = float(sol.weights @ sol.start_value(mdp))
    if close(answer, right, rtol=1e-6):
        return True, f"right: {right:.4f}"
    return False, "grid.with_cell((5, 19), '#'), then value_iteration and w . start_value"


@exercise(NB, "danger_steps")
def danger_steps(answer):
    """Steps of the most likely optimal path, weights (0.5, 0.5), with DANGER_CELL at level 3."""
    grid, _ = _model()
    mdp = grid.with_cell(DANGER_CELL, "3").to_mdp()
    path = most_likely_path(mdp, value_iteration(mdp, (0.5, 0.5)).policy)
    right = len(path) - 1
    if isinstance(answer, (int, np.integer)) and int(answer) == right:
        return True, f"right: {right} steps"
    return False, "a path of n states takes n - 1 steps; most_likely_path returns the states"
