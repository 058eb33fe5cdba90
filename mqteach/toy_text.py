"""The MOMDP (m = 1) of a Gymnasium toy-text environment that exposes ``env.P``.

Toy-text models list ``P[s][a] = [(prob, next_state, reward, done), ...]``.
A next state is marked terminal when every transition into it ends the episode
(FrozenLake's holes and goal). Where a ``done`` transition enters a state that is
also entered without ending (Taxi's drop-off), it is routed to one extra absorbing
state, the last index, so dynamic programming gives ``done`` its exact meaning.
"""

from __future__ import annotations

import numpy as np

from .momdp import MOMDP, Outcomes


def from_toy_text(env) -> MOMDP:
    """The MOMDP of FrozenLake, CliffWalking, Taxi or any env with ``P`` and Discrete spaces."""
    base = getattr(env, "unwrapped", env)
    table = getattr(base, "P", None)
    if not isinstance(table, dict):
        raise TypeError(
            f"env must expose its model as env.P (Gymnasium toy-text), got {type(base).__name__}"
        )
    S, A = int(base.observation_space.n), int(base.action_space.n)
    entered_done = np.zeros(S, dtype=bool)
    entered_live = np.zeros(S, dtype=bool)
    for s in range(S):
        for a in range(A):
            for p, t, _r, done in table[s][a]:
                if p > 0:
                    (entered_done if done else entered_live)[int(t)] = True
    terminal = entered_done & ~entered_live
    mixed = entered_done & entered_live
    n = S + 1 if mixed.any() else S
    sink = S
    K = max(len(table[s][a]) for s in range(S) for a in range(A))
    ns = np.zeros((n, A, K), dtype=np.int64)
    prob = np.zeros((n, A, K))
    reward = np.zeros((n, A, K, 1))
    ns[:] = np.arange(n)[:, None, None]
    prob[..., 0] = 1.0
    for s in range(S):
        if terminal[s]:
            continue  # absorbing, zero reward
        for a in range(A):
            prob[s, a, 0] = 0.0
            for k, (p, t, r, done) in enumerate(table[s][a]):
                t = int(t)
                ns[s, a, k] = sink if done and mixed[t] else t
                prob[s, a, k] = p
                reward[s, a, k, 0] = r
    out = Outcomes(ns, prob, reward, np.zeros((n, A, K), dtype=bool))
    P, R = out.dense()
    term = np.zeros(n, dtype=bool)
    term[:S] = terminal
    if mixed.any():
        term[sink] = True
    start = np.zeros(n)
    dist = getattr(base, "initial_state_distrib", None)
    if dist is None:
        raise ValueError(
            f"env {type(base).__name__} has no initial_state_distrib to take the start from"
        )
    start[:S] = np.asarray(dist, dtype=float)
    nonzero = np.flatnonzero(start)
    start_arg = int(nonzero[0]) if len(nonzero) == 1 else start
    return MOMDP(P, R, term, start_arg, ("reward",), outcomes=out)
