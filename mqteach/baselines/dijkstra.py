"""Exhaustive Dijkstra on a deterministic MOMDP: the reference A* is tested against.

Dijkstra (1959), "A note on two problems in connexion with graphs". It reads the
MDP's own model (``mdp.outcomes``: next state and vector reward of every state and
action), not the grid's move rules, so agreeing with :func:`mqteach.baselines.astar.astar`
checks both the search and that A*'s moves and costs are the MDP's. It settles
every reachable state (no heuristic, no early exit). Edge cost of (s, a) is the
scalarised reward negated, ``-weights . r(s, a)`` (>= 0 on the grids here).
Terminal states are absorbing: they are settled but not expanded.
"""

from __future__ import annotations

import heapq

import numpy as np

from ..model.momdp import MOMDP
from ..validation import check_weights


def dijkstra(mdp: MOMDP, weights, source: int | None = None):
    """Cheapest scalarised cost from ``source`` (default: the most likely start) to
    every state of a deterministic MDP.

    Returns ``(dist (S,), parent (S,), action (S,))``: ``dist`` is inf where
    unreachable, ``parent[s]``/``action[s]`` the predecessor and the action on a
    cheapest path (-1 at the source and where unreachable).
    """
    w = check_weights(weights, mdp.n_objectives)
    out = mdp.outcomes
    live = out.prob > 0
    if np.any(live.sum(axis=2) != 1):
        s, a = np.argwhere(live.sum(axis=2) != 1)[0]
        raise ValueError(
            f"dijkstra needs a deterministic MDP (one outcome per state and action); state "
            f"{s}, action {a} has {int(live[s, a].sum())} (use a drift-free grid)"
        )
    k = live.argmax(axis=2)
    s_idx, a_idx = np.indices(k.shape)
    nxt = out.next_state[s_idx, a_idx, k]
    cost = -(out.reward[s_idx, a_idx, k] @ w)
    if np.any(cost < 0):
        raise ValueError("dijkstra needs non-negative edge costs -weights . r(s, a)")
    S = mdp.n_states
    src = int(np.argmax(mdp.start_distribution)) if source is None else int(source)
    if not 0 <= src < S:
        raise ValueError(f"source must be a state in [0, {S}), got {source!r}")
    dist = np.full(S, np.inf)
    parent = np.full(S, -1, dtype=np.int64)
    action = np.full(S, -1, dtype=np.int64)
    done = np.zeros(S, dtype=bool)
    dist[src] = 0.0
    heap = [(0.0, src)]
    while heap:
        d, s = heapq.heappop(heap)
        if done[s]:
            continue
        done[s] = True
        if mdp.terminal[s]:
            continue
        for a in range(mdp.n_actions):
            t = int(nxt[s, a])
            nd = d + float(cost[s, a])
            if nd < dist[t]:
                dist[t], parent[t], action[t] = nd, s, a
                heapq.heappush(heap, (nd, t))
    return dist, parent, action
