"""The most likely path a policy takes: follow the most probable outcome each step."""

from __future__ import annotations

import numpy as np

from ._checks import check_positive_int
from .dp import policy_matrix
from .momdp import MOMDP


def most_likely_path(mdp: MOMDP, policy, start: int | None = None, max_steps: int | None = None):
    """States visited from ``start`` (default: the most likely start state) when every
    step takes the most probable next state under ``policy`` (lowest index on ties).

    Stops on entering a terminal state, on revisiting a state (the most likely
    path loops) or after ``max_steps`` (default: the number of states).
    Returns an int array of states, ``start`` first.
    """
    pi = policy_matrix(policy, mdp.n_states, mdp.n_actions)
    s = int(np.argmax(mdp.start_distribution)) if start is None else int(start)
    if not 0 <= s < mdp.n_states:
        raise ValueError(f"start must be a state in [0, {mdp.n_states}), got {start!r}")
    limit = mdp.n_states if max_steps is None else check_positive_int("max_steps", max_steps)
    path, seen = [s], {s}
    while not mdp.terminal[s] and len(path) <= limit:
        s = int(np.argmax(pi[s] @ mdp.P[s]))
        path.append(s)
        if s in seen:
            break
        seen.add(s)
    return np.array(path, dtype=np.int64)
