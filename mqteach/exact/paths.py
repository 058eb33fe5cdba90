"""The most likely path a policy takes: follow the most probable outcome each step."""

from __future__ import annotations

import numpy as np

from ..model.momdp import as_mdp
from ..validation import check_policy, check_positive_int, check_state


def most_likely_path(mdp, policy, start: int | None = None, max_steps: int | None = None):
    """States visited from ``start`` (default: the most likely start state) when every
    step takes the most probable next state under ``policy`` (lowest index on ties), on
    ``mdp`` (an MOMDP or a GridWorld).

    Stops on entering a terminal state, on revisiting a state (the most likely
    path loops) or after ``max_steps`` (default: the number of states).
    Returns an int array of states, ``start`` first.
    """
    mdp = as_mdp(mdp, "mdp")
    pi = check_policy(policy, mdp.n_states, mdp.n_actions)
    if start is None:
        s = int(np.argmax(mdp.start_distribution))
    else:
        s = check_state("start", start, mdp.n_states)
    limit = mdp.n_states if max_steps is None else check_positive_int("max_steps", max_steps)
    out = mdp.outcomes
    path, seen = [s], {s}
    while not mdp.terminal[s] and len(path) <= limit:
        s = _most_likely_next(out.next_state[s], pi[s][:, None] * out.prob[s])
        path.append(s)
        if s in seen:
            break
        seen.add(s)
    return np.array(path, dtype=np.int64)


def _most_likely_next(next_state: np.ndarray, prob: np.ndarray) -> int:
    """The next state of largest total probability (lowest index on ties) among the
    (A, K) outcomes of one state, weighted by the policy."""
    states, which = np.unique(next_state.ravel(), return_inverse=True)
    total = np.bincount(which, weights=prob.ravel(), minlength=len(states))
    return int(states[np.argmax(total)])
