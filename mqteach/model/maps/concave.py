"""A crossing with three routes: the smallest MOMDP where a weighted sum misses a
Pareto-optimal policy (the limit of the paper's linear synthetic objective).

From the start the robot picks a bank (action 0 north, 1 south; one move, path
cost 1). On the north bank it either fords the unsafe water (action 0: short,
path 1, safety -4) or walks around it (action 1: path 4, safety 0). On the south
bank it can follow the edge of the unsafe water (action 0: path 2, safety -3) or
turn back the long way (action 1: path 5, safety -3, worse than walking around).
Every second move reaches the goal.

Values from the start: ford (-1 - g, -4 g), around (-1 - 4 g, 0), edge (-1 - 2 g, -3 g)
for discount g. The edge route is Pareto-optimal among deterministic policies (it
is neither shorter-and-safer than another route, nor dominated by one), but it lies
below the straight line between ford and around, so for every weight w one of
those two scores higher on w . v: no linear weighting finds it, whatever g > 0.
The front is concave there.

Honest caveat, for the notebook: a *stochastic* policy that, on the north bank,
fords with probability 2/3 and walks around otherwise is worth the point on that
line at the edge route's path length, and so is safer than the edge route at the
same expected length. A weighted sum finds every point of the convex hull of
*mixtures*; the edge route is the better choice only for a robot that commits to
one route (and cares what happens on each trip, not only on average).
"""

from __future__ import annotations

import numpy as np

from ...validation import check_gamma
from ..momdp import MOMDP

CONCAVE_STATES = ("start", "north bank", "south bank", "goal")
CONCAVE_OBJECTIVES = ("path", "safety")
# (state, action) -> (next state, (path, safety) reward of the move)
CONCAVE_MOVES = {
    (0, 0): (1, (-1.0, 0.0)),  # start -> north bank
    (0, 1): (2, (-1.0, 0.0)),  # start -> south bank
    (1, 0): (3, (-1.0, -4.0)),  # ford the unsafe water
    (1, 1): (3, (-4.0, 0.0)),  # walk around it
    (2, 0): (3, (-2.0, -3.0)),  # follow its edge
    (2, 1): (3, (-5.0, -3.0)),  # turn back the long way (dominated)
}
# The deterministic policies of the three routes (actions in states 0, 1, 2, goal).
CONCAVE_ROUTES = {
    "ford": np.array([0, 0, 0, 0]),
    "around": np.array([0, 1, 0, 0]),
    "edge": np.array([1, 0, 0, 0]),
}
CONCAVE_HIDDEN_ROUTE = "edge"  # Pareto-optimal, found by no weight


def concave_front() -> MOMDP:
    """The crossing MOMDP (4 states, 2 actions, objectives path and safety): its
    Pareto front of deterministic policies has a point no linear weight finds."""
    S, A = len(CONCAVE_STATES), 2
    P = np.zeros((S, A, S))
    R = np.zeros((S, A, 2))
    for (s, a), (t, r) in CONCAVE_MOVES.items():
        P[s, a, t] = 1.0
        R[s, a] = r
    P[3, :, 3] = 1.0  # the goal (terminal; never left)
    terminal = np.array([False, False, False, True])
    return MOMDP(P, R, terminal, 0, objectives=CONCAVE_OBJECTIVES)


def concave_route_values(gamma: float) -> dict[str, np.ndarray]:
    """The exact (path, safety) value of each route from the start, by hand:
    the first move's reward plus gamma times the second's."""
    gamma = check_gamma(gamma)
    out = {}
    for name, pi in CONCAVE_ROUTES.items():
        s, total, discount = 0, np.zeros(2), 1.0
        while s != 3:
            s, r = CONCAVE_MOVES[(s, int(pi[s]))]
            total += discount * np.array(r)
            discount *= gamma
        out[name] = total
    return out
